//! The command line end to end.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::{Path, PathBuf};

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn agvplan() -> Command {
    Command::cargo_bin("agvplan").unwrap()
}

fn json_of(out: &[u8]) -> serde_json::Value {
    serde_json::from_slice(out).expect("stdout is one JSON object")
}

/// `agvplan COMMAND --graph GRAPH --start S --end D [--mandatory M]`, for more arguments.
fn on_mission(command: &str, graph: &Path, [s, d, m]: [&str; 3]) -> Command {
    let mut cmd = agvplan();
    cmd.arg(command)
        .arg("--graph")
        .arg(graph)
        .args(["--start", s, "--end", d]);
    if !m.is_empty() {
        cmd.args(["--mandatory", m]);
    }
    cmd
}

/// The stdout of a command that must succeed, as JSON.
fn success_json(cmd: &mut Command) -> serde_json::Value {
    json_of(&cmd.assert().success().get_output().stdout)
}

/// `agvplan solve ... ARGS --json` on a shipped graph, which must succeed.
fn solve_json(graph: &str, mission: [&str; 3], args: &[&str]) -> serde_json::Value {
    success_json(
        on_mission("solve", &repo(graph), mission)
            .args(args)
            .arg("--json"),
    )
}

const SAMPLE: &str = "instances/sample.tsv";
const JACKSBORO: &str = "instances/jacksboro.json";
const JACKSBORO_MISSION: [&str; 3] = ["w0", "w12", "w3,w7,w30,w93"];
const ORACLE: [&str; 3] = ["--oracle", "--weather", "7,3,5"];

#[test]
fn solve_json_on_tsplib() {
    let v = solve_json(
        "instances/tsplib/gr17.tsp",
        ["1", "1", "all"],
        &["--engine", "milp"],
    );
    assert_eq!(v["status"], "optimal");
    assert_eq!(v["distance"], 2085.0);
    assert_eq!(v["objective"], 2085.0);
    let walk = v["walk"].as_array().unwrap();
    assert_eq!(walk.len(), 18);
    assert_eq!(walk[0], "1");
    assert_eq!(walk[17], "1");
    for key in [
        "preference",
        "lower_bound",
        "gap",
        "solve_seconds",
        "stages",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    assert!(v["lower_bound"].as_f64().unwrap() <= 2085.0 + 1e-3);
}

/// The gap is the objective against the best proven bound: 0 for a proven optimum, whatever
/// the LP bound says; the LP bound is its own field, with its status.
#[test]
fn a_proven_optimum_has_gap_zero_and_the_lp_bound_its_own_status() {
    let berlin = "instances/tsplib/berlin52.tsp";
    let all = ["1", "1", "all"];
    for args in [&["--engine", "milp"][..], &["--engine", "reduced"][..]] {
        let always: Vec<&str> = args
            .iter()
            .copied()
            .chain(["--lp-bound", "always"])
            .collect();
        let v = solve_json(berlin, all, &always);
        assert_eq!(v["status"], "optimal", "{args:?}");
        assert_eq!(v["gap"], 0.0, "{args:?}");
        assert_eq!(v["lower_bound"], v["distance"], "{args:?}");
        let lp = &v["lp_bound"];
        assert_eq!(lp["status"], "solved", "{args:?}: {lp}");
        let value = lp["value"].as_f64().unwrap();
        // A bound, and not the optimum itself: the relaxation is fractional on berlin52.
        assert!(
            value <= 7542.0 + 1e-3 && value > 5000.0,
            "{args:?}: {value}"
        );
        assert!(lp["seconds"].as_f64().unwrap() >= 0.0);
        assert_eq!(
            v["stages"].as_array().unwrap().last().unwrap()["lp_status"],
            "solved"
        );
    }
    let never = solve_json(berlin, all, &["--no-lp-bound"]);
    assert_eq!(never["gap"], 0.0);
    assert_eq!(never["lp_bound"]["status"], "skipped");
    assert!(never["lp_bound"]["note"]
        .as_str()
        .unwrap()
        .contains("never"));
    // The Pareto DP is exact: its optimum is its own bound.
    let dp = solve_json(SAMPLE, ["depot", "goal", "c,d"], &["--objective", "lex"]);
    assert_eq!(dp["engine"], "dp");
    assert_eq!(
        (dp["status"].as_str(), dp["gap"].as_f64()),
        (Some("optimal"), Some(0.0))
    );
    // The default runs it beside the search: solved or abandoned, never holding up the answer.
    let auto = solve_json(berlin, all, &[]);
    assert_eq!(auto["gap"], 0.0);
    let status = auto["lp_bound"]["status"].as_str().unwrap();
    let one_core = auto["lp_bound"]["note"]
        .as_str()
        .is_some_and(|n| n.contains("one core"));
    assert!(
        ["solved", "abandoned"].contains(&status) || one_core,
        "{status}"
    );
}

#[test]
fn solve_json_on_edge_list_lex() {
    let mission = ["depot", "goal", "c,d"];
    let v = solve_json(SAMPLE, mission, &["--objective", "lex"]);
    assert_eq!(v["status"], "optimal");
    let stages = v["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 2);
    assert_eq!(stages[0]["name"], "distance");
    assert_eq!(stages[1]["name"], "preference");
    // The lexicographic optimum has the shortest distance.
    assert_eq!(v["distance"], stages[0]["objective"]);
    let w = solve_json(SAMPLE, mission, &["--objective", "lex", "--engine", "dp"]);
    assert_eq!(v["distance"], w["distance"]);
    assert_eq!(v["preference"], w["preference"]);
}

#[test]
fn summary_is_human_readable_and_rounded() {
    on_mission("solve", &repo(SAMPLE), ["depot", "goal", "e"])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("status: optimal").and(predicate::str::contains("walk (")),
        );
    // berlin52's LP bound is 7541.99999...: the summary rounds it, the JSON keeps it.
    let berlin = repo("instances/tsplib/berlin52.tsp");
    let out = on_mission("solve", &berlin, ["1", "1", "all"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("distance: 7542\n"), "{text}");
    let bound_line = text
        .lines()
        .find(|l| l.starts_with("LP relaxation bound:"))
        .expect("an LP bound line");
    let bound = bound_line.split_whitespace().nth(3).unwrap();
    assert!(
        bound.len() <= 8,
        "rounded for people: {bound_line} in {text}"
    );
}

#[test]
fn export_does_not_overwrite_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.lp");
    std::fs::write(&out, "keep me").unwrap();
    let export = |extra: &[&str]| {
        on_mission("export-lp", &repo(SAMPLE), ["depot", "goal", "c"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .assert()
    };
    export(&[])
        .code(2)
        .stderr(predicate::str::contains("exists; pass --force"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
    export(&["--force"]).success();
    assert!(std::fs::read_to_string(&out).unwrap().contains("x_0_1"));
}

/// Bad input: each case exits with the expected code and a message naming the problem.
#[test]
fn bad_input_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let cases: Vec<(PathBuf, [&str; 3], i32, Vec<&str>)> = vec![
        (write("short.tsv", "a b 1\nb c\n"), ["a", "c", ""], 2, vec!["short.tsv:2", "field"]),
        (write("nan.tsv", "a b 1\nb c NaN\n"), ["a", "c", ""], 2, vec!["nan.tsv:2", "distance"]),
        (write("neg.tsv", "a b -3\n"), ["a", "b", ""], 2, vec!["neg.tsv:1", "distance must be finite and >= 0"]),
        (write("word.tsv", "a b x\n"), ["a", "b", ""], 2, vec!["word.tsv:1", "'x' is not a number"]),
        (write("negpref.tsv", "a b 1 -1\n"), ["a", "b", ""], 2, vec!["negpref.tsv:1", "preference"]),
        (write("loop.tsv", "a a 1\n"), ["a", "a", ""], 2, vec!["loop.tsv:1", "self-loop"]),
        // Parallel edges plan (tests/parallel.rs); one whose subdividing label is taken does not.
        (write("par.tsv", "a~b~2 c 1\na b 1\na b 2\n"), ["a", "b", ""], 2, vec!["par.tsv:3", "'a~b~2' would repeat a node label"]),
        (write("empty.tsv", "# nothing\n"), ["a", "b", ""], 2, vec!["empty.tsv", "empty graph"]),
        (write("ok.tsv", "a b 1\nb c 1\n"), ["zz", "c", ""], 2, vec!["start 'zz'"]),
        (write("ok2.tsv", "a b 1\nb c 1\n"), ["a", "yy", ""], 2, vec!["end 'yy'"]),
        (write("ok3.tsv", "a b 1\nb c 1\n"), ["a", "c", "b,q"], 2, vec!["mandatory node 'q'"]),
        (write("disc.tsv", "a b 1\nc d 1\n"), ["a", "b", "d"], 1, vec!["mandatory node 'd' is not reachable"]),
        (write("disc2.tsv", "a b 1\nc d 1\n"), ["a", "d", ""], 1, vec!["end 'd' is not reachable"]),
        (write("bad.json", "{\"format\": \"agvplan-graph\", \"version\": 1,\n \"nodes\": [\n  {\"label\": \"a\"},\n  {\"label\": \"b\"}\n ],\n \"edges\": [\n  {\"u\": \"a\", \"v\": \"q\", \"distance\": 1}\n ]\n}\n"), ["a", "b", ""], 2, vec!["bad.json:7", "unknown node 'q'"]),
        (write("syntax.json", "{\n\"format\": \"agvplan-graph\",\n\"version\": 1,\n\"nodes\": [,\n"), ["a", "b", ""], 2, vec!["syntax.json:4"]),
        (write("v2.json", "{\"format\": \"agvplan-graph\", \"version\": 2, \"nodes\": [], \"edges\": []}"), ["a", "b", ""], 2, vec!["version 2"]),
        (write("bad.tsp", "NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 1 oops\n3 2 2\nEOF\n"), ["1", "1", "all"], 2, vec!["bad.tsp:7", "oops"]),
        // A zero distance is valid data (tests/tsplib.rs); a negative one is not.
        (write("negative.tsp", "NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n1 2\n-1\nEOF\n"), ["1", "1", "all"], 2, vec!["negative.tsp", "distance"]),
        (write("atsp.tsp", "NAME: x\nTYPE: ATSP\nDIMENSION: 3\n"), ["1", "1", "all"], 2, vec!["atsp.tsp:2", "ATSP"]),
    ];
    for (path, mission, code, needles) in cases {
        let assert = on_mission("solve", &path, mission).assert().code(code);
        let out = assert.get_output();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stderr),
            String::from_utf8_lossy(&out.stdout)
        );
        for needle in needles {
            assert!(
                text.contains(needle),
                "{}: expected '{needle}' in: {text}",
                path.display()
            );
        }
    }
}

/// A bad setting exits 2, and the message names the flag to change.
#[test]
fn bad_settings_name_their_flag() {
    let g = repo(SAMPLE);
    for (args, flag) in [
        (vec!["--objective", "lex", "--eps=-1"], "--eps"),
        (vec!["--max-passes", "0"], "--max-passes"),
        (vec!["--time-limit", "0"], "--time-limit"),
        (vec!["--engine", "dp", "--max-passes", "2"], "--engine"),
        (vec!["--engine", "reduced", "--max-passes", "2"], "--engine"),
        (
            vec!["--engine", "scalar-dp", "--objective", "probe"],
            "--engine",
        ),
        (vec!["--objective", "nonsense"], "--objective"),
        (vec!["--cuts", "subtours,odd-cycles"], "--cuts"),
    ] {
        on_mission("solve", &g, ["depot", "goal", ""])
            .args(&args)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(flag));
    }
    // Preference objectives need preferences on every edge.
    on_mission("solve", &repo("instances/tsplib/gr17.tsp"), ["1", "2", ""])
        .args(["--objective", "lex"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("needs a preference"));
}

#[test]
fn pass_limit_infeasible_exits_1() {
    // A star: visiting two leaves from a third passes the centre twice.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("star.tsv");
    std::fs::write(&p, "c x 1\nc y 1\nc z 1\n").unwrap();
    let run = |passes: &str| {
        on_mission("solve", &p, ["x", "x", "y,z"])
            .args(["--max-passes", passes, "--json"])
            .assert()
    };
    run("1")
        .code(1)
        .stdout(predicate::str::contains("at most 1 passes"));
    let out = run("3").success().get_output().stdout.clone();
    assert_eq!(json_of(&out)["distance"], 6.0);
}

/// `-` is standard output (and input), and a closed pipe ends the program quietly.
#[test]
fn unix_manners() {
    // The front's JSON on standard output; the summary then goes to standard error.
    let out = on_mission("pareto", &repo(JACKSBORO), JACKSBORO_MISSION)
        .args(ORACLE)
        .args(["--out", "-"])
        .assert()
        .success()
        .stderr(predicate::str::contains("non-dominated points"))
        .get_output()
        .stdout
        .clone();
    assert!(json_of(&out)["points"].as_array().unwrap().len() >= 2);
    // A model as LP on standard output, then read back from standard input as a graph? No:
    // the graph itself from standard input, with --format.
    let lp = on_mission("export-lp", &repo(SAMPLE), ["depot", "goal", "c"])
        .args(["--out", "-", "--model-format", "lp"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    assert!(String::from_utf8(lp).unwrap().contains("Minimize"));
    let sample = std::fs::read_to_string(repo(SAMPLE)).unwrap();
    let v = success_json(
        on_mission("solve", Path::new("-"), ["depot", "goal", "c,d"])
            .args(["--format", "edgelist", "--json"])
            .write_stdin(sample),
    );
    assert_eq!(v["status"], "optimal");
    // A dataset to standard output, cut off by a reader that stops early: no panic, no
    // error message, the status of a process ended by SIGPIPE.
    let dir = tempfile::tempdir().unwrap();
    let script = format!(
        "'{}' simulate --graph '{}' --missions 2000 --calibration 0 --out - | head -c 100 >/dev/null; echo \"status ${{PIPESTATUS[0]}}\"",
        assert_cmd::cargo::cargo_bin("agvplan").display(),
        repo(JACKSBORO).display()
    );
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(&script)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "status 141");
}

/// The whole pipeline on a small procedural terrain: terrain, simulate, train both learners,
/// evaluate, and plan with learned and oracle preferences.
#[test]
fn terrain_simulate_train_solve_pipeline() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    agvplan()
        .args(["terrain", "--procedural", "70", "--waypoints", "90"])
        .args(["--seed", "2", "--out"])
        .arg(p("g.json"))
        .arg("--map")
        .arg(p("map.png"))
        .assert()
        .success();
    assert!(std::fs::metadata(p("map.png")).unwrap().len() > 1000);
    agvplan()
        .args([
            "simulate",
            "--missions",
            "400",
            "--calibration",
            "5",
            "--graph",
        ])
        .arg(p("g.json"))
        .arg("--out")
        .arg(p("d.csv"))
        .assert()
        .success()
        .stderr(predicate::str::contains("feasible rate"));
    let mission = ["w0", "w5", "w9"];
    for learner in ["mlp", "logistic"] {
        let model = p(&format!("{learner}.json"));
        let metrics = p(&format!("{learner}-metrics.json"));
        agvplan()
            .args(["train", "--quiet", "--model", learner, "--data"])
            .arg(p("d.csv"))
            .arg("--out")
            .arg(&model)
            .arg("--metrics")
            .arg(&metrics)
            .assert()
            .success();
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&metrics).unwrap()).unwrap();
        for split in ["validation", "test"] {
            for key in ["accuracy", "log_loss", "brier", "auc"] {
                let v = m[split][key]
                    .as_f64()
                    .unwrap_or_else(|| panic!("{split}.{key}"));
                assert!(
                    (0.0..=1.0).contains(&v) || key == "log_loss",
                    "{split}.{key} = {v}"
                );
            }
        }
        agvplan()
            .args(["evaluate", "--model"])
            .arg(&model)
            .arg("--data")
            .arg(p("d.csv"))
            .assert()
            .success()
            .stdout(predicate::str::contains("\"auc\""));
        let v = success_json(
            on_mission("solve", &p("g.json"), mission)
                .args(["--objective", "probe", "--weather", "7,3,2", "--json"])
                .arg("--model")
                .arg(&model),
        );
        assert_eq!(v["status"], "optimal");
        assert!(v["preference"].as_f64().unwrap() > 0.0);
    }
    let lex = |extra: &[&str]| {
        on_mission("solve", &p("g.json"), ["w0", "w5", ""])
            .args(["--objective", "lex"])
            .args(extra)
            .assert()
    };
    lex(&["--oracle", "--weather", "7,3,2"]).success();
    // Errors: a corrupt model, a missing weather, a weather out of range, an overwrite.
    std::fs::write(p("bad.json"), "{\"format\": \"agvplan-model\",").unwrap();
    let bad = p("bad.json");
    lex(&["--model", bad.to_str().unwrap(), "--weather", "1,1,1"])
        .code(2)
        .stderr(predicate::str::contains("bad.json"));
    lex(&["--oracle"])
        .code(2)
        .stderr(predicate::str::contains("--weather"));
    lex(&["--oracle", "--weather", "1,11,1"])
        .code(2)
        .stderr(predicate::str::contains(
            "--weather fog must be an integer in 0..=10",
        ));
    agvplan()
        .args(["simulate", "--graph"])
        .arg(p("g.json"))
        .arg("--out")
        .arg(p("d.csv"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--force"));
}

#[test]
fn pareto_and_replan_on_the_default_graph() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str| dir.path().join(name);
    let (json, csv, png, svg) = (file("f.json"), file("f.csv"), file("f.png"), file("f.svg"));
    on_mission("pareto", &repo(JACKSBORO), JACKSBORO_MISSION)
        .args(ORACLE)
        .args(["--eps", "0.1", "--out"])
        .arg(&json)
        .arg("--csv")
        .arg(&csv)
        .arg("--plot")
        .arg(&png)
        .arg("--plot")
        .arg(&svg)
        .assert()
        .success();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let points = v["points"].as_array().unwrap();
    assert!(points.len() >= 2);
    for w in points.windows(2) {
        assert!(w[0]["distance"].as_f64() < w[1]["distance"].as_f64());
        assert!(w[0]["preference"].as_f64() > w[1]["preference"].as_f64());
    }
    // The marked points agree with solve.
    let lex = solve_json(
        JACKSBORO,
        JACKSBORO_MISSION,
        &[
            &ORACLE[..],
            &["--objective", "lex", "--eps", "0.1"],
            &["--engine", "milp", "--no-lp-bound"],
        ]
        .concat(),
    );
    let close = |a: &serde_json::Value, b: &serde_json::Value, tol: f64| {
        (a.as_f64().unwrap() - b.as_f64().unwrap()).abs() < tol
    };
    assert!(close(
        &lex["preference"],
        &v["lex"]["point"]["preference"],
        1e-6
    ));
    assert!(close(
        &lex["distance"],
        &v["lex"]["point"]["distance"],
        1e-3
    ));
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap().lines().count(),
        points.len() + 1
    );
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);

    // Replan from w3 after blocking the edge the plan took next, with a new mandatory node;
    // then the same after planning the mission from w0 first, reusing its searches.
    let replan = |extra: &[&str]| {
        let mut cmd = agvplan();
        cmd.args(["replan", "--graph"])
            .arg(repo(JACKSBORO))
            .args(extra)
            .args(["--current", "w3", "--end", "w12"])
            .args(["--mandatory", "w3,w7,w30,w93", "--visited", "w3"])
            .args(["--block", "w3:w34", "--add-mandatory", "w50"])
            .args(ORACLE)
            .args(["--objective", "lex", "--json"]);
        success_json(&mut cmd)
    };
    let r = replan(&[]);
    assert_eq!(r["status"], "optimal");
    let walk: Vec<&str> = r["walk"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(walk.first(), Some(&"w3"));
    assert_eq!(walk.last(), Some(&"w12"));
    for m in ["w7", "w30", "w93", "w50"] {
        assert!(walk.contains(&m), "{m}");
    }
    assert!(!walk
        .windows(2)
        .any(|s| (s[0], s[1]) == ("w3", "w34") || (s[0], s[1]) == ("w34", "w3")));
    let k = replan(&["--start", "w0"]);
    assert_eq!(k["status"], "optimal");
    for key in ["distance", "preference"] {
        let (a, b) = (k[key].as_f64().unwrap(), r[key].as_f64().unwrap());
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(1.0),
            "{key}: {a} vs {b}"
        );
    }
    assert!(k["reused_searches"].as_u64().is_some());
    assert_eq!(r["reused_searches"].as_u64(), Some(0));
    agvplan()
        .args(["replan", "--graph"])
        .arg(repo(JACKSBORO))
        .args(["--current", "w3", "--end", "w12", "--block", "w3:w4"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no edge w3-w4"));
    agvplan()
        .args(["replan", "--graph"])
        .arg(repo(JACKSBORO))
        .args(["--current", "w3", "--end", "w12", "--recost", "w3:w34=x"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--recost 'w3:w34=x'"));
}

/// The benchmarks are one command group; each writes its Markdown where asked.
#[test]
fn bench_group_writes_markdown() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench.md");
    agvplan()
        .args(["bench", "engines", "--sizes", "30", "--mandatory", "2"])
        .args(["--repeats", "1", "--out"])
        .arg(&out)
        .assert()
        .success();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("agvplan bench engines"), "{text}");
    let predicted = agvplan()
        .args([
            "bench",
            "predict",
            "--edges",
            "300",
            "--repeats",
            "2",
            "--model",
        ])
        .arg(repo("results/model-mlp.json"))
        .args(["--out", "-"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    assert!(String::from_utf8(predicted)
        .unwrap()
        .contains("# Prediction time"));
    // An ONNX model with a dataset and another runtime's times beside: the ratio is theirs.
    let peers = dir.path().join("peers.csv");
    std::fs::write(
        &peers,
        "model,case,rows,seconds\nskl-forest-alone-tensor.onnx,dataset,2000,0.5\n",
    )
    .unwrap();
    let table = agvplan()
        .args(["bench", "predict", "--edges", "300", "--repeats", "2"])
        .arg("--model")
        .arg(repo("tests/fixtures/onnx/skl-forest-alone-tensor.onnx"))
        .arg("--data")
        .arg(repo("tests/fixtures/onnx/evaluate-rows.csv"))
        .arg("--peer-times")
        .arg(&peers)
        .args(["--out", "-"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let table = String::from_utf8(table).unwrap();
    let dataset = table
        .lines()
        .find(|l| l.contains("| dataset: prediction | 2000 |"))
        .unwrap_or_else(|| panic!("{table}"));
    let ratio: f64 = dataset
        .trim_end_matches(" |")
        .rsplit("| ")
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let median: f64 = dataset
        .split(" | ")
        .nth(3)
        .unwrap()
        .trim_end_matches(" ms")
        .parse()
        .unwrap();
    assert!((ratio - median / 1e3 / 0.5).abs() < 0.01, "{dataset}");
    assert!(
        table.contains("| default graph: prediction | 1772 |"),
        "{table}"
    );
    agvplan().args(["bench-predict"]).assert().code(2);
}

#[test]
fn a_tsplib_file_s_fixed_edges_are_named_as_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("fixed.tsp");
    let text = "NAME: fixed\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EUC_2D\nFIXED_EDGES_SECTION\n1 3\n-1\nNODE_COORD_SECTION\n1 0 0\n2 3 0\n3 3 4\n4 0 4\nEOF\n";
    std::fs::write(&p, text).unwrap();
    on_mission("solve", &p, ["1", "1", "all"])
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "FIXED_EDGES_SECTION [[\"1\",\"3\"]] is not part of the mission",
        ));
    // Without the section, no such note.
    let q = dir.path().join("plain.tsp");
    std::fs::write(&q, text.replace("FIXED_EDGES_SECTION\n1 3\n-1\n", "")).unwrap();
    on_mission("solve", &q, ["1", "1", "all"])
        .assert()
        .success()
        .stderr(predicate::str::contains("FIXED_EDGES").not());
}

#[test]
fn version_names_the_release_and_the_commit() {
    let out = agvplan().arg("--version").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let expected = format!("agvplan {} (commit ", env!("CARGO_PKG_VERSION"));
    assert!(text.starts_with(&expected), "{text}");
    let commit = text.trim_end().trim_start_matches(&expected);
    let commit = commit.trim_end_matches(')');
    assert!(
        commit == "unknown"
            || (commit.len() == 12 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "{text}"
    );
}

#[test]
fn a_branch_and_cut_optimum_is_certified_and_others_say_they_are_not() {
    let tsp = |engine: &str| {
        let mut cmd = agvplan();
        cmd.args(["solve", "--graph"])
            .arg(repo("instances/tsplib/gr17.tsp"))
            .args(["--start", "1", "--end", "1", "--mandatory", "all", "--json"])
            .args(["--engine", engine]);
        success_json(&mut cmd)
    };
    let reduced = tsp("reduced");
    assert_eq!(reduced["status"], "optimal");
    assert_eq!(reduced["certified"], true, "{reduced}");
    let bound = reduced["certified_bound"].as_f64().unwrap();
    let distance = reduced["distance"].as_f64().unwrap();
    assert!(
        bound <= distance && bound > distance - 1.0,
        "{bound} {distance}"
    );
    assert_eq!(reduced["stages"][0]["certification"]["certified"], true);
    // The DP proves its optimum by exact enumeration, but computes no safe bound.
    let dp = tsp("dp");
    assert_eq!(dp["status"], "optimal");
    assert_eq!(dp["distance"], reduced["distance"]);
    assert_eq!(dp["certified"], false);
    assert!(dp["certified_bound"].is_null());
}

#[test]
fn bench_tsplib_writes_one_row_an_instance_beside_concorde_and_the_run_before() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench-tsplib.md");
    let run = || {
        agvplan()
            .current_dir(repo(""))
            .args(["bench", "tsplib", "--max-nodes", "17", "--time-limit", "20"])
            .args(["--no-engine-pass", "--out"])
            .arg(&out)
            .assert()
            .success();
        std::fs::read_to_string(&out).unwrap()
    };
    let first = run();
    assert!(first.starts_with("<!-- Written by `agvplan bench tsplib` with agvplan "));
    let rows: Vec<&str> = first
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| instance"))
        .collect();
    assert_eq!(rows.len(), 3, "burma14, ulysses16, gr17: {first}");
    let burma = rows.iter().find(|r| r.starts_with("| burma14 |")).unwrap();
    assert!(burma.contains("| optimal | 3323 | 3323 |"), "{burma}");
    // Concorde's published 0.06 s and 1 node; no run before the first.
    assert!(burma.ends_with("| - | 0.06 s, 1 nodes |"), "{burma}");
    assert!(first.contains("Proven optimal: 3 of 3"), "{first}");
    // The second run reads the first (its --out) and shows its times.
    let second = run();
    let burma = second
        .lines()
        .find(|r| r.starts_with("| burma14 |"))
        .unwrap();
    assert!(
        burma.contains(" s (optimal) | 0.06 s, 1 nodes |"),
        "{burma}"
    );
}

/// Every cut-family choice proves the same optimum (the families only strengthen the LP).
#[test]
fn every_cut_family_choice_proves_the_same_optimum() {
    for graph in ["instances/tsplib/berlin52.tsp", "instances/tsplib/st70.tsp"] {
        let optima: Vec<f64> = ["subtours", "subtours,fast-blossoms", "all"]
            .iter()
            .map(|cuts| {
                let v = success_json(
                    on_mission("solve", &repo(graph), ["1", "1", "all"])
                        .args(["--engine", "reduced", "--cuts", cuts, "--json"]),
                );
                assert_eq!(v["status"], "optimal", "{graph} with {cuts}");
                v["distance"].as_f64().unwrap()
            })
            .collect();
        assert!(
            optima.windows(2).all(|w| w[0] == w[1]),
            "{graph}: {optima:?}"
        );
    }
}

#[test]
fn decision_focused_training_is_seeded_and_its_bad_options_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    agvplan()
        .args([
            "simulate",
            "--missions",
            "300",
            "--calibration",
            "5",
            "--graph",
        ])
        .arg(repo("instances/jacksboro.json"))
        .arg("--out")
        .arg(p("d.csv"))
        .assert()
        .success();
    let train_model = |model: &str, loss: &str, out: &str| {
        let mut cmd = agvplan();
        cmd.args(["train", "--quiet", "--model", model, "--loss", loss])
            .arg("--data")
            .arg(p("d.csv"))
            .arg("--decision-graph")
            .arg(repo("instances/jacksboro.json"))
            .args(["--decision-per-group", "4", "--decision-epochs", "2"])
            .arg("--out")
            .arg(p(out))
            .arg("--metrics")
            .arg(p(&format!("{out}.metrics")));
        cmd
    };
    let train = |loss: &str, out: &str| train_model("logistic", loss, out);
    for (model, loss) in [
        ("logistic", "spo+"),
        ("logistic", "pfyl"),
        ("mlp", "spo+"),
        ("mlp", "pfyl"),
    ] {
        let (a, b) = (
            format!("{model}-{loss}-a.json"),
            format!("{model}-{loss}-b.json"),
        );
        train_model(model, loss, &a)
            .args(["--pfyl-samples", "2"])
            .assert()
            .success();
        train_model(model, loss, &b)
            .args(["--pfyl-samples", "2"])
            .assert()
            .success();
        let read = |n: &str| std::fs::read(p(n)).unwrap();
        assert_eq!(
            read(&a),
            read(&b),
            "{model} {loss}: the same seed gives the same model file"
        );
        let file: serde_json::Value = serde_json::from_slice(&read(&a)).unwrap();
        assert_eq!(file["model"]["kind"], model);
        let metrics = std::fs::read_to_string(p(&format!("{a}.metrics"))).unwrap();
        let m: serde_json::Value = serde_json::from_str(&metrics).unwrap();
        assert_eq!(m["decision"]["instances"], serde_json::json!([12, 4]));
        assert!(m["decision"]["solves"].as_u64().unwrap() > 0, "{loss}");
    }
    // The forest has no gradient: said, not silently BCE.
    agvplan()
        .args([
            "train", "--quiet", "--model", "forest", "--loss", "spo+", "--data",
        ])
        .arg(p("d.csv"))
        .arg("--decision-graph")
        .arg(repo("instances/jacksboro.json"))
        .arg("--out")
        .arg(p("m.json"))
        .assert()
        .failure()
        .stderr(predicate::str::contains("logistic or mlp"));
    agvplan()
        .args([
            "train", "--quiet", "--model", "logistic", "--loss", "pfyl", "--data",
        ])
        .arg(p("d.csv"))
        .arg("--out")
        .arg(p("m.json"))
        .assert()
        .failure()
        .stderr(predicate::str::contains("--decision-graph"));
    // A parameter out of range is named by its flag.
    for (flag, value) in [
        ("--pfyl-samples", "0"),
        ("--pfyl-sigma", "9"),
        ("--decision-traversals", "0"),
        ("--decision-learning-rate", "0"),
    ] {
        train("pfyl", "bad.json")
            .args([flag, value])
            .assert()
            .failure()
            .stderr(predicate::str::contains(format!("error: {flag} ")));
    }
    let decisions = |force: bool| {
        let mut cmd = agvplan();
        cmd.args(["decisions", "--decision-per-group", "2", "--decision-graph"])
            .arg(repo("instances/jacksboro.json"))
            .arg("--out")
            .arg(p("d.npz"));
        if force {
            cmd.arg("--force");
        }
        cmd
    };
    decisions(false).assert().success();
    let npz = std::fs::read(p("d.npz")).unwrap();
    assert_eq!(&npz[..2], b"PK", "a .npz is a zip archive");
    decisions(false)
        .assert()
        .failure()
        .stderr(predicate::str::contains("exists"));
    decisions(true).assert().success();
    agvplan()
        .args(["decisions", "--decision-per-group", "0", "--decision-graph"])
        .arg(repo("instances/jacksboro.json"))
        .arg("--out")
        .arg(p("e.npz"))
        .assert()
        .failure()
        .stderr(predicate::str::contains("--decision-per-group"));
}
