//! Running every method on every benchmark instance.

use super::benchmark::{Benchmark, Instance};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::learn::costs::{apply_model, apply_oracle, CostKind};
use crate::learn::data::FeatureSet;
use crate::learn::model_file::AnyModel;
use crate::learn::Predict;
use crate::planning::{solve, Engine, Objective, Probe, SolveSettings, SolveStatus};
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
    /// The learner at this position of [`Learners::list`].
    Learner(usize),
    /// The simulator's true failure probabilities.
    Oracle,
}

/// A compared method: a preference source and an objective (with its PCMCO probe).
#[derive(Debug, Clone, PartialEq)]
pub struct Method {
    /// The name in the tables.
    pub name: String,
    /// Where its preferences come from.
    pub source: Source,
    /// What it optimises.
    pub objective: Objective,
    /// The probe, for [`Objective::Probe`].
    pub probe: Probe,
}

/// Weight of expected interventions against metres in the weighted method: one intervention is
/// worth 500 m.
pub const WEIGHTED_LAMBDA: f64 = 500.0;

/// The probe of the PCMCO rows of Table 1: the ordered reading, never worse by preference than
/// PCO (`formulations/README.md`, "PCMCO").
pub const TABLE_PROBE: Probe = Probe::Ordered;

/// A learner in the experiment: a name for the tables, a model and the features it reads.
pub struct Learner<'a> {
    /// Its name in the tables (`NN`, `LR`, `NN-ext`, ...).
    pub name: String,
    /// The model.
    pub model: &'a (dyn Predict + Sync),
    /// Its features.
    pub features: FeatureSet,
}

/// The learners the methods use; the first is the paper's network. The teacher is the
/// oracle's source and the simulator every walk is evaluated under.
pub struct Learners<'a> {
    /// In table order.
    pub list: Vec<Learner<'a>>,
    /// The world's teacher.
    pub teacher: FailureModel,
}

impl<'a> Learners<'a> {
    /// The learners named in `named` (name, model file), each with its loaded model in
    /// `models` (the same order), under `teacher`.
    pub fn of_models<P>(
        named: &[(String, P)],
        models: &'a [AnyModel],
        teacher: FailureModel,
    ) -> Self {
        Learners {
            list: named
                .iter()
                .zip(models)
                .map(|((name, _), f)| Learner {
                    name: name.clone(),
                    model: f,
                    features: f.feature_set(),
                })
                .collect(),
            teacher,
        }
    }
}

impl Learners<'_> {
    /// Each learner's name and source, then the oracle's (named `oracle`): the curves of the
    /// trade-off plots and of the front pictures.
    pub(crate) fn with_oracle(&self, oracle: &str) -> Vec<(String, Source)> {
        self.list
            .iter()
            .enumerate()
            .map(|(k, l)| (l.name.clone(), Source::Learner(k)))
            .chain([(oracle.to_string(), Source::Oracle)])
            .collect()
    }
}

/// The methods, in table order: PCO; the first learner (the paper's network) with each PCMCO
/// probe, lex and weighted; every other learner with PCMCO; the oracle with PCMCO.
pub fn methods(learners: &Learners) -> Vec<Method> {
    let pcmco = |name: String, source: Source, probe: Probe| Method {
        name,
        source,
        objective: Objective::Probe,
        probe,
    };
    let mut out = vec![Method {
        name: "PCO".into(),
        source: Source::None,
        objective: Objective::Distance,
        probe: TABLE_PROBE,
    }];
    for (k, l) in learners.list.iter().enumerate() {
        let source = Source::Learner(k);
        out.push(pcmco(format!("{} + PCMCO", l.name), source, TABLE_PROBE));
        if k == 0 {
            for probe in [Probe::Greedy, Probe::Exact] {
                out.push(pcmco(
                    format!("{} + PCMCO ({} probe)", l.name, probe.name()),
                    source,
                    probe,
                ));
            }
            for eps in [0.1, 0.3] {
                out.push(Method {
                    name: format!("{} + lex eps={eps}", l.name),
                    source,
                    objective: Objective::Lex { eps },
                    probe: TABLE_PROBE,
                });
            }
            out.push(Method {
                name: format!("{} + weighted lambda={WEIGHTED_LAMBDA}", l.name),
                source,
                objective: Objective::Weighted {
                    lambda: WEIGHTED_LAMBDA,
                },
                probe: TABLE_PROBE,
            });
        }
    }
    out.push(pcmco("Oracle + PCMCO".into(), Source::Oracle, TABLE_PROBE));
    out
}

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

/// The graph with `source`'s preferences for `instance`'s weather.
pub(crate) fn graph_for(
    graph: &Graph,
    source: Source,
    learners: &Learners,
    weather: crate::sim::Weather,
) -> Result<Graph> {
    let mut g = graph.clone();
    match source {
        Source::None => {}
        Source::Learner(k) => {
            let l = &learners.list[k];
            apply_model(&mut g, l.model, l.features, weather, CostKind::Expected)?
        }
        Source::Oracle => apply_oracle(&mut g, &learners.teacher, weather, CostKind::Expected)?,
    }
    Ok(g)
}

/// The items of `items`, each once, in the order they first appear.
pub(crate) fn first_seen<T: PartialEq>(items: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for x in items {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

/// The sources of `methods`, each once, in order of first use.
pub(crate) fn sources_of(methods: &[Method]) -> Vec<Source> {
    first_seen(methods.iter().map(|m| m.source))
}

/// Interventions of `walk` on `instance`: one seeded simulation, the mean of [`SIMULATIONS`]
/// more, and the expected count.
pub(crate) fn evaluate_walk(
    graph: &Graph,
    instance: &Instance,
    walk: &[crate::graph::NodeId],
    teacher: &FailureModel,
) -> Result<(u32, f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(instance.simulation_seed);
    let (sampled, expected) = interventions(graph, teacher, walk, instance.weather, &mut rng)?;
    let mut total = 0u64;
    for k in 1..=SIMULATIONS {
        let mut rng = ChaCha8Rng::seed_from_u64(instance.simulation_seed.wrapping_add(k));
        total += u64::from(
            interventions(
                graph,
                teacher as &dyn Teacher,
                walk,
                instance.weather,
                &mut rng,
            )?
            .0,
        );
    }
    Ok((sampled, total as f64 / SIMULATIONS as f64, expected))
}

fn run_instance(
    graph: &Graph,
    instance: &Instance,
    learners: &Learners,
    methods: &[Method],
) -> Result<Vec<(RunRow, RunTime)>> {
    let mission = instance.mission(graph)?;
    let weather = instance.weather;
    let graphs = sources_of(methods)
        .into_iter()
        .map(|s| graph_for(graph, s, learners, weather).map(|g| (s, g)))
        .collect::<Result<Vec<_>>>()?;
    let mut out = Vec::new();
    for method in methods {
        let (_, g) = graphs
            .iter()
            .find(|(s, _)| *s == method.source)
            .expect("a graph for every source");
        let settings = SolveSettings::default()
            .objective(method.objective)
            .probe(method.probe)
            .engine(Engine::Auto)
            .lp_bound(crate::planning::LpBound::Never);
        let report = solve(g, &mission, &settings)?;
        let plan = report.plan.as_ref().ok_or_else(|| {
            Error::Internal(format!(
                "instance {}: {} found no walk",
                instance.id, method.name
            ))
        })?;
        let (sampled, mean100, expected) =
            evaluate_walk(graph, instance, &plan.walk, &learners.teacher)?;
        out.push((
            RunRow {
                instance: instance.id,
                group: instance.group.clone(),
                rain: weather.rain,
                fog: weather.fog,
                wind: weather.wind,
                mandatory: mission.mandatory.len(),
                method: method.name.clone(),
                status: match report.status {
                    SolveStatus::Optimal => "optimal",
                    SolveStatus::TimeLimit => "time-limit",
                    SolveStatus::Interrupted => "interrupted",
                    SolveStatus::MemoryLimit => "memory-limit",
                    SolveStatus::Infeasible => "infeasible",
                }
                .into(),
                engine: format!("{:?}", report.engine).to_lowercase(),
                distance: plan.distance,
                interventions: sampled,
                interventions_mean100: mean100,
                interventions_expected: expected,
                steps: plan.walk.len() - 1,
            },
            RunTime {
                instance: instance.id,
                method: method.name.clone(),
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

    /// The instances of `benchmark` in this shard, in order.
    pub fn pick<'a>(&self, benchmark: &'a Benchmark) -> Vec<&'a Instance> {
        benchmark
            .instances
            .iter()
            .enumerate()
            .filter(|(k, _)| self.selects(*k))
            .map(|(_, i)| i)
            .collect()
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
    let methods = methods(learners);
    let chosen = shard.pick(benchmark);
    let results: Vec<Result<Vec<(RunRow, RunTime)>>> = chosen
        .par_iter()
        .map(|i| {
            let r = run_instance(graph, i, learners, &methods);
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

/// Writes rows as CSV, under the experiment's provenance line.
pub fn write_rows<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    let mut text = crate::provenance::csv_stamp(crate::provenance::EXPERIMENT).into_bytes();
    text.extend(crate::io::files::csv_text(rows)?);
    crate::io::files::write_bytes(path, &text)
}

/// Reads run rows back (for `merge` and the tables).
pub fn read_rows(path: &Path) -> Result<Vec<RunRow>> {
    crate::io::read_csv_records(path, "run row")
}

/// The method names of `rows`, in the order they first appear (every instance runs them in
/// the same order).
pub fn method_names(rows: &[RunRow]) -> Vec<String> {
    first_seen(rows.iter().map(|r| r.method.clone()))
}

/// Joins shard outputs into the single-run order (instance, then method order); a duplicate or
/// a method that the first shard does not have is an error.
pub fn merge(parts: Vec<Vec<RunRow>>) -> Result<Vec<RunRow>> {
    let names = parts.first().map(|p| method_names(p)).unwrap_or_default();
    let order = |name: &str| names.iter().position(|m| m == name);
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
