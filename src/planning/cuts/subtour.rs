//! Subtour elimination (eq. R2; Dantzig, Fulkerson and Johnson 1954), separated exactly at a
//! fractional point by minimum cuts, and at an integral point by its components.
//!
//! Complexity: a global minimum cut (Stoer-Wagner, `O(V (V + E) log V)` on the groups of the
//! shrunk support); when it is below 2, one maximum flow (Dinic, `O(V^2 E)`) per group not
//! yet in a found set, on the groups its phases merged.

use super::support::Support;
use super::{Cut, TerminalSet};
use crate::algo::max_flow::FlowNetwork;
use crate::algo::stoer_wagner::global_min_cut;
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

/// Eq. R2 violated at `values` by more than this.
const VIOLATED: f64 = 2.0 - 1e-6;

/// Edges `(a, b, value)` between groups of terminals.
type GroupEdges = Vec<(usize, usize, f64)>;

/// Eq. R2 violated at `values` by more than `1e-6`, on the support graph with the closing step
/// as an edge of value 1. The support is shrunk first (Padberg and Rinaldi 1990, in passes),
/// so that the flows run on the groups. A support that is not connected gives its
/// components without the start, with no flow (crossed 0 times). On a connected one, a
/// global minimum cut ([`global_min_cut`], stopped at its first violated phase) says whether
/// any set is violated, and its phases before that merge groups no violated set separates;
/// then one maximum flow from the start's group to each other group not yet in a found set.
/// The merges leave every minimum cut below 2 as it was, so the sets are those the flows
/// find on the groups unmerged.
pub fn subtour_cuts(tg: &TerminalGraph, values: &[f64]) -> Vec<Cut> {
    let n = tg.nodes.len();
    let support = Support::new(tg, values);
    let components = support_components(&support);
    if !components.is_empty() {
        return components.into_iter().map(Cut::subtour).collect();
    }
    let mut groups = shrunk(&support);
    let terminals: Vec<Vec<usize>> = (0..n).map(|v| vec![v]).collect();
    let pairs: GroupEdges = support
        .pairs
        .iter()
        .map(|(&(a, b), &v)| (a, b, v))
        .collect();
    let labels: Vec<usize> = (0..n).map(|v| groups.find_mut(v)).collect();
    let (members, between) = regroup(&terminals, &pairs, &labels);
    // Most points violate no subtour: the global minimum cut tells, where the flows would
    // each run to their limit (on pr1002, 60 % of the calls, 100 ms each).
    let Some(least) = global_min_cut(members.len(), &between, VIOLATED) else {
        return Vec::new();
    };
    if least.value >= VIOLATED {
        return Vec::new();
    }
    let (members, between) = regroup(&members, &between, &least.merged);
    minimum_cut_sets(&members, &between)
        .into_iter()
        .map(Cut::subtour)
        .collect()
}

/// The groups of `members` (each a list of terminals) that have the same `label` joined, in
/// the order of their first group, and the edges `between` them that join two of the new
/// groups, renumbered.
fn regroup(
    members: &[Vec<usize>],
    between: &[(usize, usize, f64)],
    label: &[usize],
) -> (Vec<Vec<usize>>, GroupEdges) {
    let mut index = vec![usize::MAX; members.len()];
    let mut joined: Vec<Vec<usize>> = Vec::new();
    let mut of = vec![0; members.len()];
    for (g, m) in members.iter().enumerate() {
        let r = label[g];
        if index[r] == usize::MAX {
            index[r] = joined.len();
            joined.push(Vec::new());
        }
        of[g] = index[r];
        joined[index[r]].extend(m);
    }
    let edges = between
        .iter()
        .map(|&(a, b, v)| (of[a], of[b], v))
        .filter(|&(a, b, _)| a != b)
        .collect();
    (joined, edges)
}

/// The sets of terminals violating eq. R2 found by one maximum flow from group 0 (the
/// start's) to each group not yet in a found set: the sink side of its minimum cut with the
/// least source side, when the flow is below 2.
fn minimum_cut_sets(members: &[Vec<usize>], between: &[(usize, usize, f64)]) -> Vec<TerminalSet> {
    let mut net = FlowNetwork::new(members.len());
    for &(ga, gb, v) in between {
        net.add_arc(ga, gb, v);
        net.add_arc(gb, ga, v);
    }
    let mut found: Vec<TerminalSet> = Vec::new();
    let mut covered = vec![false; members.len()];
    for g in 1..members.len() {
        if covered[g] {
            continue;
        }
        let (flow, source_side) = net.max_flow(0, g, 2.0);
        if let Some(source_side) = source_side.filter(|_| flow < VIOLATED) {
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
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The groups a global minimum cut's phases merged before its first violated one give
    /// the same sets, in the same order, as the flows on the groups unmerged.
    #[test]
    fn flows_on_the_merged_groups_find_the_same_sets() {
        let (mut compared, mut merged) = (0, 0);
        for seed in 0..300 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(4..14);
            let mut edges: GroupEdges = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if rng.random_bool(0.35) {
                        edges.push((a, b, f64::from(rng.random_range(1..8u8)) / 4.0));
                    }
                }
            }
            let members: Vec<Vec<usize>> = (0..n).map(|v| vec![v]).collect();
            let Some(least) = global_min_cut(n, &edges, VIOLATED) else {
                continue;
            };
            if least.value >= VIOLATED {
                continue;
            }
            let (joined, between) = regroup(&members, &edges, &least.merged);
            assert_eq!(
                minimum_cut_sets(&joined, &between),
                minimum_cut_sets(&members, &edges),
                "seed {seed}"
            );
            compared += 1;
            merged += n - joined.len();
        }
        assert!(
            compared > 50 && merged > 20,
            "{compared} compared, {merged} merged"
        );
    }
}
