//! The learners: gradients are checked in the unit tests; here, what they learn, early
//! stopping, determinism, model files and the logistic probability's class.

use agvplan::learn::logistic::LogisticParams;
use agvplan::learn::mlp::{bce_with_logit, MlpParams};
use agvplan::learn::model_file::{Model, ModelFile};
use agvplan::learn::{Fit, Predict, Samples};
use ndarray::Array2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` rows of 5 features uniform in [-1, 1]; the label is `rule(row)`.
fn synthetic(n: usize, seed: u64, rule: impl Fn(&[f64]) -> bool) -> Samples {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Array2::zeros((n, 5));
    let mut y = Vec::with_capacity(n);
    for i in 0..n {
        let row: Vec<f64> = (0..5).map(|_| rng.random_range(-1.0..1.0)).collect();
        y.push(u8::from(rule(&row)));
        for (j, v) in row.iter().enumerate() {
            x[[i, j]] = *v;
        }
    }
    Samples { x, y }
}

fn accuracy(model: &dyn Predict, s: &Samples) -> f64 {
    let p = model.predict_feasible(&s.x);
    p.iter()
        .zip(&s.y)
        .filter(|(p, &y)| (**p >= 0.5) == (y == 1))
        .count() as f64
        / s.len() as f64
}

/// Checks `params` and fits them on `train` (with `valid` for early stopping), silently.
fn fit<F: Fit>(
    params: agvplan::Result<F>,
    train: &Samples,
    valid: &Samples,
) -> (F::Model, F::History) {
    params
        .unwrap()
        .fit(train, valid, &mut |_, _, _| {})
        .unwrap()
}

#[test]
fn mlp_learns_xor_that_logistic_regression_cannot() {
    let xor = |r: &[f64]| (r[0] > 0.0) != (r[1] > 0.0);
    let (train, valid, test) = (
        synthetic(4000, 1, xor),
        synthetic(1000, 2, xor),
        synthetic(1000, 3, xor),
    );
    let (net, _) = fit(MlpParams::default().check(), &train, &valid);
    let (logit, _) = fit(LogisticParams::default().check(), &train, &valid);
    let (a_mlp, a_lr) = (accuracy(&net, &test), accuracy(&logit, &test));
    assert!(a_mlp > 0.93, "MLP accuracy {a_mlp}");
    assert!(a_lr < 0.65, "logistic accuracy {a_lr}");
}

#[test]
fn early_stopping_restores_the_best_epoch() {
    // Few, noisy rows and a large network: the validation loss turns up soon.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let noisy = |r: &[f64]| r[0] > 0.0;
    let mut train = synthetic(200, 4, noisy);
    for y in train.y.iter_mut() {
        if rng.random::<f64>() < 0.3 {
            *y = 1 - *y;
        }
    }
    let valid = synthetic(500, 5, noisy);
    let params = MlpParams {
        hidden: vec![64, 64, 64],
        learning_rate: 0.1,
        patience: 5,
        ..MlpParams::default()
    };
    let (net, h) = fit(params.check(), &train, &valid);
    assert!(h.epochs > h.best_epoch, "stopped after the best epoch");
    assert_eq!(h.epochs - h.best_epoch, 5, "patience");
    let best = h.valid_loss.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(h.valid_loss[h.best_epoch - 1], best);
    // The returned weights are the best epoch's: recompute their validation loss.
    let p = net.predict_feasible(&valid.x);
    let loss: f64 = p
        .iter()
        .zip(&valid.y)
        .map(|(&p, &y)| bce_with_logit((p / (1.0 - p)).ln(), f64::from(y)))
        .sum::<f64>()
        / valid.len() as f64;
    assert!((loss - best).abs() < 1e-6, "{loss} vs {best}");
}

#[test]
fn same_seed_same_model_byte_for_byte() {
    let rule = |r: &[f64]| r[0] + r[1] * r[2] > 0.0;
    let (train, valid) = (synthetic(1500, 6, rule), synthetic(300, 7, rule));
    let model_json = |seed: u64| {
        let params = MlpParams {
            seed,
            max_epochs: 15,
            ..MlpParams::default()
        };
        let (net, _) = fit(params.check(), &train, &valid);
        ModelFile::new(Model::Mlp(net), serde_json::json!({ "seed": seed })).to_json()
    };
    assert_eq!(model_json(3), model_json(3));
    assert_ne!(
        model_json(3).replace("\"seed\": 4", "\"seed\": 3"),
        model_json(4).replace("\"seed\": 4", "\"seed\": 3")
    );
}

#[test]
fn logistic_probability_is_for_feasible_whatever_the_label_order() {
    for first_label in [0u8, 1] {
        let mut s = synthetic(2000, 8, |r| r[3] > 0.2);
        // Put a row of the chosen label first (linfa picks its classes in order of appearance).
        let i = s.y.iter().position(|&y| y == first_label).unwrap();
        s.y.swap(0, i);
        for j in 0..5 {
            let (a, b) = (s.x[[0, j]], s.x[[i, j]]);
            s.x[[0, j]] = b;
            s.x[[i, j]] = a;
        }
        let (m, _) = fit(LogisticParams::default().check(), &s, &s);
        let probe = Array2::from_shape_vec(
            (2, 5),
            vec![0.0, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 0.0, -0.9, 0.0],
        )
        .unwrap();
        let p = m.predict_feasible(&probe);
        assert!(p[0] > 0.9 && p[1] < 0.1, "first label {first_label}: {p:?}");
    }
}

#[test]
fn model_files_round_trip_and_bad_files_are_rejected() {
    let rule = |r: &[f64]| r[0] > r[1];
    let (train, valid) = (synthetic(800, 10, rule), synthetic(200, 11, rule));
    let params = MlpParams {
        max_epochs: 5,
        ..MlpParams::default()
    };
    let (net, _) = fit(params.check(), &train, &valid);
    let (lr, _) = fit(LogisticParams::default().check(), &train, &valid);
    for model in [Model::Mlp(net), Model::Logistic(lr)] {
        let text = ModelFile::new(model.clone(), serde_json::Value::Null).to_json();
        let back = ModelFile::parse(&text, None).unwrap();
        assert_eq!(back.to_json(), text);
        assert_eq!(
            back.model.predict_feasible(&valid.x),
            model.predict_feasible(&valid.x)
        );
    }
    let good = ModelFile::new(
        Model::Logistic(fit(LogisticParams::default().check(), &train, &valid).0),
        serde_json::Value::Null,
    )
    .to_json();
    let v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        serde_json::to_string_pretty(&w).unwrap()
    };
    let cases = [
        (
            edit(&|w| w["format"] = "other".into()),
            "'format' is 'other'",
        ),
        (edit(&|w| w["version"] = 7.into()), "version 7"),
        (edit(&|w| w["features"][0] = "snow".into()), "features"),
        (
            edit(&|w| w["model"]["weights"] = serde_json::json!([1.0, 2.0])),
            "wrong number of weights",
        ),
        (
            edit(&|w| w["model"]["kind"] = "forest".into()),
            "not a valid model file",
        ),
        (good[..good.len() / 2].to_string(), "not a valid model file"),
    ];
    for (text, needle) in cases {
        let err = ModelFile::parse(&text, None).unwrap_err().to_string();
        assert!(err.contains(needle), "{needle}: {err}");
    }
}
