//! The README's commands, run as written: the main job (the mission with its GeoJSON and
//! report), the TSPLIB example, and every command of the real-maps section. Each runs in a
//! fresh directory that sees the repository's `instances/`, `results/` and `tests/`.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The commands of the `sh` blocks of a README section, continuation lines joined, as
/// argument lists after the program (`cargo run --release --` or `agvplan`).
fn commands(section: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(repo("README.md")).unwrap();
    let start = text
        .find(section)
        .unwrap_or_else(|| panic!("README has no {section}"));
    let rest = &text[start + section.len()..];
    let body = &rest[..rest.find("\n## ").unwrap_or(rest.len())];
    let mut out = Vec::new();
    for block in body.split("```sh\n").skip(1) {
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

#[test]
fn the_two_commands() {
    let cmds = commands("## The two commands");
    assert_eq!(
        cmds.len(),
        2,
        "the mission and the TSPLIB example: {cmds:?}"
    );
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
    let tsp = run(dir.path(), &cmds[1]);
    assert!(
        tsp.contains("status: optimal (proven)") && tsp.contains("distance: 7542"),
        "{tsp}"
    );
}

#[test]
fn the_real_maps_commands() {
    let cmds = commands("## Real maps");
    assert_eq!(cmds.len(), 5, "{cmds:?}");
    let dir = sandbox();
    for c in &cmds {
        run(dir.path(), c);
    }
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

/// The recipe's agvplan commands, with a StandardScaler + MLP pipeline that skl2onnx exported
/// with its defaults standing in for `train.py`'s model (the experiment and the preferences
/// file are run by `tests/onnx.rs`).
#[test]
fn the_bring_your_own_learner_commands() {
    let cmds = commands("## Bring your own learner");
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
