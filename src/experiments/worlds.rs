//! Repeats over worlds (issue 43): the new-map protocol's trade-off curves on K benchmark maps
//! drawn as the shipped one is (a window of the shipped DEM, the default window's size, with a
//! seed of its own: its own waypoints and hidden residual), none in any learner's training set
//! ([`super::world::training_maps`]). The question "does this learner beat that one" is about
//! learners, not about one map: this reports each learner's capture of the oracle's cut at
//! +30 % and its ceiling's, world by world, their mean and spread, and the mean difference from
//! the ceiling with its 95 % interval over the worlds (Student's t, the worlds paired).

use super::benchmark::generate;
use super::ceilings::{Ceilings, CEILING_PREFIX};
use super::differences::ceiling_of;
use super::runs::{Learners, Shard};
use super::tradeoff::{self, TradeoffRow, ORACLE};
use super::world::{WorldMap, TRAINING_WINDOWS};
use crate::error::{Error, Result};
use crate::learn::model_file::AnyModel;
use crate::sim::{FailureModel, WeatherClass};
use crate::terrain::fields::LooseGround;
use crate::terrain::waypoints::WaypointParams;
use crate::terrain::{default_dem_path, TerrainSource, DEFAULT_WINDOW};
use std::fmt::Write;
use std::path::PathBuf;

/// Windows of the shipped DEM in the benchmark map's band of rows (120-219), the default
/// window's size, overlapping no training window.
pub const WORLD_WINDOWS: [[usize; 4]; 3] =
    [DEFAULT_WINDOW, [120, 0, 100, 120], [120, 280, 100, 120]];

/// The budget the summary reads (the README's figure).
pub const BUDGET: f64 = 0.3;

/// What [`run_worlds`] does.
#[derive(Debug, Clone)]
pub struct WorldsConfig {
    /// How many benchmark maps (the first is the shipped one).
    pub worlds: usize,
    /// Instances a weather group on each.
    pub per_group: usize,
    /// The learners (name, model file): the new-map protocol's.
    pub learners: Vec<(String, PathBuf)>,
    /// The world's loose-ground model (the shipped graph's).
    pub loose_ground: LooseGround,
}

impl WorldsConfig {
    /// The new-map protocol's learners (their model files under `models`, as
    /// [`super::protocol::Protocol::config`] names them) on `worlds` benchmark maps of the
    /// world of `base.graph` (its loose-ground model), `per_group` instances a weather group.
    pub fn new_map(
        base: &super::pipeline::ExperimentConfig,
        models: &std::path::Path,
        worlds: usize,
        per_group: usize,
    ) -> Result<Self> {
        let doc = crate::io::read_graph_document(&base.graph, None)?;
        Ok(Self {
            worlds,
            per_group,
            learners: super::protocol::Protocol::NewMap
                .config(base, models)?
                .learners,
            loose_ground: super::world::loose_ground_of(&doc)?,
        })
    }
}

/// The `k`-th benchmark map: world 0 is the shipped one (the default window, seed 1); then the
/// windows of [`WORLD_WINDOWS`] in turn, seeds 10, 11, ...
pub fn world_map(k: usize, loose_ground: LooseGround) -> WorldMap {
    let window = WORLD_WINDOWS[k % WORLD_WINDOWS.len()];
    let seed = if k == 0 { 1 } else { 9 + k as u64 };
    debug_assert!(TRAINING_WINDOWS
        .iter()
        .all(|w| w[0] + w[2] <= window[0] || window[0] + window[2] <= w[0]));
    WorldMap {
        name: format!("dem-{}-{}-seed{seed}", window[0], window[1]),
        source: TerrainSource::Dem {
            path: default_dem_path(),
            window: Some(window),
        },
        params: WaypointParams {
            seed,
            loose_ground,
            ..WaypointParams::default()
        },
    }
}

/// The name of the `k`-th benchmark map (from 0), as [`world_map`] gives it.
pub fn world_name(k: usize) -> String {
    world_map(k, LooseGround::default()).name
}

/// The trade-off rows of every world, in world order.
pub fn run_worlds(
    config: &WorldsConfig,
    progress: &mut dyn FnMut(String),
) -> Result<Vec<Vec<TradeoffRow>>> {
    let all: Vec<usize> = (0..config.worlds).collect();
    run_some_worlds(config, &all, progress)
}

/// The trade-off rows of the worlds `which` (from 0, each below `config.worlds`), in that
/// order: one task of a scheduler runs one world ([`super::world_shards`]).
pub fn run_some_worlds(
    config: &WorldsConfig,
    which: &[usize],
    progress: &mut dyn FnMut(String),
) -> Result<Vec<Vec<TradeoffRow>>> {
    if config.worlds == 0 || config.worlds > 50 {
        return Err(Error::setting(
            "worlds",
            format!("must be 1..=50, got {}", config.worlds),
        ));
    }
    if let Some(k) = which.iter().find(|&&k| k >= config.worlds) {
        return Err(Error::setting(
            "world",
            format!("must be 1..={}, got {}", config.worlds, k + 1),
        ));
    }
    let files = config
        .learners
        .iter()
        .map(|(_, p)| AnyModel::load(p, Default::default()))
        .collect::<Result<Vec<_>>>()?;
    let teacher = FailureModel::default();
    let ceilings = Ceilings::of_world(teacher, config.loose_ground)?;
    let mut learners = Learners::of_models(&config.learners, &files, teacher);
    learners.list.extend(ceilings.learners());
    let mut out = Vec::new();
    for &k in which {
        let map = world_map(k, config.loose_ground);
        progress(format!(
            "world {} of {}: {}",
            k + 1,
            config.worlds,
            map.name
        ));
        let graph = map.build()?;
        let bench = generate(&graph, &map.name, config.per_group, 1);
        out.push(tradeoff::run(&graph, &bench, &learners, Shard::ALL)?);
    }
    Ok(out)
}

/// The mean and sample standard deviation of `v`.
pub(crate) fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

/// The 95 % Student's t interval of the mean of `v` (none for fewer than two values).
fn t_interval(v: &[f64]) -> Option<(f64, f64)> {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    if v.len() < 2 {
        return None;
    }
    let (mean, sd) = mean_sd(v);
    let t = StudentsT::new(0.0, 1.0, (v.len() - 1) as f64)
        .ok()?
        .inverse_cdf(0.975);
    let half = t * sd / (v.len() as f64).sqrt();
    Some((mean - half, mean + half))
}

/// `results/worlds.md` from the rows of each world (names as [`world_map`] gives them).
pub fn worlds_md(worlds: &[Vec<TradeoffRow>], per_group: usize) -> String {
    let names: Vec<String> = (0..worlds.len()).map(world_name).collect();
    let mut md =
        String::from("# Repeats over worlds: the new-map protocol on other benchmark maps\n\n");
    let _ = writeln!(
        md,
        "Generated by `agvplan experiment --worlds {}`: the new-map learners (trained on the \
         eight training maps) and the world's ceilings on {} benchmark maps drawn as the shipped \
         one is (world 1 is it): {}. Each map has its own {} instances a weather group (seed 1). \
         Per weather class, each learner's share of the oracle's cut at +{:.0} % distance on each \
         map, its mean and standard deviation over the maps, its ceiling's mean, and the mean of \
         the per-map differences from the ceiling with its 95 % interval over the maps \
         (Student's t, paired by map). A ceiling bounds the expected capture over worlds like \
         these; a mean above it by more than the interval would mean a wrong ceiling.",
        worlds.len(),
        worlds.len(),
        names.join(", "),
        per_group,
        100.0 * BUDGET
    );
    let learner_names = super::runs::first_seen(worlds.iter().flatten().map(|r| r.learner.clone()));
    for class in WeatherClass::ALL.map(|c| c.name()) {
        let _ = writeln!(md, "\n## {class}\n");
        let heads: Vec<String> = (1..=worlds.len()).map(|k| format!("map {k}")).collect();
        let _ = writeln!(
            md,
            "| learner | {} | mean | sd | ceiling's mean | minus ceiling (mean) | 95 % interval | reads |",
            heads.join(" | ")
        );
        let _ = writeln!(
            md,
            "|---|{}---|---|---|---|---|---|",
            "---|".repeat(worlds.len())
        );
        for name in learner_names.iter().filter(|n| *n != ORACLE) {
            let capture: Vec<Option<f64>> = worlds
                .iter()
                .map(|rows| tradeoff::captured(rows, class, name, BUDGET))
                .collect();
            let Some(capture) = capture.into_iter().collect::<Option<Vec<f64>>>() else {
                continue;
            };
            let (mean, sd) = mean_sd(&capture);
            let cells: Vec<String> = capture
                .iter()
                .map(|c| format!("{:.0} %", 100.0 * c))
                .collect();
            let ceiling = ceiling_of(name);
            let ceiling_capture: Option<Vec<f64>> = (!name.starts_with(CEILING_PREFIX))
                .then(|| {
                    worlds
                        .iter()
                        .map(|rows| tradeoff::captured(rows, class, &ceiling, BUDGET))
                        .collect()
                })
                .flatten();
            let (ceiling_mean, diff, interval, reads) = match &ceiling_capture {
                Some(c) => {
                    let d: Vec<f64> = capture.iter().zip(c).map(|(a, b)| a - b).collect();
                    let (dm, _) = mean_sd(&d);
                    let i = t_interval(&d);
                    let reads = match i {
                        Some((lo, _)) if lo > 0.0 => {
                            "above its ceiling beyond the interval: the ceiling is wrong"
                        }
                        Some((_, hi)) if hi < 0.0 => "below its ceiling",
                        Some(_) => "consistent with its ceiling",
                        None => "-",
                    };
                    (
                        format!("{:.0} %", 100.0 * mean_sd(c).0),
                        format!("{:+.1} pts", 100.0 * dm),
                        i.map_or("-".into(), |(lo, hi)| {
                            format!("{:+.1} .. {:+.1} pts", 100.0 * lo, 100.0 * hi)
                        }),
                        reads,
                    )
                }
                None => ("-".into(), "-".into(), "-".into(), "-"),
            };
            let _ = writeln!(
                md,
                "| {name} | {} | {:.0} % | {:.0} pts | {ceiling_mean} | {diff} | {interval} | {reads} |",
                cells.join(" | "),
                100.0 * mean,
                100.0 * sd
            );
        }
    }
    md
}
