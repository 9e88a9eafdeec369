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

/// The terminals grouped by Padberg and Rinaldi's first shrinking rule, applied until it
/// merges nothing more: two groups joined by a value of at least 1, neither of them violated
/// itself, become one. First every pair of value 1 (the rule on single terminals); then in
/// passes, each group merged at most once a pass, so that its crossing `x(δ(A))` is the one
/// the pass measured. Each group `A` is spanned by merges of value 1 or more, so
/// `x(E(A)) >= |A| - 1` and, every degree being 2, `x(δ(A)) <= 2`. A violated `S` that
/// separates `A` (outside) from `B` (inside) with `x(A, B) >= 1` gives
/// `x(δ(S ∪ A)) = x(δ(S)) + x(δ(A)) - 2 x(A, S) <= x(δ(S))`; `S ∪ A` is a proper set unless
/// `S` is the complement of `A`, that is unless `A` is violated itself, which the rule
/// excludes. So some violated set keeps the two together. Complexity `O(E log E)` a pass.
fn shrunk(support: &Support) -> UnionFind<usize> {
    let mut groups = UnionFind::<usize>::new(support.n);
    for (&(a, b), &v) in &support.pairs {
        if v >= 1.0 - 1e-9 {
            groups.union(a, b);
        }
    }
    loop {
        let mut between: std::collections::BTreeMap<(usize, usize), f64> = Default::default();
        let mut crossing = vec![0.0; support.n];
        for (&(a, b), &v) in &support.pairs {
            let (ga, gb) = (groups.find_mut(a), groups.find_mut(b));
            if ga != gb {
                *between.entry((ga.min(gb), ga.max(gb))).or_default() += v;
                crossing[ga] += v;
                crossing[gb] += v;
            }
        }
        let mut merged = vec![false; support.n];
        let mut any = false;
        for (&(ga, gb), &v) in &between {
            let unviolated = |g: usize| crossing[g] >= 2.0 - 1e-6;
            if v >= 1.0 - 1e-9 && !merged[ga] && !merged[gb] && unviolated(ga) && unviolated(gb) {
                groups.union(ga, gb);
                merged[ga] = true;
                merged[gb] = true;
                any = true;
            }
        }
        if !any {
            return groups;
        }
    }
}

/// Eq. R2 violated at `values` by more than `1e-6`, on the support graph with the closing step
/// as an edge of value 1. The support is shrunk first (Padberg and Rinaldi 1990, in passes),
/// so that the flows run on the groups. A support that is not connected gives its
/// components without the start, with no flow (crossed 0 times); a connected one, one maximum
/// flow from the start's group to each other group not yet in a found set.
pub fn subtour_cuts(tg: &TerminalGraph, values: &[f64]) -> Vec<Cut> {
    let n = tg.nodes.len();
    let support = Support::new(tg, values);
    let components = support_components(&support);
    if !components.is_empty() {
        return components.into_iter().map(Cut::subtour).collect();
    }
    let mut groups = shrunk(&support);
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
