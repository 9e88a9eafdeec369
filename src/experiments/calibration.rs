//! `agvplan calibrate`: the simulated world measured against its design targets, on the default
//! graph and the benchmark protocol (the benchmark's 50 missions per weather class, up to 10
//! mandatory nodes each).
//!
//! The world is built so that preferences can matter: most risk sits on identifiable edges that
//! routing can avoid, so the paper's claim (learned preferences cut interventions for a little
//! more distance) is testable, not assumed. The targets:
//! - PCO walks (distance only): mean distance 3.5-6 km; expected interventions within 25 % of
//!   the paper's PCO means, 1.6 / 2.3 / 4.1 (fine / moderate / difficult);
//! - headroom: with the true failure probabilities, the least-risk walk within +30 % of the
//!   PCO distance (lex, eps 0.3) cuts the expected interventions by at least 85 / 75 / 35 %;
//! - random faults (glitches) are at most 10 % of fine-weather interventions;
//! - learnability: the network on the paper's five features is at least 5 points above the
//!   majority class and at most 92 % accurate (validation), logistic regression at least 3
//!   points below it.
//!
//! The teacher is calibrated to these targets, never to a planner's or learner's result in the
//! experiment; the learners are trained with their default settings.

use super::benchmark::{generate, DEFAULT_PER_GROUP};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::learn::costs::{apply_oracle, CostKind};
use crate::learn::logistic::LogisticParams;
use crate::learn::mlp::MlpParams;
use crate::learn::train::{train, LearnerKind};
use crate::planning::{solve, Objective, SolveSettings};
use crate::sim::dataset::{planned_walk, simulate, DatasetParams};
use crate::sim::{EdgeConditions, FailureModel, Teacher, WeatherClass};
use serde::Serialize;
use std::fmt::Write;

/// The paper's mean PCO interventions (Table 1), fine / moderate / difficult.
pub const PAPER_PCO_INTERVENTIONS: [f64; 3] = [1.6, 2.3, 4.1];
/// Allowed relative deviation from [`PAPER_PCO_INTERVENTIONS`].
pub const PCO_TOLERANCE: f64 = 0.25;
/// Least headroom (relative cut of expected interventions within +30 % distance) per class.
pub const HEADROOM_TARGETS: [f64; 3] = [0.85, 0.75, 0.35];
/// The distance slack of the headroom measurement.
pub const HEADROOM_EPS: f64 = 0.3;
/// The range of the PCO walks' mean distance, metres.
pub const PCO_DISTANCE_RANGE: [f64; 2] = [3500.0, 6000.0];
/// Largest share of fine-weather expected interventions from random faults.
pub const GLITCH_SHARE_MAX: f64 = 0.10;

/// The figures of one weather class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassFigures {
    /// The class.
    pub class: WeatherClass,
    /// Missions measured.
    pub instances: usize,
    /// Mean distance of the PCO walks, metres.
    pub pco_distance: f64,
    /// Mean expected interventions of the PCO walks.
    pub pco_interventions: f64,
    /// Share of those from random faults.
    pub glitch_share: f64,
    /// Share of the mechanisms' probabilities (traction, ford, mud, perception, wind, timeout,
    /// glitch) summed along the PCO walks: where the risk comes from.
    pub mechanism_shares: [f64; 7],
    /// Mean expected interventions of the least-risk walks within +30 % (true probabilities).
    pub headroom_interventions: f64,
    /// Their mean distance, metres.
    pub headroom_distance: f64,
    /// `1 - headroom_interventions / pco_interventions`.
    pub headroom_cut: f64,
    /// Share of edges whose failure probability is above 0.5, averaged over the missions'
    /// weathers.
    pub risky_edge_share: f64,
}

/// How learnable the world is from the paper's five features.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LearnabilityFigures {
    /// Rows of the default dataset.
    pub rows: usize,
    /// Majority-class rate on the validation split.
    pub majority: f64,
    /// The network's validation accuracy.
    pub network_accuracy: f64,
    /// Logistic regression's validation accuracy.
    pub logistic_accuracy: f64,
}

/// One target, measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// What is measured.
    pub name: String,
    /// The measured value.
    pub measured: f64,
    /// The target, in words.
    pub target: String,
    /// Whether the target is met.
    pub met: bool,
}

/// The whole calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// Per weather class.
    pub classes: Vec<ClassFigures>,
    /// Learnability, if measured.
    pub learnability: Option<LearnabilityFigures>,
    /// Every target with its verdict.
    pub checks: Vec<Check>,
}

/// The figures of each weather class on the benchmark protocol (`per_class` missions each,
/// seed 1 as the shipped benchmark).
pub fn class_figures(
    graph: &Graph,
    teacher: &FailureModel,
    per_class: usize,
) -> Result<Vec<ClassFigures>> {
    let bench = generate(graph, "calibration", per_class, 1);
    let conditions: Vec<EdgeConditions> = graph
        .edge_ids()
        .map(|e| EdgeConditions::of(graph.edge(e)))
        .collect::<Result<_>>()?;
    let mut out = Vec::new();
    for class in WeatherClass::ALL {
        let instances: Vec<_> = bench
            .instances
            .iter()
            .filter(|i| i.group == class.name())
            .collect();
        let (mut d0, mut x0, mut x1, mut d1, mut risky) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut mechanisms = [0.0; 7];
        for inst in &instances {
            let mission = inst.mission(graph)?;
            let walk = planned_walk(graph, &mission, None)?;
            for step in walk.windows(2) {
                let e = graph
                    .find_edge(step[0], step[1])
                    .expect("walks follow edges");
                let c = &conditions[e.index()];
                d0 += c.distance;
                x0 += teacher.failure_probability(c, inst.weather);
                for (m, p) in mechanisms
                    .iter_mut()
                    .zip(teacher.mechanisms(c, inst.weather))
                {
                    *m += p;
                }
            }
            let mut g = graph.clone();
            apply_oracle(&mut g, teacher, inst.weather, CostKind::Expected)?;
            let settings = SolveSettings::default()
                .objective(Objective::Lex { eps: HEADROOM_EPS })
                .lp_bound(false);
            let report = solve(&g, &mission, &settings)?;
            let plan = report
                .plan
                .ok_or_else(|| Error::Internal("a reachable mission has a walk".into()))?;
            x1 += plan.preference;
            d1 += plan.distance;
            risky += conditions
                .iter()
                .filter(|c| teacher.failure_probability(c, inst.weather) > 0.5)
                .count() as f64
                / conditions.len() as f64;
        }
        let n = instances.len().max(1) as f64;
        let total: f64 = mechanisms.iter().sum::<f64>().max(1e-12);
        out.push(ClassFigures {
            class,
            instances: instances.len(),
            pco_distance: d0 / n,
            pco_interventions: x0 / n,
            glitch_share: mechanisms[6] / total,
            mechanism_shares: mechanisms.map(|m| m / total),
            headroom_interventions: x1 / n,
            headroom_distance: d1 / n,
            headroom_cut: 1.0 - x1 / x0.max(1e-12),
            risky_edge_share: risky / n,
        });
    }
    Ok(out)
}

/// Simulates the default dataset and trains both learners with their defaults; their
/// validation accuracies.
pub fn learnability(graph: &Graph, teacher: &FailureModel) -> Result<LearnabilityFigures> {
    let rows = simulate(graph, teacher, &DatasetParams::default())?;
    let seed = MlpParams::default().seed;
    let fit = |kind| {
        train(
            &rows,
            kind,
            crate::learn::data::FeatureSet::Paper,
            seed,
            &MlpParams::default(),
            &LogisticParams::default(),
            &mut |_, _, _| {},
        )
    };
    let (_, nn) = fit(LearnerKind::Mlp)?;
    let (_, lr) = fit(LearnerKind::Logistic)?;
    Ok(LearnabilityFigures {
        rows: rows.len(),
        majority: nn.validation.majority_rate,
        network_accuracy: nn.validation.accuracy,
        logistic_accuracy: lr.validation.accuracy,
    })
}

/// Measures every target; `with_learners` adds the learnability figures (a dataset and two
/// trainings, a few seconds).
pub fn calibrate(
    graph: &Graph,
    teacher: &FailureModel,
    with_learners: bool,
) -> Result<Calibration> {
    let classes = class_figures(graph, teacher, DEFAULT_PER_GROUP)?;
    let learnability = with_learners
        .then(|| learnability(graph, teacher))
        .transpose()?;
    let mut checks = Vec::new();
    let mut check = |name: String, measured: f64, target: String, met: bool| {
        checks.push(Check {
            name,
            measured,
            target,
            met,
        })
    };
    for (k, c) in classes.iter().enumerate() {
        let class = c.class.name();
        let [lo, hi] = PCO_DISTANCE_RANGE;
        check(
            format!("{class}: PCO mean distance (m)"),
            c.pco_distance,
            format!("{lo:.0}-{hi:.0}"),
            (lo..=hi).contains(&c.pco_distance),
        );
        let paper = PAPER_PCO_INTERVENTIONS[k];
        let (lo, hi) = (paper * (1.0 - PCO_TOLERANCE), paper * (1.0 + PCO_TOLERANCE));
        check(
            format!("{class}: PCO expected interventions"),
            c.pco_interventions,
            format!("{paper} within 25 % ({lo:.2}-{hi:.2})"),
            (lo..=hi).contains(&c.pco_interventions),
        );
        check(
            format!("{class}: headroom (cut within +30 %)"),
            c.headroom_cut,
            format!(">= {:.2}", HEADROOM_TARGETS[k]),
            c.headroom_cut >= HEADROOM_TARGETS[k],
        );
    }
    if let Some(fine) = classes.first() {
        check(
            "fine: share of interventions from random faults".into(),
            fine.glitch_share,
            format!("<= {GLITCH_SHARE_MAX:.2}"),
            fine.glitch_share <= GLITCH_SHARE_MAX,
        );
    }
    if let Some(l) = &learnability {
        check(
            "network accuracy - majority rate (validation)".into(),
            l.network_accuracy - l.majority,
            ">= 0.05".into(),
            l.network_accuracy - l.majority >= 0.05,
        );
        check(
            "network accuracy (validation)".into(),
            l.network_accuracy,
            "<= 0.92".into(),
            l.network_accuracy <= 0.92,
        );
        check(
            "network - logistic regression accuracy (validation)".into(),
            l.network_accuracy - l.logistic_accuracy,
            ">= 0.03".into(),
            l.network_accuracy - l.logistic_accuracy >= 0.03,
        );
    }
    Ok(Calibration {
        classes,
        learnability,
        checks,
    })
}

impl Calibration {
    /// Whether every target is met.
    pub fn all_met(&self) -> bool {
        self.checks.iter().all(|c| c.met)
    }

    /// The report as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("# Calibration of the simulated world\n\n");
        let _ = writeln!(
            s,
            "Generated by `agvplan calibrate` on the default graph and the benchmark protocol \
             (50 missions per weather class, up to 10 mandatory nodes, seed 1). Interventions \
             are expected counts (sums of the true failure probabilities). The targets are the \
             world's design targets (`src/experiments/calibration.rs`).\n"
        );
        s.push_str("| weather | PCO distance (m) | PCO interventions | paper PCO | least-risk within +30 %: interventions | its distance (m) | cut | random-fault share | edges with p > 0.5 |\n|---|---|---|---|---|---|---|---|---|\n");
        for (k, c) in self.classes.iter().enumerate() {
            let _ = writeln!(
                s,
                "| {} | {:.0} | {:.2} | {} | {:.2} | {:.0} | {:.1} % | {:.1} % | {:.1} % |",
                c.class.name(),
                c.pco_distance,
                c.pco_interventions,
                PAPER_PCO_INTERVENTIONS[k],
                c.headroom_interventions,
                c.headroom_distance,
                100.0 * c.headroom_cut,
                100.0 * c.glitch_share,
                100.0 * c.risky_edge_share
            );
        }
        s.push_str("\nWhere the PCO walks' risk comes from (share of the mechanisms' probabilities):\n\n| weather | traction | ford | mud | perception | wind | timeout | random fault |\n|---|---|---|---|---|---|---|---|\n");
        for c in &self.classes {
            let _ = write!(s, "| {} |", c.class.name());
            for m in c.mechanism_shares {
                let _ = write!(s, " {:.0} % |", 100.0 * m);
            }
            s.push('\n');
        }
        if let Some(l) = &self.learnability {
            let _ = writeln!(
                s,
                "\nLearnability (default dataset, {} rows; validation split): majority class \
                 {:.3}, network {:.3}, logistic regression {:.3} (the paper: 0.79 and 0.71).",
                l.rows, l.majority, l.network_accuracy, l.logistic_accuracy
            );
        }
        s.push_str("\n| target | measured | wanted | met |\n|---|---|---|---|\n");
        for c in &self.checks {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                c.name,
                crate::display::number(c.measured),
                c.target,
                if c.met { "yes" } else { "**no**" }
            );
        }
        s
    }
}
