//! Global minimum cut of an undirected network by Stoer and Wagner's algorithm: `n - 1`
//! phases, each a maximum adjacency ordering of the nodes left whose last node `t` gives a
//! cut (`t`'s nodes against the rest) that is a minimum cut between `t` and the node before
//! it; the two are then merged. The least of the phases' cuts is a global minimum cut.
//!
//! Complexity `O(V (V + E) log V)` with a binary heap. Reference: M. Stoer and F. Wagner, "A
//! simple min-cut algorithm", J. ACM 44 (1997).

use super::indexed_heap::IndexedHeap;

/// A cut of the network: its capacity and the nodes on one side.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalCut {
    /// The capacity of the edges crossing it.
    pub value: f64,
    /// Whether each node is on the side the phase ended with.
    pub side: Vec<bool>,
    /// Each node's representative after the merges of the phases before this cut's: nodes
    /// with the same one are separated by no cut below `enough` (each of those phases' cuts
    /// was at least `enough`, so by induction each merge joined two nodes that every cut
    /// below it keeps together).
    pub merged: Vec<usize>,
}

/// A global minimum cut of the undirected network on `n` nodes with these edges
/// `(u, v, capacity)` (capacities non-negative; parallel edges add up; a network that is not
/// connected has a cut of capacity 0), or, as soon as a phase finds one of capacity below
/// `enough`, that cut (`f64::NEG_INFINITY`: the minimum). `None` when `n < 2`. Ties are broken
/// by the smaller node, so the answer is deterministic.
pub fn global_min_cut(n: usize, edges: &[(usize, usize, f64)], enough: f64) -> Option<GlobalCut> {
    if n < 2 {
        return None;
    }
    // Adjacency by the original nodes; `owner` maps each to the merged node holding it.
    let mut adjacency: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for &(u, v, c) in edges {
        if u != v && c > 0.0 {
            adjacency[u].push((v, c));
            adjacency[v].push((u, c));
        }
    }
    let mut owner: Vec<usize> = (0..n).collect();
    let mut members: Vec<Vec<usize>> = (0..n).map(|v| vec![v]).collect();
    let mut alive: Vec<usize> = (0..n).collect();
    let mut best: Option<(f64, Vec<usize>, Vec<usize>)> = None;
    while alive.len() > 1 {
        let (s, t, cut) = phase(&alive, &adjacency, &owner);
        if best.as_ref().is_none_or(|(value, _, _)| cut < *value) {
            best = Some((cut, members[t].clone(), owner.clone()));
        }
        if cut < enough {
            break;
        }
        // Merge t into s.
        let moved = std::mem::take(&mut members[t]);
        for &v in &moved {
            owner[v] = s;
        }
        members[s].extend(moved);
        let t_edges = std::mem::take(&mut adjacency[t]);
        adjacency[s].extend(t_edges);
        alive.retain(|&a| a != t);
    }
    let (value, best_members, merged) = best?;
    let mut side = vec![false; n];
    for v in best_members {
        side[v] = true;
    }
    Some(GlobalCut {
        value,
        side,
        merged,
    })
}

/// One phase on the merged nodes `alive` (each the owner of its members, whose edges are
/// kept at the owner): the last two nodes of a maximum adjacency ordering and the capacity
/// joining the last to all the others.
fn phase(alive: &[usize], adjacency: &[Vec<(usize, f64)>], owner: &[usize]) -> (usize, usize, f64) {
    let n = adjacency.len();
    // Keys are minus the capacity to the nodes taken so far (the heap pops the least).
    let mut heap = IndexedHeap::new(n);
    let mut weight = vec![0.0; n];
    let mut taken = vec![false; n];
    for &a in alive {
        heap.push_or_decrease(a as u32, (-0.0, 0.0));
    }
    let (mut previous, mut last, mut last_weight) = (usize::MAX, usize::MAX, 0.0);
    while let Some((a, _)) = heap.pop() {
        let a = a as usize;
        taken[a] = true;
        (previous, last, last_weight) = (last, a, weight[a]);
        for &(v, c) in &adjacency[a] {
            let w = owner[v];
            if w != a && !taken[w] {
                weight[w] += c;
                heap.push_or_decrease(w as u32, (-weight[w], 0.0));
            }
        }
    }
    (previous, last, last_weight)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::gomory_hu::tests::cut_value;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_minimum_is_every_proper_subset_s_least_cut() {
        let mut merged_pairs = 0;
        for seed in 0..60 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(2..11);
            let mut edges = Vec::new();
            for u in 0..n {
                for v in u + 1..n {
                    if rng.random_bool(0.4) {
                        edges.push((u, v, f64::from(rng.random_range(0..6u8)) / 2.0));
                    }
                }
            }
            let least = (1..(1u32 << n) - 1)
                .map(|mask| {
                    let side: Vec<bool> = (0..n).map(|v| mask >> v & 1 == 1).collect();
                    cut_value(&edges, &side)
                })
                .fold(f64::INFINITY, f64::min);
            let cut = global_min_cut(n, &edges, f64::NEG_INFINITY).expect("two nodes or more");
            assert_eq!(cut.value, least, "seed {seed}");
            assert_eq!(cut_value(&edges, &cut.side), least, "seed {seed}");
            let members = cut.side.iter().filter(|&&s| s).count();
            assert!(members > 0 && members < n, "seed {seed}: a proper subset");
            // Stopping early gives a cut below the threshold, of the capacity it says, and
            // no cut below it separates two nodes merged before.
            let enough = least + 0.25;
            let early = global_min_cut(n, &edges, enough).expect("two nodes or more");
            assert!(early.value < enough, "seed {seed}");
            assert_eq!(cut_value(&edges, &early.side), early.value, "seed {seed}");
            for mask in 1..(1u32 << n) - 1 {
                let side: Vec<bool> = (0..n).map(|v| mask >> v & 1 == 1).collect();
                if cut_value(&edges, &side) < enough {
                    for (u, v) in (0..n).flat_map(|u| (0..n).map(move |v| (u, v))) {
                        let together = early.merged[u] == early.merged[v];
                        assert!(!together || side[u] == side[v], "seed {seed}: {u}, {v}");
                    }
                }
            }
            merged_pairs += (0..n).filter(|&v| early.merged[v] != v).count();
        }
        assert!(merged_pairs > 0, "some merges before an early stop");
    }

    #[test]
    fn fewer_than_two_nodes_have_no_cut() {
        assert_eq!(global_min_cut(1, &[], 0.0), None);
        assert_eq!(global_min_cut(0, &[], 0.0), None);
    }
}
