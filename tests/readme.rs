//! The README's and the user guide's commands, run as written, and their links resolved.
//!
//! The README's main job (the mission with its GeoJSON and report) is run from its section
//! "The two commands"; every `sh,runnable` block of the README and of the guide
//! (`docs/src/*.md`) is run command by command, each file in a fresh directory that sees the
//! repository's `instances/`, `results/` and `tests/`; the recipe of "Bring your own learner"
//! is run with a fixture model standing in for `train.py`'s. Every relative link and mdBook
//! include of the README and the guide must name a file of the repository.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn read(file: &str) -> String {
    std::fs::read_to_string(repo(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// The Markdown files of the guide, by path from the repository's root.
fn guide_files() -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(repo("docs/src"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/src/{n}"))
        .collect();
    files.sort();
    files
}

/// The body of `section` (a heading line) in `text`: up to the next heading of the same level.
fn section<'a>(text: &'a str, heading: &str) -> &'a str {
    let start = text
        .find(heading)
        .unwrap_or_else(|| panic!("no section {heading}"));
    let rest = &text[start + heading.len()..];
    let level = heading.split(' ').next().unwrap();
    let end = rest.find(&format!("\n{level} ")).unwrap_or(rest.len());
    &rest[..end]
}

/// The agvplan commands of the code blocks opened by `fence` (such as "```sh\n") in `body`,
/// continuation lines joined, as argument lists after the program (`cargo run --release --` or
/// `agvplan`).
fn commands(body: &str, fence: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for block in body.split(fence).skip(1) {
        let block = &block[..block.find("```").unwrap()];
        let joined = block.replace("\\\n", " ");
        for line in joined.lines().map(str::trim) {
            let args = if let Some(a) = line.strip_prefix("cargo run --release -- ") {
                a
            } else if let Some(a) = line.strip_prefix("agvplan ") {
                a
            } else {
                continue;
            };
            out.push(args.split_whitespace().map(str::to_string).collect());
        }
    }
    out
}

const RUNNABLE: &str = "```sh,runnable\n";

fn sandbox() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for d in ["instances", "results", "tests"] {
        std::os::unix::fs::symlink(repo(d), dir.path().join(d)).unwrap();
    }
    dir
}

fn run(dir: &Path, args: &[String]) -> String {
    let out = Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "agvplan {} failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs every runnable command of `file` in order in one sandbox; returns it and the outputs.
fn run_runnable(file: &str) -> (tempfile::TempDir, Vec<String>) {
    let cmds = commands(&read(file), RUNNABLE);
    assert!(!cmds.is_empty(), "{file} has no runnable command");
    let dir = sandbox();
    let outputs = cmds.iter().map(|c| run(dir.path(), c)).collect();
    (dir, outputs)
}

#[test]
fn the_two_commands() {
    let readme = read("README.md");
    let body = section(&readme, "## The two commands");
    let cmds = commands(body, "```sh\n");
    assert_eq!(cmds.len(), 1, "the main job: {cmds:?}");
    assert!(body.contains("```sh\ncargo test --release\n```"), "{body}");
    let dir = sandbox();
    let mission = run(dir.path(), &cmds[0]);
    assert!(mission.contains("status: optimal (proven)"), "{mission}");
    let geojson: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("mission.geojson")).unwrap())
            .unwrap();
    assert_eq!(geojson["features"][0]["properties"]["role"], "walk");
    let html = std::fs::read_to_string(dir.path().join("mission.html")).unwrap();
    assert!(html.contains("id=\"report-data\""));
    // Nothing is overwritten without --force.
    let again = Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(dir.path())
        .args(&cmds[0])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
}

#[test]
fn the_readme_examples() {
    let (dir, out) = run_runnable("README.md");
    assert_eq!(out.len(), 3, "{out:?}");
    assert!(
        out[0].contains("status: optimal (proven)") && out[0].contains("distance: 7542"),
        "{}",
        out[0]
    );
    let lex: serde_json::Value = serde_json::from_str(&out[1]).unwrap();
    assert_eq!(lex["status"], "optimal");
    for f in ["front.json", "front.csv", "front.svg"] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
}

#[test]
fn the_getting_started_commands() {
    let (_, out) = run_runnable("docs/src/getting-started.md");
    assert!(out.iter().any(|o| o.contains("distance: 7542")), "{out:?}");
}

#[test]
fn the_planning_commands() {
    let (dir, out) = run_runnable("docs/src/planning.md");
    assert_eq!(out.len(), 4, "{out:?}");
    assert!(dir.path().join("model.lp").exists());
}

#[test]
fn the_real_maps_commands() {
    let (dir, out) = run_runnable("docs/src/maps.md");
    assert_eq!(out.len(), 5, "{out:?}");
    for f in [
        "my-terrain.json",
        "my-terrain.geojson",
        "my-terrain.nav2.geojson",
        "helsinki.json",
        "helsinki.geojson",
        "route.json",
        "front.json",
        "front.geojson",
        "report.html",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
}

/// Every file with a runnable block has a test above that runs it.
#[test]
fn every_runnable_block_is_run() {
    let tested = [
        "README.md",
        "docs/src/getting-started.md",
        "docs/src/planning.md",
        "docs/src/maps.md",
    ];
    let mut files = vec!["README.md".to_string()];
    files.extend(guide_files());
    for f in files {
        if read(&f).contains(RUNNABLE) {
            assert!(
                tested.contains(&f.as_str()),
                "{f}'s runnable blocks run in no test"
            );
        }
    }
}

/// The recipe's agvplan commands, with a StandardScaler + MLP pipeline that skl2onnx exported
/// with its defaults standing in for `train.py`'s model (the experiment and the preferences
/// file are run by `tests/onnx.rs`).
#[test]
fn the_bring_your_own_learner_commands() {
    let cmds = commands(&read("docs/src/own-learner.md"), "```sh\n");
    assert_eq!(cmds.len(), 6, "{cmds:?}");
    assert_eq!(cmds[3][0], "experiment");
    assert_eq!(cmds[5][0], "solve");
    let dir = sandbox();
    std::fs::copy(
        repo("tests/fixtures/onnx/skl-mlp-standard-zipmap.onnx"),
        dir.path().join("my-model.onnx"),
    )
    .unwrap();
    for c in [&cmds[0], &cmds[1], &cmds[2], &cmds[4]] {
        let out = run(dir.path(), c);
        if c[0] == "evaluate" {
            let scores: serde_json::Value = serde_json::from_str(&out).unwrap();
            assert!(scores["accuracy"].as_f64().unwrap() > 0.8, "{out}");
        }
    }
    assert!(dir.path().join("data.csv").exists() && dir.path().join("edges.csv").exists());
}

/// The targets of a Markdown text's relative links (`](target)`, anchors dropped) and of its
/// mdBook includes (`{{#include target}}`), outside code blocks.
fn relative_links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        for piece in line.split("](").skip(1) {
            let target = piece.split(')').next().unwrap().split(' ').next().unwrap();
            let target = target.split('#').next().unwrap();
            let external = ["http://", "https://", "mailto:"]
                .iter()
                .any(|p| target.starts_with(p));
            if !target.is_empty() && !external {
                out.push(target.to_string());
            }
        }
        if let Some(rest) = line.split("{{#include ").nth(1) {
            out.push(rest.split("}}").next().unwrap().trim().to_string());
        }
    }
    out
}

#[test]
fn every_relative_link_resolves() {
    let mut files = vec!["README.md".to_string(), "CHANGELOG.md".to_string()];
    files.extend(guide_files());
    let mut broken = Vec::new();
    for f in &files {
        let base = repo(f).parent().unwrap().to_path_buf();
        for target in relative_links(&read(f)) {
            if !base.join(&target).exists() {
                broken.push(format!("{f}: {target}"));
            }
        }
    }
    assert!(broken.is_empty(), "links to nothing: {broken:#?}");
    // Every chapter is in the book, and the book names no missing chapter.
    let summary = read("docs/src/SUMMARY.md");
    for f in guide_files() {
        let name = f.trim_start_matches("docs/src/");
        assert!(
            name == "SUMMARY.md" || summary.contains(&format!("({name})")),
            "{f} is not in SUMMARY.md"
        );
    }
}

#[test]
fn the_link_reader_sees_links_and_includes() {
    let text = "a [x](a/b.md#c) [y](https://e.org) {{#include ../c.md}}\n```sh\n[z](no.md)\n```\n";
    assert_eq!(relative_links(text), ["a/b.md", "../c.md"]);
}

#[test]
fn the_readme_is_the_short_front_door() {
    let lines = read("README.md").lines().count();
    assert!(lines <= 250, "README.md has {lines} lines (at most 250)");
}

/// The result files' first lines name the command and the commit that wrote them (the
/// hand-written index `results/README.md` and the pictures aside).
#[test]
fn every_result_file_names_its_command_and_commit() {
    let mut unstamped = Vec::new();
    let mut checked = 0;
    let mut stack = vec![repo("results")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let text_file = ["md", "csv", "json", "txt"]
                .iter()
                .any(|e| path.extension().is_some_and(|x| x == *e));
            if !text_file || path == repo("results/README.md") {
                continue;
            }
            checked += 1;
            let text = std::fs::read_to_string(&path).unwrap();
            // The first two lines (a one-line forest model is megabytes: its first 400 bytes).
            let head: String = text.lines().take(2).collect::<Vec<_>>().join("\n");
            let head: String = head.chars().take(400).collect();
            let stamped = (head.contains("Written by `") || head.contains("\"written_by\""))
                && head.contains(" with agvplan ")
                && head.contains("(commit ");
            if !stamped {
                unstamped.push(path.display().to_string());
            }
        }
    }
    assert!(checked > 50, "only {checked} result files found");
    assert!(unstamped.is_empty(), "no provenance line: {unstamped:?}");
}
