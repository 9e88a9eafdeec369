//! Seeded random graphs for tests and benchmarks.

use super::{Edge, Graph, GraphBuilder, NodeId};
use petgraph::unionfind::UnionFind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random geometric graph: `n` points uniform in a square of side `side` metres, joined when
/// closer than the radius that gives about `mean_degree` neighbours; components are then joined
/// by their closest pair so the graph is connected. Preferences are uniform in `[0, 1)` times
/// the length in kilometres. Labels are `0..n`. Deterministic in `seed`.
pub fn random_geometric(n: usize, mean_degree: f64, side: f64, seed: u64) -> Graph {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pts: Vec<[f64; 2]> = (0..n)
        .map(|_| [rng.random::<f64>() * side, rng.random::<f64>() * side])
        .collect();
    let radius = side * (mean_degree / (std::f64::consts::PI * n as f64)).sqrt();
    let dist = |i: usize, j: usize| {
        ((pts[i][0] - pts[j][0]).powi(2) + (pts[i][1] - pts[j][1]).powi(2)).sqrt()
    };
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    // Grid bucketing keeps this near-linear.
    let cells = (side / radius).ceil().max(1.0) as usize;
    let cell_of = |p: [f64; 2]| {
        let c = |x: f64| ((x / radius) as usize).min(cells - 1);
        (c(p[0]), c(p[1]))
    };
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); cells * cells];
    for (i, &p) in pts.iter().enumerate() {
        let (cx, cy) = cell_of(p);
        grid[cy * cells + cx].push(i);
    }
    for (i, &p) in pts.iter().enumerate() {
        let (cx, cy) = cell_of(p);
        for gy in cy.saturating_sub(1)..=(cy + 1).min(cells - 1) {
            for gx in cx.saturating_sub(1)..=(cx + 1).min(cells - 1) {
                for &j in &grid[gy * cells + gx] {
                    if j > i && dist(i, j) <= radius {
                        pairs.push((i, j));
                    }
                }
            }
        }
    }
    pairs.sort_unstable();
    // Join components (union-find), closest pair first.
    let mut sets = UnionFind::<usize>::new(n);
    for &(i, j) in &pairs {
        sets.union(i, j);
    }
    while let Some(other) = (0..n).find(|&v| !sets.equiv(0, v)) {
        let mut best: Option<(f64, usize, usize)> = None;
        for i in 0..n {
            if !sets.equiv(i, other) {
                continue;
            }
            for j in 0..n {
                if sets.equiv(j, other) {
                    continue;
                }
                let d = dist(i, j);
                if best.is_none_or(|b| d < b.0) {
                    best = Some((d, i.min(j), i.max(j)));
                }
            }
        }
        let (_, i, j) = best.expect("another component exists");
        pairs.push((i, j));
        sets.union(i, j);
    }
    let mut b = GraphBuilder::new();
    let ids: Vec<NodeId> = (0..n)
        .map(|i| {
            b.add_node(&i.to_string(), Some([pts[i][0], pts[i][1], 0.0]))
                .expect("labels are unique")
        })
        .collect();
    for (i, j) in pairs {
        let d = dist(i, j).max(1e-3);
        let edge = Edge {
            geometry: Vec::new(),
            distance: d,
            preference: Some(rng.random::<f64>() * d / 1000.0),
            ..Edge::default()
        };
        b.add_edge(ids[i], ids[j], edge)
            .expect("pairs are distinct");
    }
    b.build()
}

/// `k` distinct nodes drawn with the given seed, sorted.
pub fn random_nodes(graph: &Graph, k: usize, seed: u64) -> Vec<NodeId> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut all: Vec<NodeId> = graph.node_ids().collect();
    for i in 0..k.min(all.len()) {
        let j = rng.random_range(i..all.len());
        all.swap(i, j);
    }
    let mut out = all[..k.min(all.len())].to_vec();
    out.sort();
    out
}

/// Seeded integer preferences `0..levels` on every edge, in edge order, drawn from `rng` (the
/// street graph of `agvplan bench scale` and its tests: `levels` 10, a `ChaCha8Rng` seeded 1).
pub fn integer_preferences(graph: &mut Graph, levels: u8, rng: &mut impl Rng) {
    let ids: Vec<_> = graph.edge_ids().collect();
    for e in ids {
        graph.edge_mut(e).preference = Some(f64::from(rng.random_range(0..levels)));
    }
}
