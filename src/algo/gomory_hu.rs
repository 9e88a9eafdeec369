//! Gomory-Hu cut tree of an undirected network, by Gusfield's method: maximum flows on the
//! network itself, no contraction, one component of its positive-capacity edges at a time
//! (nodes of different components are separated by a cut of capacity 0: the components'
//! trees hang from node 0's by edges of weight 0).
//!
//! In the tree, the least capacity of a minimum `u`-`v` cut is the least weight on the tree
//! path from `u` to `v`, and removing the tree edge `(i, parent(i))` leaves the two sides of a
//! minimum `i`-`parent(i)` cut (its *fundamental cut*). Complexity: a maximum flow
//! ([`crate::algo::max_flow`], Dinic) per node, each on its component only.
//!
//! References: R. E. Gomory and T. C. Hu, "Multi-terminal network flows", J. SIAM 9 (1961);
//! D. Gusfield, "Very simple methods for all pairs network flow analysis", SIAM J. Computing
//! 19 (1990).

use super::max_flow::FlowNetwork;

/// A Gomory-Hu cut tree rooted at node 0.
#[derive(Debug, Clone, PartialEq)]
pub struct CutTree {
    /// Each node's parent (`parent[0] == 0`).
    pub parent: Vec<usize>,
    /// The capacity of the minimum cut between each node and its parent (`weight[0]` unused).
    pub weight: Vec<f64>,
}

/// The cut tree of the undirected network on `n` nodes with these edges `(u, v, capacity)`
/// (capacities non-negative; parallel edges add up).
pub fn gomory_hu(n: usize, edges: &[(usize, usize, f64)]) -> CutTree {
    let mut sets = petgraph::unionfind::UnionFind::<usize>::new(n);
    for &(u, v, c) in edges {
        if c > 0.0 {
            sets.union(u, v);
        }
    }
    // Each component's nodes in increasing order (node 0's component first of its own).
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for v in 0..n {
        members.entry(sets.find_mut(v)).or_default().push(v);
    }
    let mut local = vec![0usize; n];
    for nodes in members.values() {
        for (k, &v) in nodes.iter().enumerate() {
            local[v] = k;
        }
    }
    let mut component_edges: std::collections::BTreeMap<usize, Vec<(usize, usize, f64)>> =
        Default::default();
    for &(u, v, c) in edges {
        if c > 0.0 {
            component_edges
                .entry(sets.find_mut(u))
                .or_default()
                .push((local[u], local[v], c));
        }
    }
    let mut parent = vec![0usize; n];
    let mut weight = vec![0.0; n];
    for (root, nodes) in &members {
        let tree = gusfield(
            nodes.len(),
            component_edges.get(root).map_or(&[][..], |e| e),
        );
        for (k, &v) in nodes.iter().enumerate().skip(1) {
            parent[v] = nodes[tree.parent[k]];
            weight[v] = tree.weight[k];
        }
        // The component's first node hangs from node 0 by a cut of capacity 0.
        if nodes[0] != 0 {
            parent[nodes[0]] = 0;
            weight[nodes[0]] = 0.0;
        }
    }
    CutTree { parent, weight }
}

/// Gusfield's method on a connected network of `n` nodes.
fn gusfield(n: usize, edges: &[(usize, usize, f64)]) -> CutTree {
    let mut net = FlowNetwork::new(n);
    for &(u, v, c) in edges {
        net.add_arc(u, v, c);
        net.add_arc(v, u, c);
    }
    let mut parent = vec![0usize; n];
    let mut weight = vec![0.0; n];
    for s in 1..n {
        let t = parent[s];
        let (flow, side) = net.max_flow(s, t, f64::INFINITY);
        let side = side.expect("an unlimited flow leaves a minimum cut");
        weight[s] = flow;
        for i in 0..n {
            if i != s && side[i] && parent[i] == t {
                parent[i] = s;
            }
        }
        if side[parent[t]] {
            parent[s] = parent[t];
            parent[t] = s;
            weight[s] = weight[t];
            weight[t] = flow;
        }
    }
    CutTree { parent, weight }
}

impl CutTree {
    /// The fundamental cut of each tree edge: for every node `i > 0` with its tree edge's
    /// weight, the nodes of `i`'s subtree (on `i`'s side of a minimum `i`-`parent(i)` cut).
    pub fn fundamental_cuts(&self) -> Vec<(f64, Vec<bool>)> {
        let n = self.parent.len();
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        for i in 1..n {
            children[self.parent[i]].push(i);
        }
        (1..n)
            .map(|i| {
                let mut side = vec![false; n];
                let mut stack = vec![i];
                while let Some(v) = stack.pop() {
                    side[v] = true;
                    stack.extend(children[v].iter().copied());
                }
                (self.weight[i], side)
            })
            .collect()
    }

    /// The capacity of a minimum `u`-`v` cut: the least weight on their tree path.
    pub fn min_cut(&self, u: usize, v: usize) -> f64 {
        let path_to_root = |mut x: usize| {
            let mut path = vec![x];
            while x != 0 {
                x = self.parent[x];
                path.push(x);
            }
            path
        };
        let (pu, pv) = (path_to_root(u), path_to_root(v));
        let common = pu.iter().find(|x| pv.contains(x)).copied().unwrap_or(0);
        let mut least = f64::INFINITY;
        for path in [&pu, &pv] {
            for &x in path.iter().take_while(|&&x| x != common) {
                least = least.min(self.weight[x]);
            }
        }
        least
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The capacity of the `edges` crossing `side` (the networks' tests share it).
    pub(in crate::algo) fn cut_value(edges: &[(usize, usize, f64)], side: &[bool]) -> f64 {
        edges
            .iter()
            .filter(|e| side[e.0] != side[e.1])
            .map(|e| e.2)
            .sum()
    }

    #[test]
    fn every_pair_s_minimum_cut_is_read_off_the_tree_and_every_tree_edge_is_a_cut() {
        for seed in 0..40 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(2..12);
            let mut edges = Vec::new();
            for u in 0..n {
                for v in u + 1..n {
                    if rng.random_bool(0.4) {
                        edges.push((u, v, f64::from(rng.random_range(0..6u8))));
                    }
                }
            }
            let tree = gomory_hu(n, &edges);
            let mut net = FlowNetwork::new(n);
            for &(u, v, c) in &edges {
                net.add_arc(u, v, c);
                net.add_arc(v, u, c);
            }
            for u in 0..n {
                for v in u + 1..n {
                    let (flow, _) = net.max_flow(u, v, f64::INFINITY);
                    assert!(
                        (tree.min_cut(u, v) - flow).abs() < 1e-9,
                        "seed {seed}: {u}-{v}"
                    );
                }
            }
            for (i, (w, side)) in (1..n).zip(tree.fundamental_cuts()) {
                assert!(side[i] && !side[tree.parent[i]], "seed {seed}: edge of {i}");
                assert!(
                    (cut_value(&edges, &side) - w).abs() < 1e-9,
                    "seed {seed}: edge of {i}"
                );
            }
        }
    }
}
