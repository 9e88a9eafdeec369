//! The probe walk of the paper's PCMCO: repeatedly go to the unvisited mandatory node that is
//! cheapest by preference (ties by distance), then to the destination.
//!
//! It is a heuristic: its preference `P0` only bounds the search that follows.
//! Complexity: `|M| + 1` Dijkstra runs, `O(|M| (V + E) log V)`.

use crate::algo::dijkstra::dijkstra_with_adjacency;
use crate::algo::Lex;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::report::{StageReport, StageStatus};
use crate::planning::validation::{validate, Recomputed, Requirements};
use std::time::Instant;

/// The probe walk's node sequence, or `None` if some node cannot be reached.
pub fn probe_walk(graph: &Graph, mission: &Mission) -> Option<Vec<NodeId>> {
    let adjacency = graph.adjacency();
    let cost = |e| Lex(graph.preference(e), graph.distance(e));
    let mut visited = vec![false; graph.node_count()];
    let mut walk = vec![mission.start];
    visited[mission.start.index()] = true;
    let mut here = mission.start;
    let by_cost = |sp: &crate::algo::dijkstra::ShortestPaths<Lex>, a: &NodeId, b: &NodeId| {
        let key = |v: &NodeId| sp.cost[v.index()].map(|c| (c.0, c.1));
        match (key(a), key(b)) {
            (Some(x), Some(y)) => x.partial_cmp(&y).expect("costs are finite").then(a.cmp(b)),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => a.cmp(b),
        }
    };
    loop {
        let sp = dijkstra_with_adjacency(&adjacency, here, cost);
        let next = mission
            .mandatory
            .iter()
            .filter(|m| !visited[m.index()])
            .min_by(|a, b| by_cost(&sp, a, b))
            .copied();
        let target = next.unwrap_or(mission.end);
        let path = sp.path_to(target)?;
        for &v in &path[1..] {
            visited[v.index()] = true;
            walk.push(v);
        }
        here = target;
        if next.is_none() {
            return Some(walk);
        }
    }
}

/// The paper's probe walk (least preference first) as a heuristic stage, with its costs
/// recomputed by the validator.
pub(crate) fn probe_stage(graph: &Graph, mission: &Mission) -> Result<(Recomputed, StageReport)> {
    let started = Instant::now();
    let walk = probe_walk(graph, mission).ok_or_else(|| {
        Error::Internal("the probe walk found no path to a node that is reachable".into())
    })?;
    let probe = validate(graph, mission, &walk, None, &Requirements::default())
        .map_err(Error::Validation)?;
    let mut r = StageReport::new("probe");
    r.status = StageStatus::Heuristic;
    r.objective = Some(probe.preference);
    r.seconds = started.elapsed().as_secs_f64();
    Ok((probe, r))
}
