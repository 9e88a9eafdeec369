//! The decision-focused learners against their BCE twins (`results/decision-focused.md`): for
//! each protocol, feature set and weather class at the +30 % budget, the share of the
//! oracle's cut each learner captures and its normalised regret, with paired bootstrap
//! intervals, the difference to the twin with its interval, and what each fit did (epochs
//! kept, validation figure, decisions solved, training time) from its metrics file.
//!
//! The twins: `LR` for `LR-SPO+` and `LR-PFYL`, `LR-ext` for their `-ext` ones, `NN` and
//! `NN-ext` for the network's
//! ([`super::learners::LEARNERS`]). The oracle's own rate is timed by `agvplan bench
//! decisions` (`results/bench-decisions.md`).

use super::bootstrap::{self, Bootstrap, Interval};
use super::format::{points_with, share_with};
use super::protocol::Protocol;
use super::tradeoff::{by_instance, paired, read_rows, stream, TradeoffRow, ORACLE};
use crate::error::Result;
use crate::io::files::write_new;
use crate::sim::WeatherClass;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The budget the comparison is read at (the and the README's +30 %).
pub const BUDGET: f64 = 0.3;

/// Each feature set's BCE twin and its decision-focused learners, by experiment name and the
/// model file's stem.
pub const FAMILIES: [(&str, [(&str, &str); 3]); 4] = [
    (
        "logistic regression, paper features",
        [
            ("LR", "logistic"),
            ("LR-SPO+", "logistic-spo"),
            ("LR-PFYL", "logistic-pfyl"),
        ],
    ),
    (
        "logistic regression, extended features",
        [
            ("LR-ext", "logistic-extended"),
            ("LR-SPO+-ext", "logistic-extended-spo"),
            ("LR-PFYL-ext", "logistic-extended-pfyl"),
        ],
    ),
    (
        "the network, paper features",
        [
            ("NN", "mlp"),
            ("NN-SPO+", "mlp-spo"),
            ("NN-PFYL", "mlp-pfyl"),
        ],
    ),
    (
        "the network, extended features",
        [
            ("NN-ext", "mlp-extended"),
            ("NN-SPO+-ext", "mlp-extended-spo"),
            ("NN-PFYL-ext", "mlp-extended-pfyl"),
        ],
    ),
];

/// The capture and regret of one learner in one class, and its capture's difference to the
/// twin, each with its paired interval.
struct Comparison {
    capture: f64,
    capture_interval: Option<Interval>,
    regret: f64,
    regret_interval: Option<Interval>,
    /// Capture minus the twin's (points of the oracle's cut), and its interval.
    versus_twin: f64,
    versus_twin_interval: Option<Interval>,
}

/// `learner` against `twin` in `class` at [`BUDGET`], on the same bootstrap draws as the
/// trade-off table; `None` when a curve is missing or the oracle cuts nothing.
fn compare(
    rows: &[TradeoffRow],
    class: &str,
    learner: &str,
    twin: &str,
    settings: &Bootstrap,
) -> Option<Comparison> {
    let pco = by_instance(rows, class, ORACLE, 0.0);
    let oracle = by_instance(rows, class, ORACLE, BUDGET);
    let own = by_instance(rows, class, learner, BUDGET);
    let other = by_instance(rows, class, twin, BUDGET);
    let v = paired(&[&own, &other, &pco, &oracle])?;
    let all: Vec<usize> = (0..v[0].len()).collect();
    let capture = |l: &[f64], d: &[usize]| bootstrap::capture_on(l, &v[2], &v[3], d);
    let full = capture(&v[0], &all);
    if !full.is_finite() || v[0].is_empty() {
        return None;
    }
    let draws = bootstrap::draws(all.len(), settings, stream(class, BUDGET));
    let interval = |f: &dyn Fn(&[usize]) -> f64| {
        let s: Vec<f64> = draws.iter().map(|d| f(d)).collect();
        bootstrap::percentile(&s, settings.resamples, settings.level)
    };
    Some(Comparison {
        capture: full,
        capture_interval: interval(&|d| capture(&v[0], d)),
        regret: bootstrap::regret_on(&v[0], &v[3], &all),
        regret_interval: interval(&|d| bootstrap::regret_on(&v[0], &v[3], d)),
        versus_twin: full - capture(&v[1], &all),
        versus_twin_interval: interval(&|d| capture(&v[0], d) - capture(&v[1], d)),
    })
}

/// What a decision-focused fit did, from its metrics file: `best epoch / epochs run`, the
/// validation figure before and at the kept epoch, the decisions solved, the training's
/// seconds as its metrics file recorded them (the BCE twin's included) and decisions solved
/// a second of that (the gradient steps and validation counted in: a lower bound on the
/// oracle's rate).
fn fit_summary(metrics: &Path) -> Result<Option<String>> {
    if !metrics.exists() {
        return Ok(None);
    }
    let text = crate::io::files::read_text(metrics)?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        let at = crate::error::Location::new(Some(metrics.to_path_buf()), Some(e.line()));
        crate::error::Error::parse(at, format!("not a metrics file: {e}"))
    })?;
    let d = &v["decision"];
    let (Some(best), Some(valid), Some(solves)) = (
        d["best_epoch"].as_u64(),
        d["valid_interventions"].as_array(),
        d["solves"].as_u64(),
    ) else {
        return Ok(None);
    };
    let at = |k: usize| valid.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
    let seconds = v["train_seconds"].as_f64().unwrap_or(f64::NAN);
    Ok(Some(format!(
        "{} | {best} of {} | {:.3} -> {:.3} | {solves} | {seconds:.0} | {:.0}",
        d["params"]["loss"].as_str().unwrap_or("-"),
        valid.len().saturating_sub(1),
        at(0),
        at(best as usize),
        solves as f64 / seconds
    )))
}

/// The report of one protocol's curves (`rows`) and model files in `models`.
fn protocol_section(rows: &[TradeoffRow], models: &Path, settings: &Bootstrap) -> Result<String> {
    let mut out = String::new();
    for (features, [twin, learners @ ..]) in FAMILIES {
        let _ = writeln!(
            out,
            "\n### {features}\n\n| learner | class | captured | regret | vs {} (points) |\n|---|---|---|---|---|",
            twin.0
        );
        for (name, _) in std::iter::once(&twin).chain(learners.iter()) {
            for class in WeatherClass::ALL.map(|c| c.name()) {
                let Some(c) = compare(rows, class, name, twin.0, settings) else {
                    continue;
                };
                let vs = if *name == twin.0 {
                    "-".to_string()
                } else {
                    points_with(c.versus_twin, c.versus_twin_interval)
                };
                let _ = writeln!(
                    out,
                    "| {name} | {class} | {} | {} | {vs} |",
                    share_with(c.capture, c.capture_interval),
                    share_with(c.regret, c.regret_interval)
                );
            }
        }
        let _ = writeln!(
            out,
            "\n| learner | loss | best epoch of run | validation interventions (start -> kept) | decisions solved | training s | decisions a second in training |\n|---|---|---|---|---|---|---|"
        );
        for (name, stem) in learners {
            if let Some(s) = fit_summary(&models.join(format!("metrics-{stem}.json")))? {
                let _ = writeln!(out, "| {name} | {s} |");
            }
        }
    }
    Ok(out)
}

/// Writes `dir/decision-focused.md` from each protocol's `dir/NAME/tradeoff-runs.csv` (the curves) and the
/// metrics files beside the models in `results`; `None` when no protocol has a
/// decision-focused learner's curve.
pub fn write_decision_report(
    dir: &Path,
    results: &Path,
    settings: &Bootstrap,
    force: bool,
) -> Result<Option<PathBuf>> {
    let mut body = String::new();
    for p in Protocol::ALL {
        let curves = dir.join(p.name()).join("tradeoff-runs.csv");
        if !curves.exists() {
            continue;
        }
        let rows = read_rows(&curves)?;
        if !rows.iter().any(|r| r.learner == FAMILIES[0].1[1].0) {
            continue;
        }
        let _ = writeln!(body, "\n## Protocol {}: {}", p.name(), p.description());
        body.push_str(&protocol_section(&rows, &p.model_dir(results), settings)?);
    }
    if body.is_empty() {
        return Ok(None);
    }
    let mut out = crate::provenance::markdown_stamp(super::pipeline::EXPERIMENT);
    let _ = write!(
        out,
        "# Decision-focused learners against their BCE twins\n\n\
         Generated by `agvplan experiment`. At the +{:.0} % distance budget, per weather class: \
         the share of the oracle's cut captured (PCO minus learner over PCO minus oracle, mean \
         expected interventions), the normalised regret (learner minus oracle over oracle, \
         expected interventions under the true costs) and the capture's difference to the BCE \
         twin, each with its paired {:.0} % bootstrap interval ({} resamples over the class's \
         missions). The fits start from the twin and keep their best validation epoch (0: the \
         twin's own weights). Training seconds are those the metrics files recorded (2 cores; \
         machine figures, the rest is deterministic); the oracle alone: \
         `results/bench-decisions.md`.\n",
        100.0 * BUDGET,
        100.0 * settings.level,
        settings.resamples
    );
    out.push_str(&body);
    let path = dir.join("decision-focused.md");
    write_new(&path, out.as_bytes(), force)?;
    Ok(Some(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(instance: u32, learner: &str, budget: f64, expected: f64) -> TradeoffRow {
        TradeoffRow {
            instance,
            group: "fine".into(),
            learner: learner.into(),
            budget,
            distance: 1.0,
            interventions: 0,
            interventions_mean100: expected,
            interventions_expected: expected,
        }
    }

    #[test]
    fn a_learner_is_read_against_its_twin_on_the_same_missions() {
        let mut rows = Vec::new();
        for i in 0..6 {
            let spread = f64::from(i) * 0.1;
            rows.push(row(i, ORACLE, 0.0, 3.0 + spread));
            rows.push(row(i, ORACLE, BUDGET, 1.0 + spread));
            rows.push(row(i, "LR", BUDGET, 2.0 + spread));
            rows.push(row(i, "LR-SPO+", BUDGET, 1.5 + spread));
        }
        let settings = Bootstrap {
            resamples: 200,
            ..Bootstrap::default()
        };
        let c = compare(&rows, "fine", "LR-SPO+", "LR", &settings).unwrap();
        // PCO 3, oracle 1, learner 1.5, twin 2 (plus the same spread on each mission).
        assert!((c.capture - 0.75).abs() < 1e-12);
        assert!((c.versus_twin - 0.25).abs() < 1e-12);
        let mean_oracle = 1.25;
        assert!((c.regret - 0.5 / mean_oracle).abs() < 1e-12);
        // Every mission differs by the same amount: the paired interval is that point.
        let i = c.versus_twin_interval.unwrap();
        assert!((i.low - 0.25).abs() < 1e-12 && (i.high - 0.25).abs() < 1e-12);
        let i = c.capture_interval.unwrap();
        assert!(i.low <= 0.75 && 0.75 <= i.high);
        // A learner without curves, or a class without missions: nothing to compare.
        assert!(compare(&rows, "fine", "LR-PFYL", "LR", &settings).is_none());
        assert!(compare(&rows, "difficult", "LR-SPO+", "LR", &settings).is_none());
    }
}
