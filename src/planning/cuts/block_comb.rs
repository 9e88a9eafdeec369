//! Block combs: combs (eq. R4) whose handles are blocks of the fractional support and whose
//! teeth may be large, by the heuristic of Applegate, Bixby, Chvátal and Cook (D. L.
//! Applegate, R. E. Bixby, V. Chvátal and W. J. Cook, *The Traveling Salesman Problem: A
//! Computational Study*, Princeton 2006, its comb heuristics; in Concorde as
//! `CCtsp_block_combs`). This is agvplan's own reading of the method:
//!
//! 1. The support is read at two levels: as it is, and with each path of edges at 1 shrunk
//!    to a node (when that takes away a tenth of the nodes).
//! 2. The *fractional graph* keeps the pairs with `eps < x < 1 - eps`; each of its blocks
//!    ([`crate::algo::blocks`]) of at least 3 nodes is a handle `H`, and so is the union of
//!    two blocks that share a cut node.
//! 3. From each cut node `v` of the fractional graph in `H` a *large tooth* grows greedily
//!    outside `H` (the neighbour with the most value into the tooth first), and keeps the
//!    prefix with the least crossing; teeth do not share nodes.
//! 4. *Teething*: with the comb in the form `x(δ(H)) - 1 + Σ_T (x(δ(T)) - 3) >= 0`, each
//!    candidate tooth costs `x(δ(T)) - 3`: the large teeth and every pair `{a, b}` crossing
//!    `H` (cost `1 - 2 x_ab` under the degree equations) are taken, cheapest first, while
//!    they cost less than nothing and share no node; an even count drops the dearest taken
//!    one or adds the cheapest left, whichever costs less.
//!
//! A comb is kept if the point violates it by more than `1e-6` (measured on the support, so
//! the thresholds only steer the search). Whatever the search does, what it returns is a
//! comb: its teeth are pairwise disjoint, each meets the handle and leaves it, and there is
//! an odd number `k >= 3` of them ([`is_comb`] checks each one), so it is valid for every
//! tour (Grötschel and Padberg 1979) and every open walk of the model (its closing step an
//! edge at 1). Complexity: `O(E)` for the blocks, and for each handle `O(E)` for its teeth
//! and its crossing, `O(n E)` a level.

use super::support::Support;
use super::{Cut, TerminalSet};
use crate::algo::blocks::blocks;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use petgraph::unionfind::UnionFind;
use std::collections::BTreeMap;

/// A comb is kept only when the point violates it by more than this.
const VIOLATION: f64 = 1e-6;
/// Pairs with a value within this of 0 or 1 are not fractional.
const FRACTIONAL: f64 = 1e-6;
/// A cut node in fewer blocks than this pairs each two of them into a handle; one in more,
/// only neighbours in its list (as Concorde's `DOUBLE_HAND_CUTOFF`).
const DOUBLE_HANDLE_CUTOFF: usize = 10;
/// The most nodes (of the level) a large tooth grows to.
const MAX_TOOTH: usize = 64;

/// The support with its terminals grouped: each group's terminals and, between groups, the
/// summed value.
struct Level {
    members: Vec<Vec<usize>>,
    adjacency: Vec<Vec<(usize, f64)>>,
}

impl Level {
    /// The support with the groups `group_of` (dense numbers).
    fn new(support: &Support, group_of: &[usize]) -> Level {
        let groups = group_of.iter().max().map_or(0, |g| g + 1);
        let mut members = vec![Vec::new(); groups];
        for (v, &g) in group_of.iter().enumerate() {
            members[g].push(v);
        }
        let mut summed: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        for (&(a, b), &x) in &support.pairs {
            let (ga, gb) = (group_of[a], group_of[b]);
            if ga != gb {
                *summed.entry((ga.min(gb), ga.max(gb))).or_default() += x;
            }
        }
        let mut adjacency = vec![Vec::new(); groups];
        for (&(a, b), &x) in &summed {
            adjacency[a].push((b, x));
            adjacency[b].push((a, x));
        }
        Level { members, adjacency }
    }

    /// Each path of pairs at 1 as one group; `None` when that leaves more than nine tenths of
    /// the terminals or fewer than 4 groups (nothing new to search, or nothing to search).
    fn one_paths(support: &Support) -> Option<Level> {
        let mut sets = UnionFind::<usize>::new(support.n);
        for (&(a, b), &x) in &support.pairs {
            if x >= 1.0 - FRACTIONAL {
                sets.union(a, b);
            }
        }
        let mut dense = vec![usize::MAX; support.n];
        let mut group_of = vec![0; support.n];
        let mut groups = 0;
        for (v, group) in group_of.iter_mut().enumerate() {
            let r = sets.find_mut(v);
            if dense[r] == usize::MAX {
                dense[r] = groups;
                groups += 1;
            }
            *group = dense[r];
        }
        let useful = groups >= 4 && (groups as f64) < 0.9 * support.n as f64;
        useful.then(|| Level::new(support, &group_of))
    }

    /// The terminals of these groups, sorted.
    fn expand(&self, groups: &[usize]) -> TerminalSet {
        let mut set: TerminalSet = groups
            .iter()
            .flat_map(|&g| self.members[g].iter().copied())
            .collect();
        set.sort_unstable();
        set
    }

    /// The value crossing group `g`.
    fn degree(&self, g: usize) -> f64 {
        self.adjacency[g].iter().map(|&(_, x)| x).sum()
    }
}

/// Block combs violated at `values` by more than `1e-6`, most violated first, deduplicated.
pub fn block_combs(tg: &TerminalGraph, values: &[f64]) -> Vec<Cut> {
    let support = Support::new(tg, values);
    let degree = support.degrees();
    let identity: Vec<usize> = (0..support.n).collect();
    let mut found: Vec<(f64, Cut)> = Vec::new();
    let levels = [
        Some(Level::new(&support, &identity)),
        Level::one_paths(&support),
    ];
    for level in levels.iter().flatten() {
        for (handle, cut_nodes) in handles(level) {
            if let Some(cut) = comb_on(level, (&support, &degree), &handle, &cut_nodes) {
                let shortfall = support.shortfall(&cut);
                if shortfall > VIOLATION && !found.iter().any(|(_, c)| *c == cut) {
                    found.push((shortfall, cut));
                }
            }
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    found.into_iter().map(|(_, c)| c).collect()
}

/// The handles of a level (groups, sorted) with the cut nodes in each that teeth grow from:
/// each block of the fractional graph of at least 3 nodes with its cut nodes, and each union
/// of two blocks at a cut node with theirs but that node.
fn handles(level: &Level) -> Vec<(Vec<usize>, Vec<usize>)> {
    let m = level.members.len();
    let fractional: Vec<(usize, usize)> = (0..m)
        .flat_map(|a| level.adjacency[a].iter().map(move |&(b, x)| (a, b, x)))
        .filter(|&(a, b, x)| a < b && x > FRACTIONAL && x < 1.0 - FRACTIONAL)
        .map(|(a, b, _)| (a, b))
        .collect();
    let found = blocks(m, &fractional);
    let mut is_cut = vec![false; m];
    for &v in &found.cut_nodes {
        is_cut[v] = true;
    }
    let cut_nodes_of = |set: &[usize], except: Option<usize>| -> Vec<usize> {
        set.iter()
            .copied()
            .filter(|&v| is_cut[v] && Some(v) != except)
            .collect()
    };
    let mut out: Vec<(Vec<usize>, Vec<usize>)> = found
        .blocks
        .iter()
        .filter(|b| b.len() >= 3)
        .map(|b| (b.clone(), cut_nodes_of(b, None)))
        .collect();
    let mut blocks_at: Vec<Vec<usize>> = vec![Vec::new(); m];
    for (i, block) in found.blocks.iter().enumerate() {
        for &v in block.iter().filter(|&&v| is_cut[v]) {
            blocks_at[v].push(i);
        }
    }
    for &v in &found.cut_nodes {
        let at = &blocks_at[v];
        let pairs: Vec<(usize, usize)> = if at.len() < DOUBLE_HANDLE_CUTOFF {
            (0..at.len())
                .flat_map(|i| (i + 1..at.len()).map(move |j| (i, j)))
                .collect()
        } else {
            (1..at.len()).map(|j| (j - 1, j)).collect()
        };
        for (i, j) in pairs {
            let mut union = found.blocks[at[i]].clone();
            union.extend(&found.blocks[at[j]]);
            union.sort_unstable();
            union.dedup();
            let cut_nodes = cut_nodes_of(&union, Some(v));
            out.push((union, cut_nodes));
        }
    }
    out
}

/// The best comb the heuristic builds on `handle` (groups of `level`) with large teeth grown
/// from `cut_nodes`, in terminals (`degree`: the support's, [`Support::degrees`]); `None` when it
/// has fewer than 3 teeth or the point meets it.
fn comb_on(
    level: &Level,
    (support, degree): (&Support, &[f64]),
    handle: &[usize],
    cut_nodes: &[usize],
) -> Option<Cut> {
    let n = support.n;
    let mut used = vec![false; level.members.len()];
    for &g in handle {
        used[g] = true;
    }
    let mut large: Vec<TerminalSet> = Vec::new();
    for &v in cut_nodes {
        let tooth = grow_tooth(level, v, &mut used);
        if tooth.len() >= 2 {
            let tooth = level.expand(&tooth);
            if tooth.len() >= 3 {
                large.push(tooth);
            }
        }
    }
    let handle = level.expand(handle);
    let mut inside = vec![false; n];
    for &v in &handle {
        inside[v] = true;
    }
    let teeth = teething(support, degree, &inside, large)?;
    let crossing = support.crossing(&inside);
    let slack = crossing - 1.0 + teeth.iter().map(|(c, _)| c).sum::<f64>();
    if slack >= -VIOLATION {
        return None;
    }
    let mut teeth: Vec<TerminalSet> = teeth.into_iter().map(|(_, t)| t).collect();
    teeth.sort_unstable();
    // The handle's smaller side, for shorter rows (a set and its complement cross alike).
    let handle = if handle.len() * 2 <= n {
        handle
    } else {
        (0..n).filter(|&v| !inside[v]).collect()
    };
    is_comb(n, &handle, &teeth).then(|| Cut::comb(handle, teeth))
}

/// A large tooth grown from `v` through groups not `used`: the group with the most value into
/// the tooth joins first; the prefix (of at least two groups) with the least crossing is kept
/// and its groups marked used. Empty when `v` has no free neighbour.
fn grow_tooth(level: &Level, v: usize, used: &mut [bool]) -> Vec<usize> {
    let mut tooth = vec![v];
    let mut into = vec![0.0; level.members.len()];
    let mut frontier: Vec<usize> = Vec::new();
    let touch = |g: usize, into: &mut Vec<f64>, frontier: &mut Vec<usize>, tooth: &[usize]| {
        for &(w, x) in &level.adjacency[g] {
            if !used[w] && !tooth.contains(&w) {
                if into[w] == 0.0 {
                    frontier.push(w);
                }
                into[w] += x;
            }
        }
    };
    touch(v, &mut into, &mut frontier, &tooth);
    let mut crossing = level.degree(v);
    let mut best: Option<(f64, usize)> = None;
    while tooth.len() < MAX_TOOTH {
        let Some((at, &w)) = frontier
            .iter()
            .enumerate()
            .max_by(|a, b| into[*a.1].total_cmp(&into[*b.1]).then(b.1.cmp(a.1)))
        else {
            break;
        };
        frontier.swap_remove(at);
        crossing += level.degree(w) - 2.0 * into[w];
        tooth.push(w);
        touch(w, &mut into, &mut frontier, &tooth);
        if best.is_none_or(|(c, _)| crossing < c - 1e-9) {
            best = Some((crossing, tooth.len()));
        }
        if crossing <= 2.0 + 1e-9 {
            break; // no proper set crosses less (the point meets eq. R2)
        }
    }
    let Some((_, len)) = best else {
        return Vec::new();
    };
    tooth.truncate(len);
    for &g in &tooth[1..] {
        used[g] = true;
    }
    tooth
}

/// The teeth of the comb on the handle `inside` (each with its cost `x(δ(T)) - 3`): from the
/// large teeth and every pair crossing the handle, as the module says. `None` when fewer than
/// 3 remain.
fn teething(
    support: &Support,
    degree: &[f64],
    inside: &[bool],
    large: Vec<TerminalSet>,
) -> Option<Vec<(f64, TerminalSet)>> {
    let n = support.n;
    let mut in_large = vec![false; n];
    let mut candidates: Vec<(f64, TerminalSet)> = Vec::new();
    for tooth in large {
        let mut member = vec![false; n];
        for &v in &tooth {
            member[v] = true;
            in_large[v] = true;
        }
        candidates.push((support.crossing(&member) - 3.0, tooth));
    }
    for (&(a, b), &x) in &support.pairs {
        if inside[a] != inside[b] && !in_large[a] && !in_large[b] {
            candidates.push((degree[a] + degree[b] - 2.0 * x - 3.0, vec![a, b]));
        }
    }
    candidates.sort_by(|p, q| p.0.total_cmp(&q.0).then_with(|| p.1.cmp(&q.1)));
    let mut taken = vec![false; n];
    let free = |t: &TerminalSet, taken: &[bool]| t.iter().all(|&v| !taken[v]);
    let mut teeth: Vec<(f64, TerminalSet)> = Vec::new();
    let mut left: Vec<(f64, TerminalSet)> = Vec::new();
    for (cost, tooth) in candidates {
        if cost < 0.0 && free(&tooth, &taken) {
            for &v in &tooth {
                taken[v] = true;
            }
            teeth.push((cost, tooth));
        } else {
            left.push((cost, tooth));
        }
    }
    if teeth.len().is_multiple_of(2) {
        let add = left.into_iter().find(|(_, t)| free(t, &taken));
        let drop_cost = teeth.last().map(|(c, _)| -c);
        match (add, drop_cost) {
            (Some(add), Some(drop)) if add.0 < drop => teeth.push(add),
            (Some(add), None) => teeth.push(add),
            (_, Some(_)) => {
                teeth.pop();
            }
            (None, None) => return None,
        }
    }
    (teeth.len() >= 3).then_some(teeth)
}

/// Whether `handle` and `teeth` (sets of the `n` terminals) form a comb: an odd number
/// `k >= 3` of pairwise disjoint teeth, each with a node in the handle and one outside.
pub fn is_comb(n: usize, handle: &[usize], teeth: &[TerminalSet]) -> bool {
    let mut inside = vec![false; n];
    for &v in handle {
        inside[v] = true;
    }
    let mut taken = vec![false; n];
    let k = teeth.len();
    k >= 3
        && !k.is_multiple_of(2)
        && teeth.iter().all(|t| {
            let meets = t.iter().any(|&v| inside[v]) && t.iter().any(|&v| !inside[v]);
            let disjoint = t.iter().all(|&v| !std::mem::replace(&mut taken[v], true));
            meets && disjoint
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::solvers::test_tours::{pair_point, random_tour};

    #[test]
    fn a_comb_with_large_teeth_grows_from_the_cut_nodes_of_its_handle() {
        // Handle: the triangle {0, 1, 2} at 1/2. Each handle node h is a cut node of the
        // fractional graph: a 4-cycle h-a-c-b-h at 1/2 hangs from it, with a-b at 1, and c
        // leaves by an edge at 1 to an outer triangle {12, 13, 14} at 1/2. The comb with the
        // teeth {h, a, b} (crossed twice each) is violated by 1.
        let tg = random_tour(3, 15, true);
        let mut pairs: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        let mut put = |a: usize, b: usize, x: f64| pairs.insert((a.min(b), a.max(b)), x);
        for (a, b) in [(0, 1), (1, 2), (0, 2), (12, 13), (13, 14), (12, 14)] {
            put(a, b, 0.5);
        }
        for h in 0..3 {
            let (a, b, c, o) = (3 + 3 * h, 4 + 3 * h, 5 + 3 * h, 12 + h);
            for (u, v) in [(h, a), (h, b), (a, c), (b, c)] {
                put(u, v, 0.5);
            }
            put(a, b, 1.0);
            put(c, o, 1.0);
        }
        let values = pair_point(&tg, &pairs);
        let support = Support::new(&tg, &values);
        for v in 0..15 {
            let degree: f64 = support
                .pairs
                .iter()
                .filter(|(&(a, b), _)| a == v || b == v)
                .map(|(_, &x)| x)
                .sum();
            assert!((degree - 2.0).abs() < 1e-12, "node {v}: {degree}");
        }
        let found = block_combs(&tg, &values);
        let large = found
            .iter()
            .find(|c| c.sets[0] == vec![0, 1, 2])
            .expect("the comb on the handle {0, 1, 2}");
        assert!((support.shortfall(large) - 1.0).abs() < 1e-9, "{large:?}");
        assert!(large.sets[1..].iter().all(|t| t.len() == 3), "{large:?}");
        assert!(is_comb(15, &large.sets[0], &large.sets[1..]));
    }

    #[test]
    fn is_comb_refuses_what_is_not_a_comb() {
        let handle = [0, 1, 2];
        assert!(is_comb(9, &handle, &[vec![0, 3], vec![1, 4], vec![2, 5]]));
        assert!(!is_comb(9, &handle, &[vec![0, 3], vec![1, 4]]), "even");
        assert!(
            !is_comb(9, &handle, &[vec![0, 3], vec![1, 3], vec![2, 5]]),
            "shared"
        );
        assert!(
            !is_comb(9, &handle, &[vec![0, 1], vec![3, 4], vec![2, 5]]),
            "inside"
        );
    }
}
