//! The world's maps: besides the benchmark map (the shipped DEM's default window, seed 1), the
//! training maps of the new-map protocol and the population the information ceilings are
//! estimated on. None of them overlaps the benchmark map: six other windows of the shipped DEM
//! (each with its own seed, so its own waypoints and hidden residual) and two procedural
//! terrains. A learner trained on them has never seen an edge of the benchmark map.

use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::io::json::GraphDocument;
use crate::sim::dataset::{simulate, DatasetParams, Row};
use crate::sim::FailureModel;
use crate::terrain::fields::LooseGround;
use crate::terrain::waypoints::WaypointParams;
use crate::terrain::{default_dem_path, TerrainSource, DEFAULT_WINDOW};
use rayon::prelude::*;

/// One map of the world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldMap {
    /// Its name in logs and tables.
    pub name: String,
    /// The terrain.
    pub source: TerrainSource,
    /// The waypoint graph's parameters (seed, loose-ground model).
    pub params: WaypointParams,
}

impl WorldMap {
    /// Builds the map's waypoint graph.
    pub fn build(&self) -> Result<Graph> {
        crate::terrain::build(&self.source, &self.params).map(|(_, doc)| doc.graph)
    }
}

/// Windows `[row0, col0, rows, cols]` of the shipped 344 x 403 DEM that do not overlap
/// [`DEFAULT_WINDOW`] (rows 120-219, columns 140-259), each the default window's size.
pub const TRAINING_WINDOWS: [[usize; 4]; 6] = [
    [0, 0, 100, 120],
    [0, 140, 100, 120],
    [0, 280, 100, 120],
    [230, 0, 100, 120],
    [230, 140, 100, 120],
    [230, 280, 100, 120],
];

/// Cells per side of the procedural training terrains (30 m cells: 9 km, about the benchmark
/// map's extent).
pub const PROCEDURAL_SIZE: usize = 300;

/// The training maps of the new-map protocol, with `loose_ground` as the world's loose-ground
/// model: the six [`TRAINING_WINDOWS`] (seeds 2-7) and two procedural terrains (seeds 8, 9).
pub fn training_maps(loose_ground: LooseGround) -> Vec<WorldMap> {
    let params = |seed| WaypointParams {
        seed,
        loose_ground,
        ..WaypointParams::default()
    };
    let mut maps: Vec<WorldMap> = TRAINING_WINDOWS
        .iter()
        .zip(2u64..)
        .map(|(w, seed)| WorldMap {
            name: format!("dem-{}-{}-seed{seed}", w[0], w[1]),
            source: TerrainSource::Dem {
                path: default_dem_path(),
                window: Some(*w),
            },
            params: params(seed),
        })
        .collect();
    for seed in [8, 9] {
        maps.push(WorldMap {
            name: format!("procedural-seed{seed}"),
            source: TerrainSource::Procedural {
                size: PROCEDURAL_SIZE,
            },
            params: params(seed),
        });
    }
    debug_assert!(TRAINING_WINDOWS
        .iter()
        .all(|w| !overlaps(*w, DEFAULT_WINDOW)));
    maps
}

fn overlaps(a: [usize; 4], b: [usize; 4]) -> bool {
    a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]
}

/// Builds every map's graph, in parallel; in the order given.
pub fn build_all(maps: &[WorldMap]) -> Result<Vec<Graph>> {
    maps.par_iter()
        .map(|m| {
            m.build().map_err(|e| match e {
                Error::InvalidSetting { setting, message } => Error::InvalidSetting {
                    setting,
                    message: format!("training map {}: {message}", m.name),
                },
                other => other,
            })
        })
        .collect()
}

/// The new-map protocol's dataset: `params.missions` missions spread evenly over `graphs` (the
/// training maps, in order; the first maps take the remainder), map `k` simulated with seed
/// `params.seed + k`, mission ids numbered on across maps (splits stay by mission), `edge` the
/// index in the row's own map.
pub fn simulate_maps(
    graphs: &[Graph],
    teacher: &FailureModel,
    params: &DatasetParams,
) -> Result<Vec<Row>> {
    if graphs.is_empty() {
        return Err(Error::setting("maps", "name at least one map"));
    }
    let n = graphs.len();
    let parts: Vec<Result<Vec<Row>>> = graphs
        .par_iter()
        .enumerate()
        .map(|(k, g)| {
            let p = DatasetParams {
                missions: params.missions / n + usize::from(k < params.missions % n),
                seed: params.seed + k as u64,
                ..*params
            };
            simulate(g, teacher, &p)
        })
        .collect();
    let mut rows = Vec::new();
    let mut offset = 0u32;
    for part in parts {
        let part = part?;
        let missions = part.iter().map(|r| r.mission + 1).max().unwrap_or(0);
        rows.extend(part.into_iter().map(|r| Row {
            mission: r.mission + offset,
            ..r
        }));
        offset += missions;
    }
    Ok(rows)
}

/// The loose-ground model a waypoint graph was built with (its metadata `params.loose_ground`);
/// an error for a graph that was not built by `agvplan terrain` (or before the model existed).
pub fn loose_ground_of(doc: &GraphDocument) -> Result<LooseGround> {
    let value = doc
        .metadata
        .get("params")
        .and_then(|p| p.get("loose_ground"))
        .ok_or_else(|| {
            Error::InvalidGraph(
                "the graph's metadata has no params.loose_ground: the world's ceilings need a \
                 waypoint graph built by agvplan terrain"
                    .into(),
            )
        })?;
    let model: LooseGround = serde_json::from_value(value.clone()).map_err(|e| {
        Error::InvalidGraph(format!(
            "the graph's params.loose_ground is not a model: {e}"
        ))
    })?;
    model.check()?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_training_window_overlaps_the_benchmark_map() {
        for w in TRAINING_WINDOWS {
            assert!(!overlaps(w, DEFAULT_WINDOW), "{w:?}");
            assert!(
                w[0] + w[2] <= 344 && w[1] + w[3] <= 403,
                "{w:?} is outside the DEM"
            );
        }
        assert!(overlaps(DEFAULT_WINDOW, DEFAULT_WINDOW));
        assert_eq!(training_maps(LooseGround::default()).len(), 8);
    }
}
