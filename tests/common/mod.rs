//! Shared helpers of the integration tests: small random graphs and an exhaustive search.
#![allow(dead_code)]

use agvplan::graph::{Edge, Graph, GraphBuilder, NodeId};
use agvplan::mission::Mission;
use proptest::prelude::*;

/// A small connected graph with integer costs (so float sums are exact) and a mission on it.
#[derive(Debug, Clone)]
pub struct Case {
    pub graph: Graph,
    pub mission: Mission,
}

/// Strategy: `n` nodes, a random spanning tree plus extra edges, distances 1..=9,
/// preferences 0..=5, start/end anywhere, up to `max_m` mandatory nodes.
pub fn small_case(max_n: usize, max_m: usize) -> impl Strategy<Value = Case> {
    (3..=max_n)
        .prop_flat_map(move |n| {
            let tree = proptest::collection::vec(any::<u32>(), n - 1);
            let extra = proptest::collection::vec((0..n, 0..n), 0..=n + 2);
            let costs = proptest::collection::vec((1u32..=9, 0u32..=5), 3 * n + 4);
            let ends = (0..n, 0..n);
            let mandatory = proptest::collection::vec(0..n, 0..=max_m.min(n));
            (Just(n), tree, extra, costs, ends, mandatory)
        })
        .prop_map(|(n, tree, extra, costs, (s, d), mandatory)| {
            let mut pairs: Vec<(usize, usize)> = Vec::new();
            for (i, r) in tree.iter().enumerate() {
                let v = i + 1;
                let u = (*r as usize) % v;
                pairs.push((u, v));
            }
            for (u, v) in extra {
                if u != v && !pairs.contains(&(u.min(v), u.max(v))) && !pairs.contains(&(u, v)) {
                    pairs.push((u.min(v), u.max(v)));
                }
            }
            pairs.sort();
            pairs.dedup();
            let mut b = GraphBuilder::new();
            let ids: Vec<NodeId> = (0..n)
                .map(|i| b.add_node(&format!("n{i}"), None).unwrap())
                .collect();
            for (k, (u, v)) in pairs.into_iter().enumerate() {
                let (d, p) = costs[k % costs.len()];
                let edge = Edge {
                    geometry: Vec::new(),
                    distance: f64::from(d),
                    preference: Some(f64::from(p)),
                    ..Edge::default()
                };
                b.add_edge(ids[u], ids[v], edge).unwrap();
            }
            let graph = b.build();
            let mission = Mission::new(
                ids[s],
                ids[d],
                mandatory.into_iter().map(|i| ids[i]).collect(),
            );
            Case { graph, mission }
        })
}

/// Exhaustive search over all walks with integer distance at most `cap`: for each total
/// distance, the least preference of a walk from s to d covering M. Entry `t` is `None` when no
/// such walk has distance exactly `t`. States are (distance so far, node, visited subset of M);
/// every walk is one path through them, so nothing is missed.
pub fn least_preference_by_distance(case: &Case, cap: u32) -> Vec<Option<f64>> {
    let g = &case.graph;
    let m: Vec<NodeId> = case.mission.mandatory.clone();
    let k = m.len();
    let bit = |v: NodeId| m.iter().position(|&x| x == v).map_or(0, |i| 1usize << i);
    let n = g.node_count();
    let full = (1usize << k) - 1;
    let states = n * (full + 1);
    let cap = cap as usize;
    let mut best: Vec<Vec<Option<f64>>> = vec![vec![None; states]; cap + 1];
    let s = case.mission.start;
    best[0][s.index() * (full + 1) + bit(s)] = Some(0.0);
    let adjacency = g.adjacency();
    for t in 0..=cap {
        for st in 0..states {
            let Some(p) = best[t][st] else { continue };
            let (v, mask) = (st / (full + 1), st % (full + 1));
            for &(w, e) in &adjacency[v] {
                let nt = t + g.distance(e) as usize;
                if nt > cap {
                    continue;
                }
                let ns = w.index() * (full + 1) + (mask | bit(w));
                let np = p + g.preference(e);
                if best[nt][ns].is_none_or(|old| np < old) {
                    best[nt][ns] = Some(np);
                }
            }
        }
    }
    let end = case.mission.end.index() * (full + 1) + full;
    (0..=cap).map(|t| best[t][end]).collect()
}

/// 500 cases, or more when `PROPTEST_CASES` asks for more (for stress runs).
pub fn at_least_500_cases() -> ProptestConfig {
    let mut config = ProptestConfig::default();
    config.cases = config.cases.max(500);
    config
}
