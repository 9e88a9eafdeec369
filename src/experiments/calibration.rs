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
//! - information ceilings (`super::ceilings`): on a map it has never seen, a perfect learner on
//!   the paper's five features captures at least 50 / 40 / 20 % of the oracle's cut at +30 %,
//!   one on the extended features at least 80 / 70 / 30 % (the paper's network cut
//!   interventions by 94 / 83 / 39 %, so its world's risk was largely visible through its
//!   features), and the hidden residual of loose ground leaves the oracle at least 5 points
//!   above the extended ceiling in every class.
//!
//! The teacher and the loose-ground model are calibrated to these targets, never to a
//! planner's or learner's result in the experiment. The learners' accuracies are reported, not
//! targets: the learners are measured with their default settings.

use super::benchmark::{generate, DEFAULT_PER_GROUP};
use super::ceilings::{ceiling_name, Ceilings};
use super::runs::Learners;
use super::tradeoff::{self, BUDGETS};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::learn::costs::{apply_oracle, CostKind};
use crate::learn::data::FeatureSet;
use crate::learn::mlp::MlpParams;
use crate::learn::train::{train, LearnerKind};
use crate::learn::Predict;
use crate::planning::{solve, Objective, SolveSettings};
use crate::sim::dataset::{planned_walk, simulate, DatasetParams};
use crate::sim::{EdgeConditions, FailureModel, Teacher, WeatherClass};
use crate::terrain::fields::LooseGround;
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
/// Least share of the oracle's cut at +30 % that the paper features' new-map ceiling captures,
/// per class.
pub const PAPER_CEILING_TARGETS: [f64; 3] = [0.5, 0.4, 0.2];
/// Least share of the oracle's cut at +30 % that the extended features' ceiling captures.
pub const EXTENDED_CEILING_TARGETS: [f64; 3] = [0.8, 0.7, 0.3];
/// Least gap, in shares of the oracle's cut at +30 %, between the oracle and the extended
/// ceiling: what the hidden residual keeps from every learner.
pub const RESIDUAL_GAP_MIN: f64 = 0.05;
/// The budget at which the ceilings are targets.
pub const CEILING_BUDGET: f64 = 0.3;

/// The information ceilings of one weather class: the share of the oracle's cut that planning
/// on each feature set's Bayes predictor captures, at each distance budget.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CeilingFigures {
    /// The class.
    pub class: WeatherClass,
    /// The budgets ([`BUDGETS`]).
    pub budgets: Vec<f64>,
    /// The paper features' ceiling at each budget (`None` where the oracle cuts nothing).
    pub paper: Vec<Option<f64>>,
    /// The extended features' ceiling at each budget.
    pub extended: Vec<Option<f64>>,
}

impl CeilingFigures {
    fn at(values: &[Option<f64>], budget: f64) -> f64 {
        BUDGETS
            .iter()
            .position(|b| *b == budget)
            .and_then(|k| values.get(k).copied().flatten())
            .unwrap_or(f64::NAN)
    }
}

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
    /// Accuracy on every row of the paper ceiling's prediction (feasible from 0.5, as every
    /// learner's accuracy).
    pub paper_ceiling_accuracy: f64,
    /// The same for the extended ceiling.
    pub extended_ceiling_accuracy: f64,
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
    /// The information ceilings per class.
    pub ceilings: Vec<CeilingFigures>,
    /// Edges of the training maps the paper ceiling is estimated on.
    pub ceiling_population: usize,
    /// The world's loose-ground model.
    pub loose_ground: LooseGround,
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
                .lp_bound(crate::planning::LpBound::Never);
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

/// The ceilings of each weather class on the benchmark protocol (`per_class` missions each,
/// seed 1): the trade-off curves of planning on the ceilings, against the oracle's.
pub fn ceiling_figures(
    graph: &Graph,
    ceilings: &Ceilings,
    per_class: usize,
) -> Result<Vec<CeilingFigures>> {
    let mut bench = generate(graph, "calibration", per_class, 1);
    bench
        .instances
        .retain(|i| WeatherClass::parse(&i.group).is_some());
    let learners = Learners {
        list: ceilings.learners(),
        teacher: *ceilings.teacher(),
    };
    let rows = tradeoff::run(graph, &bench, &learners, super::runs::Shard::ALL)?;
    Ok(WeatherClass::ALL
        .into_iter()
        .map(|class| {
            let curve = |set| {
                BUDGETS
                    .iter()
                    .map(|&b| tradeoff::captured(&rows, class.name(), ceiling_name(set), b))
                    .collect()
            };
            CeilingFigures {
                class,
                budgets: BUDGETS.to_vec(),
                paper: curve(FeatureSet::Paper),
                extended: curve(FeatureSet::Extended),
            }
        })
        .collect())
}

/// Simulates the default dataset and trains both learners with their defaults; their
/// validation accuracies, and the ceilings' accuracies on every row.
pub fn learnability(
    graph: &Graph,
    teacher: &FailureModel,
    ceilings: &Ceilings,
) -> Result<LearnabilityFigures> {
    let rows = simulate(graph, teacher, &DatasetParams::default())?;
    let seed = MlpParams::default().seed;
    let fit = |kind| {
        train(
            &rows,
            kind,
            FeatureSet::Paper,
            seed,
            &crate::learn::train::LearnerParams::default(),
            &mut |_, _, _| {},
        )
    };
    let (_, nn) = fit(LearnerKind::Mlp)?;
    let (_, lr) = fit(LearnerKind::Logistic)?;
    let all: Vec<usize> = (0..rows.len()).collect();
    let accuracy = |model: &dyn Predict, set| -> Result<f64> {
        let samples = crate::learn::Samples::from_rows(&rows, &all, set)?;
        let p = model.predict_feasible(&samples.x);
        Ok(crate::learn::metrics::score(&p, &samples.y, 1).accuracy)
    };
    Ok(LearnabilityFigures {
        rows: rows.len(),
        majority: nn.validation.majority_rate,
        network_accuracy: nn.validation.accuracy,
        logistic_accuracy: lr.validation.accuracy,
        paper_ceiling_accuracy: accuracy(&ceilings.paper, FeatureSet::Paper)?,
        extended_ceiling_accuracy: accuracy(&ceilings.extended, FeatureSet::Extended)?,
    })
}

/// Measures every target of the world of `teacher` and `loose_ground` on `graph` (its
/// benchmark map); the ceilings are estimated on the world's training maps
/// ([`super::world::training_maps`]). `with_learners` adds the learnability figures (a dataset
/// and two trainings, a few seconds).
pub fn calibrate(
    graph: &Graph,
    loose_ground: LooseGround,
    teacher: &FailureModel,
    with_learners: bool,
) -> Result<Calibration> {
    let classes = class_figures(graph, teacher, DEFAULT_PER_GROUP)?;
    let ceilings = Ceilings::of_world(*teacher, loose_ground)?;
    let ceiling_classes = ceiling_figures(graph, &ceilings, DEFAULT_PER_GROUP)?;
    let learnability = with_learners
        .then(|| learnability(graph, teacher, &ceilings))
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
    for (k, c) in ceiling_classes.iter().enumerate() {
        let class = c.class.name();
        let paper = CeilingFigures::at(&c.paper, CEILING_BUDGET);
        let extended = CeilingFigures::at(&c.extended, CEILING_BUDGET);
        check(
            format!(
                "{class}: new-map ceiling, paper features (share of the oracle's cut at +30 %)"
            ),
            paper,
            format!(">= {:.2}", PAPER_CEILING_TARGETS[k]),
            paper >= PAPER_CEILING_TARGETS[k],
        );
        check(
            format!(
                "{class}: new-map ceiling, extended features (share of the oracle's cut at +30 %)"
            ),
            extended,
            format!(">= {:.2}", EXTENDED_CEILING_TARGETS[k]),
            extended >= EXTENDED_CEILING_TARGETS[k],
        );
        check(
            format!("{class}: oracle above the extended ceiling (share of its cut at +30 %)"),
            1.0 - extended,
            format!(">= {RESIDUAL_GAP_MIN:.2}"),
            1.0 - extended >= RESIDUAL_GAP_MIN,
        );
    }
    Ok(Calibration {
        classes,
        ceilings: ceiling_classes,
        ceiling_population: ceilings.paper.population_size(),
        loose_ground,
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
        let _ = writeln!(
            s,
            "\nInformation ceilings: the share of the oracle's cut (PCO minus walk over PCO minus \
             oracle, mean expected interventions) captured by planning on the Bayes predictor \
             `E[p | F]` of each feature set `F`, on a map the predictor has never seen \
             (`src/experiments/ceilings.rs`; the paper ceiling estimated on the {} edges of the \
             eight training maps). Loose ground's hidden share is {:.2} \
             (`src/terrain/fields.rs`).\n",
            self.ceiling_population, self.loose_ground.hidden_share
        );
        s.push_str("| weather | features |");
        for b in BUDGETS {
            let _ = write!(s, " +{:.0} % |", 100.0 * b);
        }
        s.push_str("\n|---|---|");
        s.push_str(&"---|".repeat(BUDGETS.len()));
        s.push('\n');
        for c in &self.ceilings {
            for (name, values) in [("paper", &c.paper), ("extended", &c.extended)] {
                let _ = write!(s, "| {} | {name} |", c.class.name());
                for v in values {
                    match v {
                        Some(x) => {
                            let _ = write!(s, " {:.0} % |", 100.0 * x);
                        }
                        None => s.push_str(" - |"),
                    }
                }
                s.push('\n');
            }
        }
        if let Some(l) = &self.learnability {
            let _ = writeln!(
                s,
                "\nLearnability (default dataset, {} rows): on the validation split, majority \
                 class {:.3}, network {:.3}, logistic regression {:.3} (the paper: 0.79 and 0.71); \
                 on every row, the paper ceiling's prediction {:.3} and the extended ceiling's \
                 {:.3}. Reported, not targets.",
                l.rows,
                l.majority,
                l.network_accuracy,
                l.logistic_accuracy,
                l.paper_ceiling_accuracy,
                l.extended_ceiling_accuracy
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
