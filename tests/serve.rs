//! `agvplan serve` end to end on loopback: the API answers as the command line does, and every
//! bad request gets a 4xx with agvplan's message (issue 40).

use agvplan::serve::{serve, ServeConfig};
use assert_cmd::Command;
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A server on a free loopback port, serving until the test process ends.
fn start(config: ServeConfig) -> SocketAddr {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || serve(config, |addr| tx.send(addr).unwrap()).unwrap());
    rx.recv_timeout(Duration::from_secs(30))
        .expect("the server starts")
}

fn config() -> ServeConfig {
    ServeConfig {
        graphs: repo("instances"),
        models: repo("results"),
        bind: "127.0.0.1:0".parse().unwrap(),
        ..ServeConfig::default()
    }
}

/// One HTTP/1.1 exchange: the status, the headers (lower-case names) and the body.
fn http(
    addr: SocketAddr,
    method: &str,
    path: &str,
    body: &[u8],
    extra: &str,
) -> (u16, String, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n{extra}\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    let _ = s.write_all(body);
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let text = String::from_utf8_lossy(&raw).into_owned();
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, head.to_ascii_lowercase(), body.to_string())
}

fn post(addr: SocketAddr, path: &str, body: &Value) -> (u16, Value) {
    let (status, _, text) = http(addr, "POST", path, body.to_string().as_bytes(), "");
    (status, serde_json::from_str(&text).unwrap_or(Value::Null))
}

fn cli(args: &[&str]) -> Value {
    let out = Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args(args)
        .output()
        .unwrap();
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&out.stderr)))
}

/// The README's mission.
fn mission() -> Value {
    json!({"graph": "jacksboro", "start": "w0", "end": "w10", "mandatory": ["w50", "w120", "w200"],
           "objective": "lex", "eps": 0.1, "weather": [6, 2, 3], "model": "model-mlp"})
}

#[test]
fn a_plan_is_what_the_command_line_prints() {
    let addr = start(config());
    for (body, flags) in [
        (
            mission(),
            vec![
                "--objective",
                "lex",
                "--eps",
                "0.1",
                "--weather",
                "6,2,3",
                "--model",
                "results/model-mlp.json",
            ],
        ),
        (
            json!({"graph": "jacksboro", "start": "w0", "end": "w0", "mandatory": ["w3", "w7", "w30", "w93"], "objective": "probe", "weather": [7, 3, 5], "oracle": true, "cost": "neglog"}),
            vec![
                "--objective",
                "probe",
                "--weather",
                "7,3,5",
                "--oracle",
                "--cost",
                "neglog",
            ],
        ),
        (
            json!({"graph": "sample", "start": "depot", "end": "goal", "mandatory": ["c", "d"], "objective": "distance"}),
            vec!["--objective", "distance"],
        ),
    ] {
        let (status, got) = post(addr, "/api/plan", &body);
        assert_eq!(status, 200, "{got}");
        let graph = format!(
            "instances/{}.{}",
            body["graph"].as_str().unwrap(),
            if body["graph"] == "sample" {
                "tsv"
            } else {
                "json"
            }
        );
        let mandatory = body["mandatory"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect::<Vec<_>>()
            .join(",");
        let mut args = vec![
            "solve",
            "--json",
            "--graph",
            &graph,
            "--start",
            body["start"].as_str().unwrap(),
            "--end",
            body["end"].as_str().unwrap(),
            "--mandatory",
            &mandatory,
        ];
        args.extend(flags.iter().copied());
        let want = cli(&args);
        for field in [
            "status",
            "distance",
            "preference",
            "walk",
            "objective",
            "objective_kind",
            "engine",
            "lower_bound",
            "gap",
            "certified",
        ] {
            assert_eq!(got[field], want[field], "{field} of {body}");
        }
    }
}

#[test]
fn a_front_is_what_agvplan_pareto_writes() {
    let addr = start(config());
    let body = json!({"graph": "jacksboro", "start": "w0", "end": "w12", "mandatory": ["w3", "w7", "w30"], "weather": [7, 3, 5], "oracle": true, "eps": 0.1});
    let (status, got) = post(addr, "/api/front", &body);
    assert_eq!(status, 200, "{got}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("front.json");
    let run = Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args([
            "pareto",
            "--graph",
            "instances/jacksboro.json",
            "--start",
            "w0",
            "--end",
            "w12",
            "--mandatory",
            "w3,w7,w30",
            "--oracle",
            "--weather",
            "7,3,5",
            "--eps",
            "0.1",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let want: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for field in ["status", "points", "distance_only", "lex", "probe"] {
        assert_eq!(got[field], want[field], "{field}");
    }
    assert!(got["points"].as_array().unwrap().len() > 1);
}

#[test]
fn bad_requests_get_a_4xx_with_agvplans_message() {
    let addr = start(config());
    let with = |k: &str, v: Value| {
        let mut m = mission();
        m[k] = v;
        m
    };
    let cases: Vec<(Value, u16, &str)> = vec![
        (
            with("graph", json!("../instances/jacksboro")),
            400,
            "not a graph name",
        ),
        (with("graph", json!("a/b")), 400, "not a graph name"),
        (with("graph", json!("x\u{0}y")), 400, "not a graph name"),
        (
            with("graph", json!("nowhere")),
            400,
            "no graph called 'nowhere'",
        ),
        (
            with("model", json!("../../etc/passwd")),
            400,
            "not a model name",
        ),
        (
            with("end", json!("w99999")),
            400,
            "end 'w99999' is not a node",
        ),
        (
            with("mandatory", json!(["w1", "nope"])),
            400,
            "mandatory node 'nope'",
        ),
        (
            with("mandatory", json!(vec!["w1"; 400])),
            400,
            "more than the graph's 300 nodes",
        ),
        (with("weather", json!([6, 2])), 400, "weather"),
        (with("weather", json!([6, 2, 11])), 400, "weather"),
        (with("weather", json!([6.5, 2, 3])), 400, "weather"),
        (
            with("objective", json!("fastest")),
            400,
            "unknown objective 'fastest'",
        ),
        (with("eps", json!(-1)), 400, "eps"),
        (with("time_limit", json!(0)), 400, "time_limit"),
        (with("colour", json!("red")), 400, "unknown field `colour`"),
        (json!({"graph": "jacksboro"}), 400, "missing field"),
    ];
    for (body, code, needle) in cases {
        let started = Instant::now();
        let (status, answer) = post(addr, "/api/plan", &body);
        assert_eq!(status, code, "{body}: {answer}");
        let message = answer["error"].as_str().unwrap_or_default();
        assert!(message.contains(needle), "{body}: {message}");
        assert!(
            started.elapsed() < Duration::from_secs(5),
            "{body}: slow refusal"
        );
    }
    let deep = format!("{}{}", "[".repeat(100), "]".repeat(100));
    let (status, _, text) = http(addr, "POST", "/api/plan", deep.as_bytes(), "");
    assert_eq!(status, 400, "{text}");
    assert!(text.contains("nested deeper than 64"), "{text}");
    let (status, _, _) = http(addr, "POST", "/api/plan", &vec![b' '; (1 << 20) + 10], "");
    assert_eq!(status, 413);
    let (status, _, text) = http(addr, "POST", "/api/plan", b"{not json", "");
    assert_eq!(status, 400, "{text}");
    // The server goes on serving.
    assert_eq!(post(addr, "/api/plan", &mission()).0, 200);
}

#[test]
fn a_token_guards_the_api_and_other_addresses_need_one() {
    let open = ServeConfig {
        bind: "0.0.0.0:0".parse().unwrap(),
        ..config()
    };
    let e = open.check().unwrap_err().to_string();
    assert!(e.contains("--token"), "{e}");
    let short = ServeConfig {
        token: Some("short".into()),
        ..config()
    };
    assert!(short.check().is_err());
    let token = "a-long-enough-secret-token";
    let addr = start(ServeConfig {
        token: Some(token.into()),
        ..config()
    });
    assert_eq!(http(addr, "GET", "/api/graphs", b"", "").0, 401);
    assert_eq!(
        http(
            addr,
            "GET",
            "/api/graphs",
            b"",
            "Authorization: Bearer wrong-wrong-wrong-wrong\r\n"
        )
        .0,
        401
    );
    let (status, _, body) = http(
        addr,
        "GET",
        "/api/graphs",
        b"",
        &format!("Authorization: Bearer {token}\r\n"),
    );
    assert_eq!(status, 200, "{body}");
    assert!(body.contains("jacksboro"));
}

#[test]
fn past_the_pool_and_queue_a_request_gets_503_with_retry_after() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo("instances/tsplib/a280.tsp"),
        dir.path().join("a280.tsp"),
    )
    .unwrap();
    let addr = start(ServeConfig {
        graphs: dir.path().to_path_buf(),
        max_concurrent: 1,
        queue: 0,
        time_limit: 3.0,
        ..config()
    });
    let slow = json!({"graph": "a280", "start": "1", "end": "1", "mandatory": "all", "objective": "distance", "engine": "reduced"});
    let busy = std::thread::spawn(move || post(addr, "/api/plan", &slow));
    std::thread::sleep(Duration::from_millis(150));
    let (status, head, body) = http(addr, "GET", "/api/graphs/a280", b"", "");
    assert_eq!(status, 503, "{body}");
    assert!(head.contains("retry-after: 1"), "{head}");
    let (status, answer) = busy.join().unwrap();
    assert_eq!(status, 200, "{answer}");
    assert!(
        answer["solve_seconds"].as_f64().unwrap() <= 3.0 * 1.01 + 1.0,
        "{answer}"
    );
    assert_eq!(http(addr, "GET", "/api/health", b"", "").0, 200);
}

#[test]
fn the_page_and_the_openapi_document_are_served() {
    let addr = start(config());
    let (status, head, body) = http(addr, "GET", "/", b"", "");
    assert_eq!(status, 200);
    assert!(
        head.contains("content-security-policy: default-src 'none'; script-src 'sha256-"),
        "{head}"
    );
    assert!(body.contains("/api/plan") && !body.contains("__SCRIPT__"));
    let (status, _, body) = http(addr, "GET", "/api/openapi.json", b"", "");
    assert_eq!(status, 200);
    let doc: Value = serde_json::from_str(&body).unwrap();
    for path in [
        "/api/health",
        "/api/graphs",
        "/api/graphs/{name}",
        "/api/plan",
        "/api/front",
    ] {
        assert!(doc["paths"].get(path).is_some(), "{path}");
    }
}

#[test]
fn a_replan_is_what_agvplan_replan_prints() {
    let addr = start(config());
    let (status, first) = post(addr, "/api/plan", &mission());
    assert_eq!(status, 200, "{first}");
    let walk: Vec<String> = first["walk"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    // The vehicle is two steps along; the edge after the next one is blocked.
    let (current, block) = (&walk[2], format!("{}:{}", walk[3], walk[4]));
    let mut body = mission();
    body["current"] = json!(current);
    body["block"] = json!([block]);
    let (status, got) = post(addr, "/api/replan", &body);
    assert_eq!(status, 200, "{got}");
    let want = cli(&[
        "replan",
        "--json",
        "--graph",
        "instances/jacksboro.json",
        "--start",
        "w0",
        "--current",
        current,
        "--end",
        "w10",
        "--mandatory",
        "w50,w120,w200",
        "--block",
        &block,
        "--objective",
        "lex",
        "--eps",
        "0.1",
        "--weather",
        "6,2,3",
        "--model",
        "results/model-mlp.json",
    ]);
    for field in [
        "status",
        "distance",
        "preference",
        "walk",
        "objective",
        "gap",
    ] {
        assert_eq!(got[field], want[field], "{field}");
    }
    let steps: Vec<&str> = got["walk"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(steps[0], current.as_str());
    assert!(!steps
        .windows(2)
        .any(|w| (w[0], w[1]) == (&walk[3], &walk[4]) || (w[1], w[0]) == (&walk[3], &walk[4])));
    // The replanning fields belong to /api/replan; a replan needs `current`.
    let (status, answer) = post(addr, "/api/plan", &body);
    assert_eq!(status, 400, "{answer}");
    assert!(answer["error"].as_str().unwrap().contains("/api/replan"));
    let mut no_current = mission();
    no_current["block"] = json!([block]);
    let (status, answer) = post(addr, "/api/replan", &no_current);
    assert_eq!(status, 400, "{answer}");
    assert!(answer["error"].as_str().unwrap().contains("current"));
    body["block"] = json!(["w0:nowhere"]);
    let (status, answer) = post(addr, "/api/replan", &body);
    assert_eq!(status, 400, "{answer}");
    assert!(answer["error"].as_str().unwrap().contains("nowhere"));
}

#[test]
fn a_client_that_goes_away_cancels_its_solve_and_frees_its_slot() {
    // pcb442 with every city mandatory takes the reduced engine many seconds to prove.
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo("instances/tsplib/pcb442.tsp"),
        dir.path().join("pcb442.tsp"),
    )
    .unwrap();
    let addr = start(ServeConfig {
        graphs: dir.path().to_path_buf(),
        max_concurrent: 1,
        queue: 0,
        time_limit: 300.0,
        ..config()
    });
    let slow = json!({"graph": "pcb442", "start": "1", "end": "1", "mandatory": "all", "objective": "distance"});
    let body = slow.to_string();
    let mut s = TcpStream::connect(addr).unwrap();
    let head = format!(
        "POST /api/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    s.write_all(body.as_bytes()).unwrap();
    let free = |addr| {
        let (_, _, text) = http(addr, "GET", "/api/health", b"", "");
        serde_json::from_str::<Value>(&text).unwrap()["solves_free"].as_u64()
    };
    let solving = Instant::now();
    while free(addr) != Some(0) {
        assert!(
            solving.elapsed() < Duration::from_secs(30),
            "the solve never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    drop(s);
    let gone = Instant::now();
    while free(addr) != Some(1) {
        // Proving pcb442 takes many times this: the slot is free because the solve stopped.
        assert!(
            gone.elapsed() < Duration::from_secs(10),
            "the slot is still taken"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // The server goes on: the next request is solved.
    assert_eq!(http(addr, "GET", "/api/graphs/pcb442", b"", "").0, 200);
}

#[test]
fn downloads_are_the_files_the_command_line_writes() {
    let addr = start(config());
    let body = mission().to_string();
    let dir = tempfile::tempdir().unwrap();
    let (geojson, route) = (
        dir.path().join("plan.geojson"),
        dir.path().join("route.json"),
    );
    Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args([
            "solve",
            "--graph",
            "instances/jacksboro.json",
            "--start",
            "w0",
            "--end",
            "w10",
        ])
        .args([
            "--mandatory",
            "w50,w120,w200",
            "--objective",
            "lex",
            "--eps",
            "0.1",
        ])
        .args([
            "--weather",
            "6,2,3",
            "--model",
            "results/model-mlp.json",
            "--geojson",
        ])
        .arg(&geojson)
        .arg("--nav2-route")
        .arg(&route)
        .assert()
        .success();
    for (format, file, media) in [
        ("geojson", Some(&geojson), "application/geo+json"),
        ("nav2-route", Some(&route), "application/json"),
        ("report", None, "text/html"),
        ("plan", None, "application/json"),
        ("nav2-graph", None, "application/geo+json"),
    ] {
        let (status, head, text) = http(
            addr,
            "POST",
            &format!("/api/export/{format}"),
            body.as_bytes(),
            "",
        );
        assert_eq!(status, 200, "{format}: {text}");
        assert!(
            head.contains(&format!("content-type: {media}")),
            "{format}: {head}"
        );
        assert!(head.contains("content-disposition: attachment"), "{head}");
        match file {
            Some(f) => {
                let want: Value =
                    serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
                let got: Value = serde_json::from_str(&text).unwrap();
                assert_eq!(got, want, "{format} equals the command line's file");
            }
            None if format == "report" => assert!(text.contains("report-data"), "a report"),
            None => {
                serde_json::from_str::<Value>(&text).unwrap();
            }
        }
    }
    let (status, plan) = post(addr, "/api/plan", &mission());
    assert_eq!(status, 200);
    let (_, _, text) = http(addr, "POST", "/api/export/plan", body.as_bytes(), "");
    let exported: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(exported["walk"], plan["walk"]);
    let (status, _, text) = http(addr, "POST", "/api/export/shapefile", body.as_bytes(), "");
    assert_eq!(status, 400, "{text}");
    assert!(text.contains("unknown export"), "{text}");
    // The map is the report's drawing, an SVG.
    let (status, head, svg) = http(addr, "GET", "/api/graphs/jacksboro/map.svg", b"", "");
    assert_eq!(status, 200);
    assert!(
        head.contains("image/svg+xml") && svg.starts_with("<svg"),
        "{head}"
    );
}
