//! Mission datasets, as in the paper's "Environment Simulation": random weather and missions,
//! a planned walk, one simulated traversal per step, one row per traversed edge.

use super::teacher::{EdgeConditions, Teacher};
use super::weather::{Weather, WeatherClass};
use crate::error::{Error, Location, Result};
use crate::graph::generate::random_nodes;
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::engines::scalar_dp::scalar_dp;
use crate::planning::Objective;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One traversed edge. `label` is 1 when the traversal was feasible (no human needed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Rain, 0..10.
    pub rain: u8,
    /// Fog, 0..10.
    pub fog: u8,
    /// Wind, 0..10.
    pub wind: u8,
    /// The edge's steepest slope, degrees.
    pub max_slope: f64,
    /// The edge's 3-D distance, metres.
    pub distance: f64,
    /// 1 if the vehicle got through without a take-over.
    pub label: u8,
    /// The mission the row comes from (splits are by mission).
    pub mission: u32,
    /// The edge's index in the graph.
    pub edge: u32,
    /// The class of the mission's weather.
    pub weather_class: WeatherClass,
    /// The edge's measurable hidden attributes, for the extended feature set (absent from
    /// datasets that do not have them): wetness, vegetation, exposure, roughness, stream.
    pub wetness: Option<f64>,
    /// See [`Row::wetness`].
    pub vegetation: Option<f64>,
    /// See [`Row::wetness`].
    pub exposure: Option<f64>,
    /// See [`Row::wetness`].
    pub roughness: Option<f64>,
    /// See [`Row::wetness`].
    pub stream: Option<f64>,
}

/// The optional columns of a dataset, the edge attributes of the extended feature set, in its
/// column order.
pub const EXTENDED_COLUMNS: [&str; 5] =
    ["wetness", "vegetation", "exposure", "roughness", "stream"];

/// Parameters of a dataset. Defaults: 6000 missions, 1 to 10 mandatory nodes, 30 % randomised
/// walks, seed 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DatasetParams {
    /// Missions simulated.
    pub missions: usize,
    /// Most mandatory nodes per mission.
    pub max_mandatory: usize,
    /// Share of missions driven on a walk planned with randomly perturbed distances, so the
    /// data are not only shortest walks.
    pub randomised_share: f64,
    /// Seed of the missions, weather and outcomes.
    pub seed: u64,
}

impl Default for DatasetParams {
    fn default() -> Self {
        Self {
            missions: 6000,
            max_mandatory: 10,
            randomised_share: 0.3,
            seed: 1,
        }
    }
}

/// Radius, metres, around the start within which a mission's other nodes are drawn: missions
/// of a few kilometres, as in the paper.
pub const MISSION_RADIUS: f64 = 1200.0;

/// A random mission with `1..=max_mandatory` mandatory nodes: a uniform start, then the end and
/// the mandatory nodes uniformly among the nodes within [`MISSION_RADIUS`] of it (all nodes if
/// the graph has no coordinates).
pub fn random_mission(graph: &Graph, max_mandatory: usize, rng: &mut impl Rng) -> Mission {
    let k = rng.random_range(1..=max_mandatory.max(1));
    let start = random_nodes(graph, 1, rng.random())[0];
    let near: Vec<NodeId> = match graph.node(start).coords {
        Some(c0) => graph
            .node_ids()
            .filter(|&v| {
                v != start
                    && graph
                        .node(v)
                        .coords
                        .is_some_and(|c| (c[0] - c0[0]).hypot(c[1] - c0[1]) <= MISSION_RADIUS)
            })
            .collect(),
        None => graph.node_ids().filter(|&v| v != start).collect(),
    };
    let mut pool = near;
    let take = (k + 1).min(pool.len());
    for i in 0..take {
        let j = rng.random_range(i..pool.len());
        pool.swap(i, j);
    }
    let picks = &pool[..take];
    let end = picks.first().copied().unwrap_or(start);
    Mission::new(start, end, picks.get(1..).unwrap_or(&[]).to_vec())
}

/// The distance-optimal walk of a mission (DP engine, exact), or on distances scaled by
/// `factors` (one per edge) for randomised walks.
pub fn planned_walk(
    graph: &Graph,
    mission: &Mission,
    factors: Option<&[f64]>,
) -> Result<Vec<NodeId>> {
    let planned = match factors {
        None => scalar_dp(graph, mission, Objective::Distance)?,
        Some(f) => {
            let mut g = graph.clone();
            for e in graph.edge_ids() {
                g.edge_mut(e).distance *= f[e.index()];
            }
            scalar_dp(&g, mission, Objective::Distance)?
        }
    };
    planned
        .map(|a| a.walk)
        .ok_or_else(|| Error::InvalidMission("a mission node is unreachable".into()))
}

/// Simulates `params.missions` missions; deterministic in the seed.
pub fn simulate(graph: &Graph, teacher: &dyn Teacher, params: &DatasetParams) -> Result<Vec<Row>> {
    let conditions: Vec<EdgeConditions> = graph
        .edge_ids()
        .map(|e| EdgeConditions::of(graph.edge(e)))
        .collect::<Result<_>>()?;
    let mut rows = Vec::new();
    for m in 0..params.missions {
        let mut rng =
            ChaCha8Rng::seed_from_u64(params.seed.wrapping_mul(0x9e37_79b9).wrapping_add(m as u64));
        // Each component independent: the data then hold weathers bad in one respect only.
        let weather = Weather::random(&mut rng);
        let class = WeatherClass::of(weather);
        let mission = random_mission(graph, params.max_mandatory, &mut rng);
        let factors: Option<Vec<f64>> =
            (rng.random::<f64>() < params.randomised_share).then(|| {
                graph
                    .edge_ids()
                    .map(|_| rng.random_range(0.5..2.0))
                    .collect()
            });
        let walk = planned_walk(graph, &mission, factors.as_deref())?;
        for step in walk.windows(2) {
            let e = graph
                .find_edge(step[0], step[1])
                .expect("walks follow edges");
            if graph.is_connector(e) {
                continue; // half of a parallel edge, already counted
            }
            let c = &conditions[e.index()];
            let outcome = teacher.traverse(c, weather, &mut rng);
            rows.push(Row {
                rain: weather.rain,
                fog: weather.fog,
                wind: weather.wind,
                max_slope: c.max_slope,
                distance: c.distance,
                label: u8::from(outcome.is_feasible()),
                mission: m as u32,
                edge: e.index() as u32,
                weather_class: class,
                wetness: Some(c.wetness),
                vegetation: Some(c.vegetation),
                exposure: Some(c.exposure),
                roughness: Some(c.roughness),
                stream: Some(c.stream),
            });
        }
    }
    Ok(rows)
}

/// Interventions of a walk under a weather: one seeded simulation of every traversal (as the
/// paper counts) and the expected count (sum of failure probabilities).
pub fn interventions(
    graph: &Graph,
    teacher: &dyn Teacher,
    walk: &[NodeId],
    weather: Weather,
    rng: &mut dyn rand::RngCore,
) -> Result<(u32, f64)> {
    let (mut sampled, mut expected) = (0u32, 0.0);
    for step in walk.windows(2) {
        let e = graph
            .find_edge(step[0], step[1])
            .ok_or_else(|| Error::InvalidMission("the walk leaves the graph".into()))?;
        if graph.is_connector(e) {
            continue; // half of a parallel edge, already counted
        }
        let c = EdgeConditions::of(graph.edge(e))?;
        expected += teacher.failure_probability(&c, weather);
        sampled += u32::from(!teacher.traverse(&c, weather, rng).is_feasible());
    }
    Ok((sampled, expected))
}

/// Writes rows as CSV (header `rain,fog,wind,max_slope,distance,label,mission,edge,weather_class`).
pub fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    crate::io::write_csv_records(path, rows)
}

/// Reads a dataset CSV (ours or another simulator's with the same columns); every bad row is
/// reported with its line number.
pub fn read_csv(path: &Path) -> Result<Vec<Row>> {
    let text = crate::io::files::read_text(path)?;
    parse_csv(&text, Some(path))
}

/// Parses dataset CSV text; see [`read_csv`].
pub fn parse_csv(text: &str, file: Option<&Path>) -> Result<Vec<Row>> {
    let at = |line: usize| Location::new(file.map(Path::to_path_buf), Some(line));
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| Error::parse(at(1), format!("cannot read the header: {e}")))?
        .clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| Error::parse(at(1), format!("missing column '{name}'")))
    };
    let names = [
        "rain",
        "fog",
        "wind",
        "max_slope",
        "distance",
        "label",
        "mission",
        "edge",
        "weather_class",
    ];
    let idx: Vec<usize> = names.iter().map(|n| col(n)).collect::<Result<_>>()?;
    // The extended columns are optional, but all or none.
    let extended: Vec<Option<usize>> = EXTENDED_COLUMNS
        .iter()
        .map(|n| headers.iter().position(|h| h == *n))
        .collect();
    let mut rows = Vec::new();
    let mut errors = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                errors.push(format!("line {line}: {e}"));
                continue;
            }
        };
        let get = |k: usize| rec.get(idx[k]).unwrap_or("");
        let row = (|| -> std::result::Result<Row, String> {
            let weather = |k: usize| -> std::result::Result<u8, String> {
                let v: i64 = get(k)
                    .parse()
                    .map_err(|_| format!("{} '{}' is not an integer", names[k], get(k)))?;
                if (0..=10).contains(&v) {
                    Ok(v as u8)
                } else {
                    Err(format!("{} {v} is outside 0..10", names[k]))
                }
            };
            let real = |k: usize| -> std::result::Result<f64, String> {
                get(k)
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| format!("{} '{}' is not a number", names[k], get(k)))
            };
            let optional = |k: usize| -> std::result::Result<Option<f64>, String> {
                match extended[k].map(|c| rec.get(c).unwrap_or("")) {
                    None | Some("") => Ok(None),
                    Some(text) => text
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .map(Some)
                        .ok_or_else(|| format!("{} '{text}' is not a number", EXTENDED_COLUMNS[k])),
                }
            };
            let label = match get(5) {
                "0" => 0,
                "1" => 1,
                other => return Err(format!("label '{other}' is not 0 or 1")),
            };
            let int = |k: usize| {
                get(k)
                    .parse::<u32>()
                    .map_err(|_| format!("{} '{}' is not a count", names[k], get(k)))
            };
            Ok(Row {
                rain: weather(0)?,
                fog: weather(1)?,
                wind: weather(2)?,
                max_slope: real(3)?,
                distance: real(4)?,
                label,
                mission: int(6)?,
                edge: int(7)?,
                weather_class: WeatherClass::parse(get(8)).ok_or_else(|| {
                    format!(
                        "weather_class '{}' is not fine, moderate or difficult",
                        get(8)
                    )
                })?,
                wetness: optional(0)?,
                vegetation: optional(1)?,
                exposure: optional(2)?,
                roughness: optional(3)?,
                stream: optional(4)?,
            })
        })();
        match row {
            Ok(r) => rows.push(r),
            Err(m) => errors.push(format!("line {line}: {m}")),
        }
    }
    if !errors.is_empty() {
        let shown: Vec<String> = errors.iter().take(20).cloned().collect();
        let more = if errors.len() > 20 {
            format!("\n... and {} more", errors.len() - 20)
        } else {
            String::new()
        };
        return Err(Error::parse(
            Location::new(file.map(Path::to_path_buf), None),
            format!("{} bad row(s):\n{}{more}", errors.len(), shown.join("\n")),
        ));
    }
    Ok(rows)
}

/// Train, validation and test splits by mission (no mission in two splits), seeded: returns the
/// row indices of each split with about `fractions` of the missions each.
pub fn split_by_mission(rows: &[Row], fractions: [f64; 2], seed: u64) -> [Vec<usize>; 3] {
    let mut missions: Vec<u32> = rows.iter().map(|r| r.mission).collect();
    missions.sort_unstable();
    missions.dedup();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in (1..missions.len()).rev() {
        let j = rng.random_range(0..=i);
        missions.swap(i, j);
    }
    let n = missions.len() as f64;
    let cut1 = (fractions[0] * n).round() as usize;
    let cut2 = cut1 + (fractions[1] * n).round() as usize;
    let mut split_of = std::collections::HashMap::new();
    for (k, m) in missions.iter().enumerate() {
        split_of.insert(
            *m,
            if k < cut1 {
                0
            } else if k < cut2 {
                1
            } else {
                2
            },
        );
    }
    let mut out: [Vec<usize>; 3] = Default::default();
    for (i, r) in rows.iter().enumerate() {
        out[split_of[&r.mission]].push(i);
    }
    out
}

/// Interventions of distance-optimal walks on `per_class` random missions per weather class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassCalibration {
    /// The weather class.
    pub class: WeatherClass,
    /// Missions measured.
    pub instances: usize,
    /// Mean interventions in one simulation per walk.
    pub mean_sampled: f64,
    /// Mean expected interventions (sum of failure probabilities).
    pub mean_expected: f64,
    /// Mean walk length, metres.
    pub mean_distance_m: f64,
    /// Mean steps per walk.
    pub mean_steps: f64,
}

/// Random missions per weather class of the calibration summary `agvplan simulate` prints.
pub const DEFAULT_CALIBRATION_MISSIONS: usize = 50;

/// Measures [`ClassCalibration`] for each weather class; deterministic in `seed`.
pub fn intervention_calibration(
    graph: &Graph,
    teacher: &dyn Teacher,
    per_class: usize,
    max_mandatory: usize,
    seed: u64,
) -> Result<Vec<ClassCalibration>> {
    let mut out = Vec::new();
    for (ci, class) in WeatherClass::ALL.into_iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(1000 * ci as u64));
        let (mut s, mut x, mut d, mut steps) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..per_class {
            let weather = class.sample(&mut rng);
            let mission = random_mission(graph, max_mandatory, &mut rng);
            let walk = planned_walk(graph, &mission, None)?;
            let (sampled, expected) = interventions(graph, teacher, &walk, weather, &mut rng)?;
            s += f64::from(sampled);
            x += expected;
            steps += (walk.len() - 1) as f64;
            d += walk
                .windows(2)
                .map(|w| graph.distance(graph.find_edge(w[0], w[1]).expect("edge")))
                .sum::<f64>();
        }
        let k = per_class.max(1) as f64;
        out.push(ClassCalibration {
            class,
            instances: per_class,
            mean_sampled: s / k,
            mean_expected: x / k,
            mean_distance_m: d / k,
            mean_steps: steps / k,
        });
    }
    Ok(out)
}

/// Feasible rates of a dataset, overall and per weather class.
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibilitySummary {
    /// Rows in all.
    pub rows: usize,
    /// Share of rows labelled feasible.
    pub feasible_rate: f64,
    /// Per class: the class, its rows and their feasible rate.
    pub by_class: Vec<(WeatherClass, usize, f64)>,
}

impl FeasibilitySummary {
    /// The summary of `rows` (rates of an empty set are 0).
    pub fn of(rows: &[Row]) -> Self {
        let rate = |of: &[&Row]| {
            of.iter().filter(|r| r.label == 1).count() as f64 / of.len().max(1) as f64
        };
        let all: Vec<&Row> = rows.iter().collect();
        let by_class = WeatherClass::ALL
            .into_iter()
            .map(|class| {
                let of: Vec<&Row> = rows.iter().filter(|r| r.weather_class == class).collect();
                (class, of.len(), rate(&of))
            })
            .collect();
        Self {
            rows: rows.len(),
            feasible_rate: rate(&all),
            by_class,
        }
    }
}
