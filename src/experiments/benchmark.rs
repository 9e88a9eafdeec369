//! Benchmark instances: seeded missions with a weather each, stored as JSON.

use crate::error::{Error, Location, Result};
use crate::graph::Graph;
use crate::mission::Mission;
use crate::sim::dataset::random_mission;
use crate::sim::{Weather, WeatherClass};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of a benchmark file.
pub const FORMAT_NAME: &str = "agvplan-benchmarks";
/// The `version` field this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// One instance: a mission, a weather, and the seed of its simulations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    /// Position in the benchmark, from 0.
    pub id: u32,
    /// `fine`, `moderate`, `difficult` (weather drawn in that class) or `mixed` (each
    /// component uniform in 0..=10).
    pub group: String,
    /// The weather of the mission.
    pub weather: Weather,
    /// Start node label.
    pub start: String,
    /// End node label.
    pub end: String,
    /// Mandatory node labels.
    pub mandatory: Vec<String>,
    /// Seed of the simulations that count the walk's interventions.
    pub simulation_seed: u64,
}

impl Instance {
    /// The mission on `graph` (labels resolved).
    pub fn mission(&self, graph: &Graph) -> Result<Mission> {
        Mission::from_labels(
            graph,
            &self.start,
            &self.end,
            &crate::mission::MandatorySpec::Labels(self.mandatory.clone()),
        )
    }
}

/// A benchmark file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Benchmark {
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// Always [`FORMAT_VERSION`].
    pub version: u32,
    /// The graph the instances refer to.
    pub graph: String,
    /// The seed the instances were drawn with.
    pub seed: u64,
    /// The instances, group by group.
    pub instances: Vec<Instance>,
}

/// The groups, in table order.
pub const GROUPS: [&str; 4] = ["fine", "moderate", "difficult", "mixed"];

/// Instances per group of the shipped benchmark.
pub const DEFAULT_PER_GROUP: usize = 50;

/// `per_group` instances for each of [`GROUPS`], missions as in the datasets (1-10 mandatory
/// nodes within 1.5 km of the start). Deterministic in `seed`.
pub fn generate(graph: &Graph, graph_name: &str, per_group: usize, seed: u64) -> Benchmark {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut instances = Vec::new();
    for group in GROUPS {
        for _ in 0..per_group {
            let weather = match WeatherClass::parse(group) {
                Some(class) => class.sample(&mut rng),
                None => Weather::random(&mut rng),
            };
            let m = random_mission(graph, 10, &mut rng);
            instances.push(Instance {
                id: instances.len() as u32,
                group: group.to_string(),
                weather,
                start: graph.label(m.start).to_string(),
                end: graph.label(m.end).to_string(),
                mandatory: m
                    .mandatory
                    .iter()
                    .map(|&v| graph.label(v).to_string())
                    .collect(),
                simulation_seed: rng.random(),
            });
        }
    }
    Benchmark {
        format: FORMAT_NAME.into(),
        version: FORMAT_VERSION,
        graph: graph_name.into(),
        seed,
        instances,
    }
}

impl Benchmark {
    /// The file's JSON text (pretty, with a final newline).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("benchmarks serialise") + "\n"
    }

    /// Reads and checks a benchmark file (`-`: standard input).
    pub fn load(path: &Path) -> Result<Benchmark> {
        let text = crate::io::files::read_text(path)?;
        let at = |line| Location::new(Some(path.to_path_buf()), line);
        let b: Benchmark = serde_json::from_str(&text)
            .map_err(|e| Error::parse(at(Some(e.line())), format!("not a benchmark file: {e}")))?;
        if b.format != FORMAT_NAME || b.version != FORMAT_VERSION {
            return Err(Error::parse(
                at(None),
                format!(
                    "expected {FORMAT_NAME} version {FORMAT_VERSION}, got {} version {}",
                    b.format, b.version
                ),
            ));
        }
        for i in &b.instances {
            Weather::new(
                i64::from(i.weather.rain),
                i64::from(i.weather.fog),
                i64::from(i.weather.wind),
            )?;
        }
        Ok(b)
    }
}
