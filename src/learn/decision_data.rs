//! Training data for decisions: missions on maps, each with its weather and a full observed
//! cost vector (every edge traversed `K` times in the simulator under that weather, 8 by
//! default: the share a human took over, an unbiased draw of the edge's expected cost
//! `1 - p`).
//!
//! The file (`agvplan decisions --decision-graph G --out FILE.npz`) is a NumPy `.npz` archive; `E_k` is map
//! `k`'s edge count, `E` the sum over maps, `N` the instances, `C = sum_i E_map(i)`:
//!
//! | array | type, shape | what |
//! |---|---|---|
//! | `map_nodes` | int64 `[maps]` | nodes of each map |
//! | `map_edge_offsets` | int64 `[maps + 1]` | map `k`'s edges are rows `offsets[k]..offsets[k+1]` |
//! | `edge_endpoints` | int64 `[E, 2]` | node indices within the map |
//! | `edge_attributes` | float64 `[E, 7]` | max slope (deg), distance (m), wetness, vegetation, exposure, roughness, stream |
//! | `instance_map` | int64 `[N]` | the instance's map |
//! | `weather` | int64 `[N, 3]` | rain, fog, wind (0..10) |
//! | `weather_class` | int64 `[N]` | 0 fine, 1 moderate, 2 difficult, 3 mixed |
//! | `start`, `end` | int64 `[N]` | node indices |
//! | `mandatory`, `mandatory_offsets` | int64 `[M]`, `[N + 1]` | each instance's mandatory nodes |
//! | `observed_costs` | float64 `[C]` | instance `i`'s edges in map order, instance after instance |
//!
//! The features of edge `e` in instance `i` are `[rain, fog, wind, max slope, distance]` (the
//! paper's) and the five attributes after them (the extended set), as
//! [`super::costs::edge_features`] builds them.

use super::costs::edge_features;
use super::data::FeatureSet;
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::mission::Mission;
use crate::sim::{EdgeConditions, Weather};
use ndarray::{Array1, Array2};
use std::path::Path;
use std::sync::Arc;

/// One mission with its weather and observed costs.
#[derive(Debug, Clone, PartialEq)]
pub struct DecisionInstance {
    /// Index of its map in [`DecisionSet::maps`].
    pub map: usize,
    /// The mission.
    pub mission: Mission,
    /// Its weather.
    pub weather: Weather,
    /// Its weather group: `fine`, `moderate`, `difficult` or `mixed`.
    pub group: String,
    /// One observed cost per edge of its map (1: a human took over), edge order.
    pub observed: Vec<f64>,
}

/// Maps and the decision instances on them.
#[derive(Debug, Clone)]
pub struct DecisionSet {
    /// The maps, by name.
    pub maps: Vec<(String, Arc<Graph>)>,
    /// The instances.
    pub instances: Vec<DecisionInstance>,
}

/// The weather groups, as `weather_class` codes.
const GROUP_CODES: [&str; 4] = ["fine", "moderate", "difficult", "mixed"];

impl DecisionSet {
    /// The raw features `set` of instance `i`'s edges (one row an edge).
    pub fn features(&self, i: usize, set: FeatureSet) -> Result<Array2<f64>> {
        let inst = &self.instances[i];
        edge_features(&self.maps[inst.map].1, inst.weather, set)
    }

    /// Writes the set as the `.npz` archive of the module documentation.
    pub fn write_npz(&self, path: &Path) -> Result<()> {
        let bytes = self.npz_bytes().map_err(|e| Error::Write {
            path: path.to_path_buf(),
            source: std::io::Error::other(e),
        })?;
        crate::io::files::write_bytes(path, &bytes)
    }

    /// The `.npz` archive in memory (an error as its text).
    fn npz_bytes(&self) -> std::result::Result<Vec<u8>, String> {
        let text = |e: &dyn std::fmt::Display| e.to_string();
        let mut npz = ndarray_npy::NpzWriter::new_compressed(std::io::Cursor::new(Vec::new()));
        for (name, array) in self.integer_arrays() {
            npz.add_array(name, &array).map_err(|e| text(&e))?;
        }
        let (endpoints, attributes) = self.edge_arrays().map_err(|e| text(&e))?;
        npz.add_array("edge_endpoints", &endpoints)
            .map_err(|e| text(&e))?;
        npz.add_array("edge_attributes", &attributes)
            .map_err(|e| text(&e))?;
        let weather = Array2::from_shape_fn((self.instances.len(), 3), |(i, j)| {
            let w = self.instances[i].weather;
            i64::from([w.rain, w.fog, w.wind][j])
        });
        npz.add_array("weather", &weather).map_err(|e| text(&e))?;
        let observed: Array1<f64> = self
            .instances
            .iter()
            .flat_map(|i| i.observed.iter().copied())
            .collect();
        npz.add_array("observed_costs", &observed)
            .map_err(|e| text(&e))?;
        Ok(npz.finish().map_err(|e| text(&e))?.into_inner())
    }

    fn integer_arrays(&self) -> Vec<(&'static str, Array1<i64>)> {
        let n = |v: usize| v as i64;
        let mut offsets = vec![0i64];
        for (_, g) in &self.maps {
            offsets.push(offsets[offsets.len() - 1] + n(g.edge_count()));
        }
        let node = |v: crate::graph::NodeId| n(v.index());
        let mut mandatory_offsets = vec![0i64];
        for i in &self.instances {
            mandatory_offsets.push(
                mandatory_offsets[mandatory_offsets.len() - 1] + n(i.mission.mandatory.len()),
            );
        }
        let per = |f: &dyn Fn(&DecisionInstance) -> i64| -> Array1<i64> {
            self.instances.iter().map(f).collect()
        };
        vec![
            (
                "map_nodes",
                self.maps.iter().map(|(_, g)| n(g.node_count())).collect(),
            ),
            ("map_edge_offsets", offsets.into()),
            ("instance_map", per(&|i| n(i.map))),
            (
                "weather_class",
                per(&|i| n(GROUP_CODES.iter().position(|g| *g == i.group).unwrap_or(3))),
            ),
            ("start", per(&|i| node(i.mission.start))),
            ("end", per(&|i| node(i.mission.end))),
            (
                "mandatory",
                self.instances
                    .iter()
                    .flat_map(|i| i.mission.mandatory.iter().map(|&v| node(v)))
                    .collect(),
            ),
            ("mandatory_offsets", mandatory_offsets.into()),
        ]
    }

    fn edge_arrays(&self) -> Result<(Array2<i64>, Array2<f64>)> {
        let total: usize = self.maps.iter().map(|(_, g)| g.edge_count()).sum();
        let (mut endpoints, mut attributes) =
            (Array2::zeros((total, 2)), Array2::zeros((total, 7)));
        let mut row = 0;
        for (_, g) in &self.maps {
            for e in g.edge_ids() {
                let (u, v) = g.endpoints(e);
                endpoints[[row, 0]] = u.index() as i64;
                endpoints[[row, 1]] = v.index() as i64;
                let edge = g.edge(e);
                let c = EdgeConditions::of(edge)?;
                let values = [
                    edge.max_slope.unwrap_or(f64::NAN),
                    edge.distance,
                    c.wetness,
                    c.vegetation,
                    c.exposure,
                    c.roughness,
                    c.stream,
                ];
                for (j, x) in values.into_iter().enumerate() {
                    attributes[[row, j]] = x;
                }
                row += 1;
            }
        }
        Ok((endpoints, attributes))
    }
}
