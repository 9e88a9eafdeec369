//! Decision training data simulated on a protocol's training maps: on each map, missions and
//! weathers drawn as the benchmark's are ([`super::benchmark::generate`], its four weather
//! groups), and every edge traversed a few times under the mission's weather, so that each
//! instance holds a full observed cost vector ([`crate::learn::decision_data`]).

use super::benchmark::generate;
use crate::error::Result;
use crate::graph::Graph;
use crate::learn::decision_data::{DecisionInstance, DecisionSet};
use crate::sim::{EdgeConditions, Teacher};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;

/// Default instances a weather group on each map: 8 maps x 4 groups x 50 = 1,600 instances on
/// the new-map protocol's training maps, 200 on the one map of the same-map protocol.
pub const DEFAULT_PER_GROUP: usize = 50;

/// `per_group` instances for each weather group on each of `maps` (map `k` drawn with seed
/// `seed + k`), each edge traversed `traversals` times with the instance's simulation seed; an
/// edge's observed cost is the share of its traversals a human took over (with one traversal,
/// 0 or 1; more give a less noisy, still unbiased, draw of the expected cost).
pub fn simulate_decisions(
    maps: Vec<(String, Graph)>,
    teacher: &dyn TeacherSync,
    per_group: usize,
    traversals: usize,
    seed: u64,
) -> Result<DecisionSet> {
    if !(1..=1000).contains(&traversals) {
        return Err(crate::error::Error::setting(
            "decision_traversals",
            format!("{traversals} is not 1 to 1000 traversals an edge"),
        ));
    }
    let maps: Vec<(String, Arc<Graph>)> = maps.into_iter().map(|(n, g)| (n, Arc::new(g))).collect();
    let parts: Vec<Result<Vec<DecisionInstance>>> = maps
        .par_iter()
        .enumerate()
        .map(|(k, (name, graph))| {
            let benchmark = generate(graph, name, per_group, seed + k as u64);
            let conditions: Vec<EdgeConditions> = graph
                .edge_ids()
                .map(|e| EdgeConditions::of(graph.edge(e)))
                .collect::<Result<_>>()?;
            benchmark
                .instances
                .iter()
                .map(|inst| {
                    let mut rng = ChaCha8Rng::seed_from_u64(inst.simulation_seed);
                    let observed = conditions
                        .iter()
                        .map(|c| {
                            let failures = (0..traversals)
                                .filter(|_| {
                                    !teacher.traverse(c, inst.weather, &mut rng).is_feasible()
                                })
                                .count();
                            failures as f64 / traversals as f64
                        })
                        .collect();
                    Ok(DecisionInstance {
                        map: k,
                        mission: inst.mission(graph)?,
                        weather: inst.weather,
                        group: inst.group.clone(),
                        observed,
                    })
                })
                .collect()
        })
        .collect();
    let mut instances = Vec::new();
    for part in parts {
        instances.extend(part?);
    }
    Ok(DecisionSet { maps, instances })
}

/// A teacher the maps can share across threads.
pub trait TeacherSync: Teacher + Sync {}

impl<T: Teacher + Sync> TeacherSync for T {}

/// The maps a protocol's decisions are drawn on: the world's training maps (new-map, with
/// `doc`'s loose-ground model) or `doc`'s own graph (same-map).
pub fn protocol_maps(
    doc: &crate::io::json::GraphDocument,
    training_maps: bool,
) -> Result<Vec<(String, Graph)>> {
    if training_maps {
        let maps = super::world::training_maps(super::world::loose_ground_of(doc)?);
        let graphs = super::world::build_all(&maps)?;
        Ok(maps.into_iter().map(|m| m.name).zip(graphs).collect())
    } else {
        let name = doc.name.clone().unwrap_or_else(|| "graph".into());
        Ok(vec![(name, doc.graph.clone())])
    }
}
