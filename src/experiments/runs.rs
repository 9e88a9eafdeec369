//! Running every method on every benchmark instance.

use super::benchmark::{Benchmark, Instance};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::learn::costs::{apply_model, apply_oracle, CostKind};
use crate::learn::Predict;
use crate::planning::{solve, Engine, Objective, SolveSettings, SolveStatus};
use crate::sim::dataset::interventions;
use crate::sim::{FailureModel, Teacher};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Where a method's preferences come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// No preferences (distance only).
    None,
    /// The network's predictions.
    Network,
    /// Logistic regression's predictions.
    Logistic,
    /// The simulator's true failure probabilities.
    Oracle,
}

/// A compared method: a preference source and an objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Method {
    /// The name in the tables.
    pub name: &'static str,
    /// Where its preferences come from.
    pub source: Source,
    /// What it optimises.
    pub objective: Objective,
}

/// Weight of expected interventions against metres in the weighted method: one intervention is
/// worth 500 m.
pub const WEIGHTED_LAMBDA: f64 = 500.0;

/// The methods, in table order (PCO first: the others are tested against it).
pub const METHODS: [Method; 7] = [
    Method {
        name: "PCO",
        source: Source::None,
        objective: Objective::Distance,
    },
    Method {
        name: "NN + PCMCO",
        source: Source::Network,
        objective: Objective::Probe,
    },
    Method {
        name: "NN + lex eps=0.1",
        source: Source::Network,
        objective: Objective::Lex { eps: 0.1 },
    },
    Method {
        name: "NN + lex eps=0.3",
        source: Source::Network,
        objective: Objective::Lex { eps: 0.3 },
    },
    Method {
        name: "NN + weighted lambda=500",
        source: Source::Network,
        objective: Objective::Weighted {
            lambda: WEIGHTED_LAMBDA,
        },
    },
    Method {
        name: "LR + PCMCO",
        source: Source::Logistic,
        objective: Objective::Probe,
    },
    Method {
        name: "Oracle + PCMCO",
        source: Source::Oracle,
        objective: Objective::Probe,
    },
];

/// Simulations per walk for the mean interventions.
pub const SIMULATIONS: u64 = 100;

/// One method on one instance. Timings are kept apart ([`RunTime`]): they differ between runs,
/// the rest does not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// The instance's id.
    pub instance: u32,
    /// Its group (weather class or `mixed`).
    pub group: String,
    /// Rain, 0..10.
    pub rain: u8,
    /// Fog, 0..10.
    pub fog: u8,
    /// Wind, 0..10.
    pub wind: u8,
    /// Mandatory nodes of the mission.
    pub mandatory: usize,
    /// The method's name.
    pub method: String,
    /// The solve's status.
    pub status: String,
    /// The engine that ran.
    pub engine: String,
    /// Distance of the walk, metres.
    pub distance: f64,
    /// One seeded simulation of the walk (the instance's seed, the same for every method).
    pub interventions: u32,
    /// Mean over [`SIMULATIONS`] further simulations.
    pub interventions_mean100: f64,
    /// Sum of the true failure probabilities along the walk.
    pub interventions_expected: f64,
    /// Steps of the walk.
    pub steps: usize,
}

/// Solve time of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunTime {
    /// The instance's id.
    pub instance: u32,
    /// The method's name.
    pub method: String,
    /// Wall-clock seconds of the solve.
    pub solve_seconds: f64,
}

/// The learners the methods use.
pub struct Learners<'a> {
    /// The paper's network.
    pub network: &'a (dyn Predict + Sync),
    /// The logistic-regression baseline.
    pub logistic: &'a (dyn Predict + Sync),
}

fn run_instance(
    graph: &Graph,
    instance: &Instance,
    learners: &Learners,
) -> Result<Vec<(RunRow, RunTime)>> {
    let teacher = FailureModel::default();
    let mission = instance.mission(graph)?;
    let weather = instance.weather;
    let with_source = |source: Source| -> Result<Graph> {
        let mut g = graph.clone();
        match source {
            Source::None => {}
            Source::Network => apply_model(&mut g, learners.network, weather, CostKind::Expected)?,
            Source::Logistic => {
                apply_model(&mut g, learners.logistic, weather, CostKind::Expected)?
            }
            Source::Oracle => apply_oracle(&mut g, &teacher, weather, CostKind::Expected)?,
        }
        Ok(g)
    };
    let graphs = [
        Source::None,
        Source::Network,
        Source::Logistic,
        Source::Oracle,
    ]
    .into_iter()
    .map(|s| with_source(s).map(|g| (s, g)))
    .collect::<Result<Vec<_>>>()?;
    let mut out = Vec::new();
    for method in METHODS {
        let (_, g) = graphs
            .iter()
            .find(|(s, _)| *s == method.source)
            .expect("a graph for every source");
        let settings = SolveSettings::default()
            .objective(method.objective)
            .engine(Engine::Auto)
            .lp_bound(false);
        let report = solve(g, &mission, &settings)?;
        let plan = report.plan.as_ref().ok_or_else(|| {
            Error::Internal(format!(
                "instance {}: {} found no walk",
                instance.id, method.name
            ))
        })?;
        let mut rng = ChaCha8Rng::seed_from_u64(instance.simulation_seed);
        let (sampled, expected) = interventions(graph, &teacher, &plan.walk, weather, &mut rng)?;
        let mut total = 0u64;
        for k in 1..=SIMULATIONS {
            let mut rng = ChaCha8Rng::seed_from_u64(instance.simulation_seed.wrapping_add(k));
            total += u64::from(
                interventions(
                    graph,
                    &teacher as &dyn Teacher,
                    &plan.walk,
                    weather,
                    &mut rng,
                )?
                .0,
            );
        }
        out.push((
            RunRow {
                instance: instance.id,
                group: instance.group.clone(),
                rain: weather.rain,
                fog: weather.fog,
                wind: weather.wind,
                mandatory: mission.mandatory.len(),
                method: method.name.to_string(),
                status: match report.status {
                    SolveStatus::Optimal => "optimal",
                    SolveStatus::TimeLimit => "time-limit",
                    SolveStatus::Infeasible => "infeasible",
                }
                .into(),
                engine: format!("{:?}", report.engine).to_lowercase(),
                distance: plan.distance,
                interventions: sampled,
                interventions_mean100: total as f64 / SIMULATIONS as f64,
                interventions_expected: expected,
                steps: plan.walk.len() - 1,
            },
            RunTime {
                instance: instance.id,
                method: method.name.to_string(),
                solve_seconds: report.solve_seconds,
            },
        ));
    }
    Ok(out)
}

/// Which part of the instances to run: shard `index` of `count` (instances whose position is
/// `index` modulo `count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, from 0.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// Every instance: one shard of one.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether the instance at position `k` belongs to this shard (round robin).
    pub fn selects(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// How many of `n` instances belong to this shard.
    pub fn size_of(&self, n: usize) -> usize {
        (0..n).filter(|&k| self.selects(k)).count()
    }

    /// The shard's file name tag, `I-of-N` (1-based).
    pub fn tag(&self) -> String {
        format!("{}-of-{}", self.index + 1, self.count)
    }

    /// Parses `I/N` (1-based `I`, as a batch scheduler's array index usually is).
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            Error::setting(
                "shard",
                format!("must be I/N with 1 <= I <= N, got '{text}'"),
            )
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (i, n): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || i == 0 || i > n {
            return Err(bad());
        }
        Ok(Shard {
            index: i - 1,
            count: n,
        })
    }
}

/// Runs every method on the shard's instances, in parallel; rows are in instance then method
/// order whatever the scheduling. `progress` is called once per finished instance.
pub fn run(
    graph: &Graph,
    benchmark: &Benchmark,
    learners: &Learners,
    shard: Shard,
    progress: &(dyn Fn() + Sync),
) -> Result<(Vec<RunRow>, Vec<RunTime>)> {
    let chosen: Vec<&Instance> = benchmark
        .instances
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.selects(*k))
        .map(|(_, i)| i)
        .collect();
    let results: Vec<Result<Vec<(RunRow, RunTime)>>> = chosen
        .par_iter()
        .map(|i| {
            let r = run_instance(graph, i, learners);
            progress();
            r
        })
        .collect();
    let mut rows = Vec::new();
    let mut times = Vec::new();
    for r in results {
        for (row, time) in r? {
            rows.push(row);
            times.push(time);
        }
    }
    Ok((rows, times))
}

/// Writes rows as CSV.
pub fn write_rows<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    crate::io::write_csv_records(path, rows)
}

/// Reads run rows back (for `merge` and the tables).
pub fn read_rows(path: &Path) -> Result<Vec<RunRow>> {
    let text = crate::io::files::read_text(path)?;
    let mut r = csv::Reader::from_reader(text.as_bytes());
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| {
                Error::parse(
                    crate::error::Location::new(Some(path.to_path_buf()), Some(i + 2)),
                    format!("bad run row: {e}"),
                )
            })
        })
        .collect()
}

/// Joins shard outputs into the single-run order (instance, then method order); a duplicate or
/// an unknown method is an error.
pub fn merge(parts: Vec<Vec<RunRow>>) -> Result<Vec<RunRow>> {
    let order = |name: &str| METHODS.iter().position(|m| m.name == name);
    let mut rows: Vec<RunRow> = parts.into_iter().flatten().collect();
    if let Some(r) = rows.iter().find(|r| order(&r.method).is_none()) {
        return Err(Error::InvalidMission(format!(
            "unknown method '{}' in the shard files",
            r.method
        )));
    }
    rows.sort_by_key(|r| (r.instance, order(&r.method)));
    if let Some(w) = rows
        .windows(2)
        .find(|w| w[0].instance == w[1].instance && w[0].method == w[1].method)
    {
        return Err(Error::InvalidMission(format!(
            "instance {} method '{}' appears in two shard files",
            w[0].instance, w[0].method
        )));
    }
    Ok(rows)
}
