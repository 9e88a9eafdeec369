//! Bring your own learner: an ONNX model made by an outside tool (scikit-learn through skl2onnx,
//! `scripts/make_onnx_fixture.py`) gives the predictions onnxruntime gave; features out and
//! preferences in give the same plan as `--model`; an extra ONNX learner joins the experiment.

use agvplan::learn::data::FeatureSet;
use agvplan::learn::model_file::AnyModel;
use agvplan::learn::onnx::{OnnxModel, OnnxOutput};
use agvplan::learn::Predict;
use assert_cmd::Command;
use ndarray::Array2;
use predicates::prelude::*;
use std::path::PathBuf;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn agvplan() -> Command {
    Command::cargo_bin("agvplan").unwrap()
}

#[test]
fn the_scikit_learn_fixture_gives_onnxruntime_s_predictions() {
    let model = OnnxModel::load(&repo("tests/fixtures/logistic.onnx"), OnnxOutput::Auto).unwrap();
    assert_eq!(model.feature_set(), FeatureSet::Paper);
    let text = std::fs::read_to_string(repo("tests/fixtures/logistic-predictions.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 50);
    let mut x = Array2::zeros((rows.len(), 5));
    for (i, r) in rows.iter().enumerate() {
        for j in 0..5 {
            x[[i, j]] = r[j];
        }
    }
    let p = model.predict_feasible(&x);
    for (got, r) in p.iter().zip(&rows) {
        assert!((got - r[5]).abs() <= 1e-6, "{got} against {}", r[5]);
    }
    // The class-probability reading is what Auto chose; a logit reading of probabilities is
    // accepted too, but declaring a shape the output does not have is an error.
    let e = OnnxModel::load(&repo("tests/fixtures/logistic.onnx"), OnnxOutput::Logit)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("logistic.onnx") && e.contains("does not read as Logit"),
        "{e}"
    );
}

#[test]
fn bad_onnx_files_are_reported_with_their_name() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read(repo("tests/fixtures/logistic.onnx")).unwrap();
    for (name, bytes) in [
        ("empty.onnx", Vec::new()),
        ("half.onnx", good[..good.len() / 2].to_vec()),
        ("text.onnx", b"not a model at all".to_vec()),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, &bytes).unwrap();
        let e = AnyModel::load(&p, OnnxOutput::Auto)
            .unwrap_err()
            .to_string();
        assert!(e.contains(name), "{name}: {e}");
    }
    let missing = AnyModel::load(&dir.path().join("none.onnx"), OnnxOutput::Auto).unwrap_err();
    assert!(missing.to_string().contains("none.onnx"), "{missing}");
}

/// Features out, the shipped MLP's predictions written as a file, planning from that file:
/// the same plan as planning with `--model`.
#[test]
fn features_out_preferences_in_equals_planning_with_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let features = dir.path().join("edges.csv");
    agvplan()
        .args(["features", "--graph"])
        .arg(repo("instances/jacksboro.json"))
        .args(["--weather", "5,6,4", "--out"])
        .arg(&features)
        .assert()
        .success();
    let text = std::fs::read_to_string(&features).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..5], &["edge", "u", "v", "rain", "fog"]);
    assert_eq!(header.len(), 3 + 10);
    // Predict with the shipped MLP on the paper's five columns, as an outside tool would.
    let model = AnyModel::load(&repo("results/model-mlp.json"), OnnxOutput::Auto).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let mut x = Array2::zeros((rows.len(), 5));
    for (i, r) in rows.iter().enumerate() {
        for j in 0..5 {
            x[[i, j]] = r[3 + j].parse().unwrap();
        }
    }
    let p = model.predict_feasible(&x);
    let mut out = String::from("edge,p_feasible\n");
    for (r, p) in rows.iter().zip(&p) {
        out.push_str(&format!("{},{p}\n", r[0]));
    }
    let prefs = dir.path().join("prefs.csv");
    std::fs::write(&prefs, out).unwrap();
    let plan = |source: &[&str], extra: &PathBuf| {
        let out = agvplan()
            .args(["solve", "--graph"])
            .arg(repo("instances/jacksboro.json"))
            .args(["--start", "w0", "--end", "w12", "--mandatory", "w3,w7,w30"])
            .args(["--objective", "lex", "--eps", "0.2", "--json"])
            .args(source)
            .arg(extra)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        serde_json::from_slice::<serde_json::Value>(&out).unwrap()
    };
    let from_file = plan(&["--preferences"], &prefs);
    let from_model = plan(
        &["--weather", "5,6,4", "--model"],
        &repo("results/model-mlp.json"),
    );
    assert_eq!(from_file["walk"], from_model["walk"]);
    let (a, b) = (
        from_file["preference"].as_f64().unwrap(),
        from_model["preference"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{a} against {b}");
    // A broken preferences file names itself and the line.
    std::fs::write(&prefs, "edge,p_feasible\n0,0.5\n0,0.5\n").unwrap();
    agvplan()
        .args(["solve", "--graph"])
        .arg(repo("instances/jacksboro.json"))
        .args([
            "--start",
            "w0",
            "--end",
            "w12",
            "--objective",
            "lex",
            "--preferences",
        ])
        .arg(&prefs)
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("prefs.csv:3").and(predicate::str::contains("appears twice")),
        );
}

/// An extra ONNX learner adds rows to the tables and a curve to the trade-off plots.
#[test]
fn an_onnx_learner_joins_the_experiment() {
    let dir = tempfile::tempdir().unwrap();
    let bench = dir.path().join("bench.json");
    agvplan()
        .args(["benchmark-instances", "--per-group", "1", "--out"])
        .arg(&bench)
        .assert()
        .success();
    agvplan()
        .args(["experiment", "--quiet", "--instances"])
        .arg(&bench)
        .arg("--learner")
        .arg(format!("NN={}", repo("results/model-mlp.json").display()))
        .arg("--learner")
        .arg(format!(
            "SK={}",
            repo("tests/fixtures/logistic.onnx").display()
        ))
        .arg("--out-dir")
        .arg(dir.path())
        .assert()
        .success();
    let t1 = std::fs::read_to_string(dir.path().join("table1.md")).unwrap();
    assert!(t1.contains("| all | SK + PCMCO | 4 |"), "{t1}");
    let t2 = std::fs::read_to_string(dir.path().join("table2.md")).unwrap();
    assert!(t2.contains("| all | SK + PCMCO | 4 |"), "{t2}");
    let curves = std::fs::read_to_string(dir.path().join("tradeoff.md")).unwrap();
    assert!(curves.contains("| SK | +30 % |"), "{curves}");
    assert!(dir.path().join("tradeoff-fine.svg").exists());
}
