//! Bring your own learner: every exporter's model (`tests/fixtures/onnx/`, made by
//! `scripts/make_onnx_fixtures.py`) gives the predictions onnxruntime gave, to 1e-5; broken and
//! unsupported models are refused with the file and the operator named; features out and
//! preferences in give the same plan as `--model`; an extra ONNX learner joins the experiment.

use agvplan::learn::model_file::AnyModel;
use agvplan::learn::onnx::{OnnxModel, OnnxOutput};
use agvplan::learn::Predict;
use assert_cmd::Command;
use ndarray::Array2;
use predicates::prelude::*;
use prost::Message;
use std::path::PathBuf;
use tract_onnx::pb;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn agvplan() -> Command {
    Command::cargo_bin("agvplan").unwrap()
}

const FIXTURES: &str = "tests/fixtures/onnx";

/// The manifest's rows: name, exporter, model, features, input type, reading.
fn manifest() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(repo(&format!("{FIXTURES}/manifest.csv"))).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// A fixture's probe rows and onnxruntime's probabilities.
fn probe(name: &str) -> (Array2<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(repo(&format!("{FIXTURES}/{name}.csv"))).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let width = rows[0].len() - 1;
    let mut x = Array2::zeros((rows.len(), width));
    for (i, r) in rows.iter().enumerate() {
        for j in 0..width {
            x[[i, j]] = r[j];
        }
    }
    (x, rows.iter().map(|r| r[width]).collect())
}

#[test]
fn every_exporter_s_model_gives_onnxruntime_s_predictions() {
    let rows = manifest();
    let names: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    // Every kind the fixtures promise is there: six scikit-learn classifiers, alone and in three
    // pipelines, with ZipMap on and off; double inputs; XGBoost, LightGBM, PyTorch.
    for clf in ["logistic", "mlp", "forest", "extra", "gboost", "histgb"] {
        for pre in ["alone", "standard", "minmax", "imputer"] {
            for out in ["zipmap", "tensor"] {
                let name = format!("skl-{clf}-{pre}-{out}");
                assert!(names.contains(&name.as_str()), "missing fixture {name}");
            }
        }
    }
    for name in [
        "skl-logistic-standard-double",
        "skl-mlp-standard-double",
        "skl-forest-standard-double",
        "skl-forest-regressor",
        "skl-logistic-normalizer-zipmap",
        "xgboost",
        "lightgbm-zipmap",
        "lightgbm-tensor",
        "torch-sigmoid",
        "torch-sigmoid-double",
        "torch-logit",
        "torch-hardswish",
    ] {
        assert!(names.contains(&name), "missing fixture {name}");
    }
    let mut failures = Vec::new();
    for row in &rows {
        let (name, width, reading) = (&row[0], row[3].parse::<usize>().unwrap(), &row[5]);
        let reading = if reading == "logit" {
            OnnxOutput::Logit
        } else {
            OnnxOutput::Auto
        };
        let path = repo(&format!("{FIXTURES}/{name}.onnx"));
        let model = match OnnxModel::load(&path, reading) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        assert_eq!(model.feature_set().names().len(), width, "{name}");
        // Only the network with HardSwish needs tract; every other model runs natively.
        let expected = if name == "torch-hardswish" {
            "tract"
        } else {
            "native"
        };
        assert_eq!(model.runtime_name(), expected, "{name}");
        let (x, want) = probe(name);
        let got = model.predict_feasible(&x);
        // NaN only where onnxruntime gave NaN; else within 1e-5.
        let worst = got
            .iter()
            .zip(&want)
            .map(|(g, w)| match (g.is_nan(), w.is_nan()) {
                (true, true) => 0.0,
                (false, false) => (g - w).abs(),
                _ => f64::INFINITY,
            })
            .fold(0.0, f64::max);
        if worst > 1e-5 {
            failures.push(format!("{name}: off by {worst}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `agvplan evaluate` on 2,000 held-out rows gives the accuracy scikit-learn reported for each
/// of its models exported with skl2onnx's defaults (the StandardScaler + MLP pipeline among
/// them), to 0.1 point.
#[test]
fn evaluate_gives_scikit_learn_s_accuracy() {
    let text = std::fs::read_to_string(repo(&format!("{FIXTURES}/accuracy.csv"))).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert!(
        rows.iter().any(|r| r[0] == "skl-mlp-standard-zipmap"),
        "{text}"
    );
    for r in rows {
        let out = agvplan()
            .args(["evaluate", "--model"])
            .arg(repo(&format!("{FIXTURES}/{}.onnx", r[0])))
            .arg("--data")
            .arg(repo(&format!("{FIXTURES}/evaluate-rows.csv")))
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let scores: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(
            scores["rows"].as_u64().unwrap().to_string(),
            r[1],
            "{}",
            r[0]
        );
        let (ours, theirs) = (
            scores["accuracy"].as_f64().unwrap(),
            r[2].parse::<f64>().unwrap(),
        );
        assert!(
            (ours - theirs).abs() <= 0.001,
            "{}: agvplan {ours}, scikit-learn {theirs}",
            r[0]
        );
    }
}

#[test]
fn declaring_a_reading_the_output_does_not_have_is_an_error() {
    let path = repo(&format!("{FIXTURES}/skl-logistic-alone-tensor.onnx"));
    let e = OnnxModel::load(&path, OnnxOutput::Logit)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("skl-logistic-alone-tensor.onnx") && e.contains("does not read as Logit"),
        "{e}"
    );
    let zipmap = repo(&format!("{FIXTURES}/skl-forest-alone-zipmap.onnx"));
    let e = OnnxModel::load(&zipmap, OnnxOutput::Probability)
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not read as Probability"), "{e}");
    // Reading it as classes, as Auto does, works.
    OnnxModel::load(&zipmap, OnnxOutput::Classes).unwrap();
}

/// A one-node model `[N, 5] -> op -> [N, 2]` of the given domain and operator.
fn one_node_model(domain: &str, op: &str) -> Vec<u8> {
    let tensor = |name: &str, width: i64| pb::ValueInfoProto {
        name: name.into(),
        r#type: Some(pb::TypeProto {
            denotation: String::new(),
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                elem_type: 1,
                shape: Some(pb::TensorShapeProto {
                    dim: [None, Some(width)]
                        .into_iter()
                        .map(|d| pb::tensor_shape_proto::Dimension {
                            denotation: String::new(),
                            value: d.map(pb::tensor_shape_proto::dimension::Value::DimValue),
                        })
                        .collect(),
                }),
            })),
        }),
        ..Default::default()
    };
    let model = pb::ModelProto {
        ir_version: 8,
        opset_import: vec![
            pb::OperatorSetIdProto {
                domain: String::new(),
                version: 17,
            },
            pb::OperatorSetIdProto {
                domain: "ai.onnx.ml".into(),
                version: 3,
            },
        ],
        graph: Some(pb::GraphProto {
            node: vec![pb::NodeProto {
                input: vec!["x".into()],
                output: vec!["p".into()],
                op_type: op.into(),
                domain: domain.into(),
                ..Default::default()
            }],
            input: vec![tensor("x", 5)],
            output: vec![tensor("p", 2)],
            ..Default::default()
        }),
        ..Default::default()
    };
    model.encode_to_vec()
}

#[test]
fn an_operator_agvplan_does_not_evaluate_is_named_with_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let ml = dir.path().join("svm.onnx");
    std::fs::write(&ml, one_node_model("ai.onnx.ml", "SVMClassifier")).unwrap();
    let e = OnnxModel::load(&ml, OnnxOutput::Auto)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("svm.onnx") && e.contains("ai.onnx.ml.SVMClassifier"),
        "{e}"
    );
    // A standard operator neither agvplan nor tract knows: both are said.
    let std_op = dir.path().join("unknown.onnx");
    std::fs::write(&std_op, one_node_model("", "NoSuchOperator")).unwrap();
    let e = OnnxModel::load(&std_op, OnnxOutput::Auto)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown.onnx") && e.contains("ai.onnx.NoSuchOperator") && e.contains("tract"),
        "{e}"
    );
}

#[test]
fn a_tensor_that_promises_more_than_the_file_holds_is_refused_before_allocating() {
    let mut model = pb::ModelProto::decode(
        std::fs::read(repo(&format!("{FIXTURES}/skl-mlp-alone-tensor.onnx")))
            .unwrap()
            .as_slice(),
    )
    .unwrap();
    // 2^40 floats (4 TiB) promised, a few bytes held.
    model.graph.as_mut().unwrap().initializer[0].dims = vec![1 << 20, 1 << 20];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bomb.onnx");
    std::fs::write(&path, model.encode_to_vec()).unwrap();
    let e = OnnxModel::load(&path, OnnxOutput::Auto)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bomb.onnx") && e.contains("elements"), "{e}");
    // Shapes that fit the limit but not the data are refused too.
    model.graph.as_mut().unwrap().initializer[0].dims = vec![3, 7];
    std::fs::write(&path, model.encode_to_vec()).unwrap();
    let e = OnnxModel::load(&path, OnnxOutput::Auto)
        .unwrap_err()
        .to_string();
    assert!(e.contains("asks for 21 elements"), "{e}");
}

#[test]
fn bad_onnx_files_are_reported_with_their_name() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read(repo(&format!("{FIXTURES}/skl-logistic-alone-tensor.onnx"))).unwrap();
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
            repo(&format!("{FIXTURES}/skl-forest-standard-zipmap.onnx")).display()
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
