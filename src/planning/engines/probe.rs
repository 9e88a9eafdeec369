//! The probe of the paper's PCMCO: a first walk whose preference `P0` caps the search that
//! follows (least distance subject to `preference <= P0`, then least preference at that
//! distance). The paper's branch and bound tightens `P^{k+1} <= P^k` from `P^0` while the
//! distance falls, so where it ends depends on its search order; three readings
//! (`formulations/README.md`, "PCMCO"):
//!
//! - [`Probe::Greedy`]: repeatedly go to the unvisited mandatory node cheapest by preference
//!   (ties by distance), then to the destination. `|M| + 1` Dijkstra runs,
//!   `O(|M| (V + E) log V)`. Its `P0` can exceed the distance-optimal walk's preference, and
//!   then PCMCO returns a shortest walk.
//! - [`Probe::Ordered`]: the distance-optimal walk's order of first visits, each leg by the
//!   least-preference path. Each leg is no worse by preference than the shortest walk's leg
//!   between the same terminals, so `P0 <= P(PCO)` and PCMCO is never worse by preference than
//!   PCO. One exact distance solve and `|M| + 1` Dijkstra runs.
//! - [`Probe::Exact`]: the least-preference walk itself (an exact solve); PCMCO then returns the
//!   shortest of the least-preference walks.

use crate::algo::dijkstra::{dijkstra_with_adjacency, ShortestPaths};
use crate::algo::held_karp::{terminal_walk, MAX_TARGETS};
use crate::algo::Lex;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::report::{StageReport, StageStatus};
use crate::planning::settings::Probe;
use crate::planning::validation::{validate, Recomputed, Requirements};
use std::time::Instant;

/// The greedy probe walk's node sequence, or `None` if some node cannot be reached.
pub(crate) fn greedy_walk(graph: &Graph, mission: &Mission) -> Option<Vec<NodeId>> {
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

/// The least-preference walk (ties: least distance) by Held-Karp on lexicographic
/// (preference, distance) costs: exact without a pass limit; `None` when a terminal is
/// unreachable or the mission has more than 20 targets.
pub(crate) fn least_preference_walk(graph: &Graph, mission: &Mission) -> Option<Vec<NodeId>> {
    if mission.targets().count() > MAX_TARGETS {
        return None;
    }
    terminal_walk(graph, mission, |e| {
        Lex(graph.preference(e), graph.distance(e))
    })
    .map(|(_, walk)| walk)
}

/// The ordered probe walk: the targets in the order `reference` (a walk of the mission) first
/// visits them, each leg by the least-preference path (ties by distance); `None` if a leg is
/// unreachable.
pub(crate) fn ordered_walk(
    graph: &Graph,
    mission: &Mission,
    reference: &[NodeId],
) -> Option<Vec<NodeId>> {
    let mut order: Vec<NodeId> = Vec::new();
    for v in reference {
        if mission.targets().any(|t| t == *v) && !order.contains(v) {
            order.push(*v);
        }
    }
    order.push(mission.end);
    let adjacency = graph.adjacency();
    let cost = |e| Lex(graph.preference(e), graph.distance(e));
    let mut walk = vec![mission.start];
    let mut here = mission.start;
    for to in order {
        let sp: ShortestPaths<Lex> = dijkstra_with_adjacency(&adjacency, here, cost);
        walk.extend_from_slice(&sp.path_to(to)?[1..]);
        here = to;
    }
    Some(walk)
}

/// The probe walk of kind `probe` (for [`Probe::Ordered`], `reference` is the distance-optimal
/// walk), validated, as a stage: heuristic for the greedy and ordered probes, exact for the
/// least-preference walk.
pub(crate) fn probe_stage(
    graph: &Graph,
    mission: &Mission,
    probe: Probe,
    reference: Option<&[NodeId]>,
) -> Result<(Recomputed, StageReport)> {
    let started = Instant::now();
    let walk = match probe {
        Probe::Greedy => greedy_walk(graph, mission),
        Probe::Ordered => {
            let reference = reference.ok_or_else(|| {
                Error::Internal("the ordered probe needs the distance-optimal walk".into())
            })?;
            ordered_walk(graph, mission, reference)
        }
        Probe::Exact => least_preference_walk(graph, mission),
    }
    .ok_or_else(|| Error::Internal(format!("the {} probe found no walk", probe.name())))?;
    let costs = validate(graph, mission, &walk, None, &Requirements::default())
        .map_err(Error::Validation)?;
    let mut r = StageReport::new(&format!("probe-{}", probe.name()));
    r.status = if probe == Probe::Exact {
        StageStatus::Optimal
    } else {
        StageStatus::Heuristic
    };
    r.objective = Some(costs.preference);
    if probe == Probe::Exact {
        r.dual_bound = Some(costs.preference);
        r.mip_gap = Some(0.0);
    }
    r.seconds = started.elapsed().as_secs_f64();
    Ok((costs, r))
}
