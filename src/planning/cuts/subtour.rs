//! Subtour elimination (eq. R2; Dantzig, Fulkerson and Johnson 1954), separated exactly at a
//! fractional point by minimum cuts, and at an integral point by its components.
//!
//! Complexity: one maximum flow (Dinic, `O(V^2 E)` on the support) per group of terminals not
//! yet in a found set.

use super::support::Support;
use super::{Cut, TerminalSet};
use crate::algo::max_flow::FlowNetwork;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use petgraph::unionfind::UnionFind;

/// Components of an integer solution that do not hold the start (its subtours), as cuts.
/// Empty when the solution is one tour.
pub fn component_cuts(tg: &TerminalGraph, values: &[f64]) -> Vec<Cut> {
    let n = tg.nodes.len();
    let mut sets = UnionFind::<usize>::new(n);
    for (p, &v) in tg.pieces.iter().zip(values) {
        if v > 0.5 {
            sets.union(p.a, p.b);
        }
    }
    if !tg.is_closed() {
        sets.union(0, tg.end);
    }
    let root = sets.find_mut(0);
    let mut groups: Vec<(usize, TerminalSet)> = Vec::new();
    for v in 1..n {
        let r = sets.find_mut(v);
        if r == root {
            continue;
        }
        match groups.iter_mut().find(|(g, _)| *g == r) {
            Some((_, set)) => set.push(v),
            None => groups.push((r, vec![v])),
        }
    }
    groups.into_iter().map(|(_, s)| Cut::subtour(s)).collect()
}

/// The components of the support that do not hold the start; empty when it is connected.
fn support_components(support: &Support) -> Vec<TerminalSet> {
    let mut sets = UnionFind::<usize>::new(support.n);
    for &(a, b) in support.pairs.keys() {
        sets.union(a, b);
    }
    let root = sets.find_mut(0);
    let mut groups: std::collections::BTreeMap<usize, TerminalSet> = Default::default();
    for v in 1..support.n {
        let r = sets.find_mut(v);
        if r != root {
            groups.entry(r).or_default().push(v);
        }
    }
    groups.into_values().collect()
}

/// Eq. R2 violated at `values` by more than `1e-6`, on the support graph with the closing step
/// as an edge of value 1. Pairs whose pieces sum to 1 are shrunk first (Padberg and Rinaldi
/// 1990): with every degree 2, if `S` is violated and separates `u` from `v` with
/// `x_uv >= 1`, then `x(δ(S ∪ {v})) = x(δ(S)) + 2 - 2 x(v, S) <= x(δ(S))`, so some violated
/// set (or its complement) keeps them together. A support that is not connected gives its
/// components without the start, with no flow (crossed 0 times); a connected one, one maximum
/// flow from the start's group to each other group not yet in a found set.
pub fn subtour_cuts(tg: &TerminalGraph, values: &[f64]) -> Vec<Cut> {
    let n = tg.nodes.len();
    let support = Support::new(tg, values);
    let components = support_components(&support);
    if !components.is_empty() {
        return components.into_iter().map(Cut::subtour).collect();
    }
    let mut groups = UnionFind::<usize>::new(n);
    for (&(a, b), &v) in &support.pairs {
        if v >= 1.0 - 1e-9 {
            groups.union(a, b);
        }
    }
    // Dense group numbers, the start's group first.
    let mut index = vec![usize::MAX; n];
    let mut members: Vec<Vec<usize>> = Vec::new();
    for v in 0..n {
        let r = groups.find_mut(v);
        if index[r] == usize::MAX {
            index[r] = members.len();
            members.push(Vec::new());
        }
        members[index[r]].push(v);
    }
    let group = |v: usize, g: &mut UnionFind<usize>| index[g.find_mut(v)];
    let mut net = FlowNetwork::new(members.len());
    for (&(a, b), &v) in &support.pairs {
        let (ga, gb) = (group(a, &mut groups), group(b, &mut groups));
        if ga != gb {
            net.add_arc(ga, gb, v);
            net.add_arc(gb, ga, v);
        }
    }
    let mut found: Vec<TerminalSet> = Vec::new();
    let mut covered = vec![false; members.len()];
    for g in 1..members.len() {
        if covered[g] {
            continue;
        }
        let (flow, source_side) = net.max_flow(0, g, 2.0);
        if let Some(source_side) = source_side.filter(|_| flow < 2.0 - 1e-6) {
            let mut set: TerminalSet = (1..members.len())
                .filter(|&h| !source_side[h])
                .flat_map(|h| members[h].iter().copied())
                .collect();
            set.sort_unstable();
            for h in (1..members.len()).filter(|&h| !source_side[h]) {
                covered[h] = true;
            }
            if !found.contains(&set) {
                found.push(set);
            }
        }
    }
    found.into_iter().map(Cut::subtour).collect()
}
