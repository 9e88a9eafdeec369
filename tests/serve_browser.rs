//! The planner page of `agvplan serve` in a real browser (headless Chromium over the DevTools
//! protocol, as the report's test): click a start, an end and three mandatory nodes, read the
//! plan's distance off the page and compare it with the command line's; click a front point
//! and see the walk change; set where the vehicle is, block an edge and replan; and a graph
//! whose labels are markup runs no script. Saves `results/serve-screenshot.png` (the
//! README's picture).
//!
//! Without a browser the tests say so loudly and pass, except in CI (`CI=true`).

use agvplan::serve::{serve, ServeConfig};
use assert_cmd::Command;
use headless_chrome::protocol::cdp::Page::CaptureScreenshotFormatOption;
use headless_chrome::{Browser, LaunchOptions, Tab};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn chromium_or_skip() -> Option<PathBuf> {
    let found = std::env::var("AGVPLAN_CHROMIUM")
        .map(PathBuf::from)
        .ok()
        .or_else(|| {
            [
                "/usr/bin/chromium",
                "/usr/bin/chromium-browser",
                "/usr/bin/google-chrome",
            ]
            .into_iter()
            .map(PathBuf::from)
            .find(|p| p.exists())
        });
    if found.is_none() {
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "CI=true but no Chromium found: .ci/run must install chromium"
        );
        eprintln!(
            "\n*** SKIPPED: no Chromium (/usr/bin/chromium) for the page's browser test ***\n"
        );
    }
    found
}

fn start(graphs: PathBuf) -> SocketAddr {
    let config = ServeConfig {
        graphs,
        models: repo("results"),
        bind: "127.0.0.1:0".parse().unwrap(),
        ..ServeConfig::default()
    };
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || serve(config, |a| tx.send(a).unwrap()).unwrap());
    rx.recv_timeout(Duration::from_secs(30)).unwrap()
}

fn open(browser: &Browser, url: &str) -> Arc<Tab> {
    let tab = browser.new_tab().unwrap();
    tab.navigate_to(url)
        .unwrap()
        .wait_until_navigated()
        .unwrap();
    tab.wait_for_element("#map circle")
        .expect("the page drew the graph");
    tab
}

fn launch(path: PathBuf) -> Browser {
    let options = LaunchOptions::default_builder()
        .path(Some(path))
        .sandbox(false)
        .window_size(Some((1480, 1000)))
        .build()
        .unwrap();
    Browser::new(options).expect("launch Chromium")
}

fn js(tab: &Tab, expression: &str) -> serde_json::Value {
    let v = tab.evaluate(expression, false).expect("evaluate");
    v.value.unwrap_or(serde_json::Value::Null)
}

/// Polls `expression` until it is true (a page that plans as the user clicks).
fn until(tab: &Tab, expression: &str, what: &str) {
    let started = Instant::now();
    while js(tab, expression) != serde_json::Value::Bool(true) {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "{what}: {}",
            js(tab, "document.getElementById('status').textContent")
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn click(tab: &Tab, selector: &str) {
    tab.find_element(selector)
        .unwrap_or_else(|e| panic!("{selector}: {e}"))
        .click()
        .unwrap_or_else(|e| panic!("click {selector}: {e}"));
}

fn cli(args: &[&str]) -> serde_json::Value {
    let out = Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args(args)
        .output()
        .unwrap();
    serde_json::from_slice(&out.stdout).unwrap()
}

const FLAGS: [&str; 10] = [
    "--objective",
    "lex",
    "--eps",
    "0.1",
    "--weather",
    "6,2,3",
    "--model",
    "results/model-mlp.json",
    "--json",
    "--graph",
];

#[test]
fn the_page_plans_replans_and_shows_the_front_in_a_real_browser() {
    let Some(path) = chromium_or_skip() else {
        return;
    };
    let addr = start(repo("instances"));
    let browser = launch(path);
    let tab = open(&browser, &format!("http://{addr}/"));
    // The README's mission, by clicks: start, end, three mandatory nodes.
    for label in ["w0", "w10", "w50", "w120", "w200"] {
        click(&tab, &format!("circle[data-label='{label}']"));
    }
    until(
        &tab,
        "st.mandatory.length === 3 && document.body.dataset.planned === String(st.seq)",
        "the plan is shown",
    );
    let mut args = FLAGS.to_vec();
    args.extend([
        "instances/jacksboro.json",
        "--start",
        "w0",
        "--end",
        "w10",
        "--mandatory",
        "w50,w120,w200",
    ]);
    let mut solve = vec!["solve"];
    solve.extend(args.iter().copied());
    let want = cli(&solve);
    let shown = js(&tab, "document.getElementById('num-distance').textContent");
    assert_eq!(
        shown,
        format!("{:.1}", want["distance"].as_f64().unwrap()),
        "the page's distance is the CLI's"
    );
    assert_eq!(
        js(&tab, "JSON.stringify(st.plan.walk)"),
        serde_json::Value::from(want["walk"].to_string())
    );
    // A front point other than the plan's: the drawn walk changes.
    let before = js(
        &tab,
        "document.getElementById('walk').getAttribute('points')",
    );
    let target = js(
        &tab,
        "String([...document.querySelectorAll('.pt')].findIndex(function (c) { \
           var r = c.getBoundingClientRect(); var p = JSON.parse(c.querySelector('title').textContent.split(',')[0]); \
           return Math.abs(p - st.plan.distance) > 1 && \
             document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2) === c; }))",
    );
    let target: usize = target
        .as_str()
        .unwrap()
        .parse()
        .expect("a clickable front point");
    click(&tab, &format!("#pt-{target}"));
    let after = js(
        &tab,
        "document.getElementById('walk').getAttribute('points')",
    );
    assert_ne!(before, after, "the clicked point's walk is drawn");
    // The vehicle two steps along; block the edge after the next one (by a click on it); replan.
    let walk: Vec<String> = serde_json::from_value(js(&tab, "JSON.stringify(st.plan.walk)"))
        .map(|s: String| serde_json::from_str(&s).unwrap())
        .unwrap();
    click(&tab, "#vehicle");
    click(&tab, &format!("circle[data-label='{}']", walk[2]));
    let (a, b) = (&walk[3], &walk[4]);
    let edge = js(&tab, &format!(
        "[...document.querySelectorAll('line.ed')].map(l => l.getAttribute('data-edge')).find(k => k === '{a}:{b}' || k === '{b}:{a}')"
    ));
    let edge = edge.as_str().expect("the walk's edge is drawn").to_string();
    let line = tab
        .find_element(&format!("line[data-edge='{edge}']"))
        .unwrap();
    // Clicked at the edge's middle (its end points are covered by nodes).
    let mid = js(&tab, &format!(
        "(function () {{ var r = document.querySelector(\"line[data-edge='{edge}']\").getBoundingClientRect(); return JSON.stringify([r.x + r.width / 2, r.y + r.height / 2]); }})()"
    ));
    let [x, y]: [f64; 2] = serde_json::from_str(mid.as_str().unwrap()).unwrap();
    tab.click_point(headless_chrome::browser::tab::point::Point { x, y })
        .unwrap();
    drop(line);
    assert_eq!(
        js(&tab, "document.getElementById('blocked').textContent"),
        serde_json::Value::from(edge.clone()),
        "the click blocked the edge"
    );
    let visited = js(&tab, "document.getElementById('visited').value");
    click(&tab, "#replan");
    until(
        &tab,
        "document.body.dataset.replanned === String(st.seq)",
        "the replan is shown",
    );
    let mut replan = vec!["replan"];
    replan.extend(args.iter().copied());
    let visited = visited.as_str().unwrap().replace(' ', ",");
    replan.extend([
        "--current",
        &walk[2],
        "--block",
        &edge,
        "--visited",
        &visited,
    ]);
    let want = cli(&replan);
    assert_eq!(
        js(&tab, "document.getElementById('num-distance').textContent"),
        format!("{:.1}", want["distance"].as_f64().unwrap())
    );
    assert_ne!(
        js(
            &tab,
            "document.getElementById('rewalk').getAttribute('points')"
        ),
        serde_json::Value::from("")
    );
    let png = tab
        .capture_screenshot(CaptureScreenshotFormatOption::Png, None, None, true)
        .unwrap();
    assert!(png.len() > 10_000, "a screenshot of the page");
    std::fs::write(repo("results/serve-screenshot.png"), png).unwrap();
}

/// A label that is markup and script.
const HOSTILE: &str = "</script><img src=x onerror=document.title=\"PWNED\"><b>w0</b>";

#[test]
fn labels_that_are_markup_run_no_script_on_the_page() {
    let Some(path) = chromium_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let shipped = std::fs::read_to_string(repo("instances/jacksboro.json")).unwrap();
    std::fs::write(
        dir.path().join("jacksboro.json"),
        shipped.replace("\"w0\"", &serde_json::to_string(HOSTILE).unwrap()),
    )
    .unwrap();
    let addr = start(dir.path().to_path_buf());
    let browser = launch(path);
    let tab = open(&browser, &format!("http://{addr}/"));
    click(&tab, "circle[data-label='w10']");
    let selector = format!(
        "circle[data-label={}]",
        serde_json::to_string(HOSTILE).unwrap()
    );
    tab.find_element(&selector)
        .expect("the node is drawn with its label as an attribute");
    click(&tab, &selector);
    until(
        &tab,
        "document.body.dataset.planned === String(st.seq)",
        "the plan is shown",
    );
    std::thread::sleep(Duration::from_millis(300));
    assert_ne!(
        js(&tab, "document.title"),
        serde_json::Value::from("PWNED"),
        "a label ran as script"
    );
    assert_eq!(
        js(&tab, "document.querySelectorAll('img').length"),
        serde_json::Value::from(0),
        "a label became markup"
    );
    let walk = js(&tab, "document.getElementById('walklabels').textContent");
    assert!(
        walk.as_str().unwrap().contains(HOSTILE),
        "the label shows as text: {walk}"
    );
}
