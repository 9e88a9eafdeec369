//! The exact cross-check engine, independent of the MILP: shortest paths between terminals
//! (Dijkstra) and Held-Karp over the mandatory set.
//!
//! Exact when there is no pass limit: cut an optimal walk at the first visit of each mandatory
//! node; each piece can be replaced by a shortest path between its ends without making the walk
//! worse. For `distance` and `lex` (eps 0) the costs are lexicographic pairs (distance,
//! preference); for `weighted`, the scalar `distance + lambda * preference`.

use super::report::{StageReport, StageStatus};
use super::settings::Objective;
use crate::algo::dijkstra::{dijkstra_with_adjacency, ShortestPaths};
use crate::algo::held_karp::{held_karp, MAX_TARGETS};
use crate::algo::{Lex, PathCost};
use crate::error::{Error, Result};
use crate::graph::{EdgeId, Graph, NodeId};
use crate::mission::Mission;
use std::time::Instant;

/// The DP engine's answer before validation: a walk, the engine's own cost sums, stage reports.
pub struct DpAnswer {
    pub walk: Vec<NodeId>,
    pub distance: f64,
    pub preference: f64,
    pub stages: Vec<StageReport>,
}

fn best_walk<C: PathCost>(
    graph: &Graph,
    mission: &Mission,
    cost: impl Fn(EdgeId) -> C + Copy,
) -> Option<(C, Vec<NodeId>)> {
    let targets: Vec<NodeId> = mission.targets().collect();
    let adjacency = graph.adjacency();
    let from_start = dijkstra_with_adjacency(&adjacency, mission.start, cost);
    let from_target: Vec<ShortestPaths<C>> = targets
        .iter()
        .map(|&t| dijkstra_with_adjacency(&adjacency, t, cost))
        .collect();
    let (total, order) = held_karp(
        targets.len(),
        |j| from_start.cost[targets[j].index()],
        |i, j| from_target[i].cost[targets[j].index()],
        |j| from_target[j].cost[mission.end.index()],
        from_start.cost[mission.end.index()],
    )?;
    let mut walk = vec![mission.start];
    let mut legs: Vec<(&ShortestPaths<C>, NodeId)> = Vec::new();
    let mut tree = &from_start;
    for &j in &order {
        legs.push((tree, targets[j]));
        tree = &from_target[j];
    }
    legs.push((tree, mission.end));
    for (tree, to) in legs {
        let path = tree.path_to(to)?;
        walk.extend_from_slice(&path[1..]);
    }
    Some((total, walk))
}

/// Solves with the DP engine; `Ok(None)` when some terminal is unreachable.
pub fn solve(graph: &Graph, mission: &Mission, objective: Objective) -> Result<Option<DpAnswer>> {
    let k = mission.targets().count();
    if k > MAX_TARGETS {
        return Err(Error::InvalidSetting(format!(
            "the dp engine handles at most {MAX_TARGETS} mandatory nodes besides the start, got {k}"
        )));
    }
    let started = Instant::now();
    let sums = |walk: &[NodeId]| {
        walk.windows(2).fold((0.0, 0.0), |(d, p), w| {
            let e = graph.find_edge(w[0], w[1]).expect("dp walks follow edges");
            (d + graph.distance(e), p + graph.preference(e))
        })
    };
    let finish = |name: &str, value: f64| {
        let mut r = StageReport::new(name);
        r.status = StageStatus::Optimal;
        r.objective = Some(value);
        r.dual_bound = Some(value);
        r.mip_gap = Some(0.0);
        r.seconds = started.elapsed().as_secs_f64();
        r
    };
    let answer = match objective {
        Objective::Distance | Objective::Lex { .. } => {
            let Some((cost, walk)) = best_walk(graph, mission, |e| {
                Lex(graph.distance(e), graph.preference(e))
            }) else {
                return Ok(None);
            };
            let mut stages = vec![finish("distance", cost.0)];
            if matches!(objective, Objective::Lex { .. }) {
                stages.push(finish("preference", cost.1));
            }
            DpAnswer {
                walk,
                distance: cost.0,
                preference: cost.1,
                stages,
            }
        }
        Objective::Weighted { lambda } => {
            let Some((cost, walk)) = best_walk(graph, mission, |e| {
                graph.distance(e) + lambda * graph.preference(e)
            }) else {
                return Ok(None);
            };
            let (distance, preference) = sums(&walk);
            DpAnswer {
                walk,
                distance,
                preference,
                stages: vec![finish("weighted", cost)],
            }
        }
        Objective::Probe => {
            return Err(Error::InvalidSetting(
                "the dp engine does not solve probe; use --engine milp".into(),
            ))
        }
    };
    Ok(Some(answer))
}
