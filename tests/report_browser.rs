//! The interactive report in a real browser: headless Chromium (Debian's `chromium`) driven
//! over the DevTools protocol. Loads the report of a mission on the shipped terrain, selects
//! other front points with the arrow keys and by clicking, checks that the drawn walk and the
//! numbers change, and saves a screenshot to `results/report-screenshot.png`.
//!
//! Without a browser the test says so loudly and passes, except in CI (`CI=true`), where a
//! missing browser fails it.

use assert_cmd::Command;
use headless_chrome::protocol::cdp::Page::CaptureScreenshotFormatOption;
use headless_chrome::{Browser, LaunchOptions, Tab};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("AGVPLAN_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .into_iter()
    .map(PathBuf::from)
    .find(|p| p.exists())
}

fn text(tab: &Tab, js: &str) -> String {
    let v = tab.evaluate(js, false).expect("evaluate");
    match v.value {
        Some(serde_json::Value::String(s)) => s,
        _ => panic!("{js} gave {v:?}"),
    }
}

fn state(tab: &Tab) -> (String, String, String) {
    (
        text(tab, "document.getElementById('walk').getAttribute('d')"),
        text(tab, "document.getElementById('sel-distance').textContent"),
        text(tab, "document.getElementById('sel-index').textContent"),
    )
}

/// The browser to run, or `None` (the test then passes, saying so loudly) outside CI; in CI
/// a missing browser fails the test.
fn chromium_or_skip() -> Option<PathBuf> {
    let found = chromium();
    if found.is_none() {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!(
                "CI=true but no Chromium found: .ci/run must install chromium and chromium-driver"
            );
        }
        eprintln!("\n*** SKIPPED: no Chromium (/usr/bin/chromium); apt-get install -y chromium chromium-driver to run the browser test ***\n");
    }
    found
}

/// Opens the report `html` in headless Chromium and waits for its script to have run
/// (`ready` says what that shows); the browser must outlive the tab.
fn open(browser_path: PathBuf, html: &Path, ready: &str) -> (Browser, Arc<Tab>) {
    let options = LaunchOptions::default_builder()
        .path(Some(browser_path))
        .sandbox(false)
        .window_size(Some((1480, 1000)))
        .build()
        .unwrap();
    let browser = Browser::new(options).expect("launch Chromium");
    let tab = browser.new_tab().unwrap();
    tab.navigate_to(&format!("file://{}", html.display()))
        .unwrap()
        .wait_until_navigated()
        .unwrap();
    tab.wait_for_element("body[data-ready='1']").expect(ready);
    (browser, tab)
}

#[test]
fn report_selects_points_in_a_real_browser() {
    let Some(browser_path) = chromium_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("mission.html");
    Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args([
            "report",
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
            "--model",
            "results/model-mlp.json",
        ])
        .args(["--weather", "6,2,3", "--out"])
        .arg(&html)
        .assert()
        .success();
    let (_browser, tab) = open(browser_path, &html, "the report's script ran");
    let first = state(&tab);
    assert!(
        first.0.starts_with('M') && first.0.contains('L'),
        "a walk is drawn: {first:?}"
    );
    let count: usize = text(
        &tab,
        "String(JSON.parse(document.getElementById('report-data').textContent).points.length)",
    )
    .parse()
    .unwrap();
    assert!(count >= 2, "the front has {count} points");
    // Keys: the next point (or the previous one, at the end of the front).
    tab.press_key("ArrowRight").unwrap();
    let mut after_key = state(&tab);
    if after_key == first {
        tab.press_key("ArrowLeft").unwrap();
        tab.press_key("ArrowLeft").unwrap();
        after_key = state(&tab);
    }
    assert_ne!(after_key.0, first.0, "the arrow keys change the drawn walk");
    assert_ne!(
        after_key.1, first.1,
        "the arrow keys change the distance shown"
    );
    // A click on a point not covered by its neighbours, other than the selected one.
    let target: usize = text(
        &tab,
        "String([...document.querySelectorAll('.pt')].findIndex(function (c) { \
           var r = c.getBoundingClientRect(); \
           return !c.classList.contains('selected') && \
             document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2) === c; }))",
    )
    .parse()
    .unwrap_or_else(|e| panic!("no clickable point: {e}"));
    tab.find_element(&format!("#pt-{target}"))
        .unwrap()
        .click()
        .unwrap();
    let clicked = state(&tab);
    assert_eq!(
        clicked.2,
        format!("{} of {count}", target + 1),
        "the click selects the point"
    );
    assert_ne!(clicked.0, after_key.0, "the click changes the drawn walk");
    let distance: f64 = clicked.1.trim_end_matches(" m").parse().unwrap();
    let expected = text(&tab, &format!("String(JSON.parse(document.getElementById('report-data').textContent).points[{target}].distance.toFixed(1))"));
    assert_eq!(
        format!("{distance:.1}"),
        expected,
        "the numbers are the clicked point's"
    );
    let png = tab
        .capture_screenshot(CaptureScreenshotFormatOption::Png, None, None, true)
        .unwrap();
    assert!(png.len() > 10_000, "a screenshot of the page");
    std::fs::write(repo("results/report-screenshot.png"), png).unwrap();
}

/// A label that is markup and script, where a report writes labels.
const HOSTILE: &str = "</script><img src=x onerror=document.title=\"PWNED\"><b>w0</b>";

#[test]
fn labels_that_are_markup_run_no_script_and_render_as_text() {
    let Some(browser_path) = chromium_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // The shipped graph with its start node relabelled, under a file name that is markup too.
    let shipped = std::fs::read_to_string(repo("instances/jacksboro.json")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&shipped).unwrap();
    let quoted = |v: &serde_json::Value| v.as_str() == Some("w0");
    for n in doc["nodes"].as_array_mut().unwrap() {
        if quoted(&n["label"]) {
            n["label"] = HOSTILE.into();
        }
    }
    for e in doc["edges"].as_array_mut().unwrap() {
        for end in ["u", "v"] {
            if quoted(&e[end]) {
                e[end] = HOSTILE.into();
            }
        }
    }
    // The DEM path is relative to the repository.
    let graph = dir.path().join("<i>map<i>.json");
    std::fs::write(&graph, doc.to_string()).unwrap();
    let html = dir.path().join("hostile.html");
    Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .arg("report")
        .arg("--graph")
        .arg(&graph)
        .args(["--start", HOSTILE, "--end", "w10", "--mandatory", "w50"])
        .args(["--oracle", "--weather", "6,2,3", "--out"])
        .arg(&html)
        .assert()
        .success();
    let page = std::fs::read_to_string(&html).unwrap();
    // The data block holds the labels as JSON strings (with `</` escaped); nowhere else may
    // the label appear as markup.
    let start = page.find("<script id=\"report-data\"").unwrap();
    let end = start + page[start..].find("</script>").unwrap();
    assert!(
        !page[start..end].contains("</script"),
        "the data block ends early"
    );
    let outside = format!("{}{}", &page[..start], &page[end..]);
    assert!(
        !outside.contains("<img src=x"),
        "the label is written as markup"
    );
    assert!(
        page.contains("Content-Security-Policy"),
        "the report declares its policy"
    );
    let (_browser, tab) = open(browser_path, &html, "the report's own script still runs");
    assert_ne!(
        text(&tab, "document.title"),
        "PWNED",
        "the label's script ran"
    );
    assert_eq!(
        text(
            &tab,
            "String(document.querySelectorAll('img, b, i').length)"
        ),
        "0",
        "the label or file name rendered as markup"
    );
    assert!(
        text(&tab, "document.querySelector('p').textContent").contains(HOSTILE),
        "the label shows as text"
    );
}
