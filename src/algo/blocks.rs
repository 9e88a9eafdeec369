//! Blocks (maximal 2-connected subgraphs, bridges included) and cut nodes of an undirected
//! multigraph, by Hopcroft and Tarjan's depth-first search with a stack of edges, iterative
//! (no recursion, so deep graphs do not overflow the stack).
//!
//! Complexity `O(V + E)`. Reference: J. Hopcroft and R. E. Tarjan, "Algorithm 447: efficient
//! algorithms for graph manipulation", Comm. ACM 16 (1973).

/// The blocks of a graph: each block's nodes (sorted), and the cut nodes (the nodes of two
/// blocks or more, sorted).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Blocks {
    /// Each block's nodes, sorted, in the order the search closed them.
    pub blocks: Vec<Vec<usize>>,
    /// Nodes whose removal disconnects their component, sorted.
    pub cut_nodes: Vec<usize>,
}

/// One node on the search's path: the node, the edge it was entered by, its next adjacency.
struct Frame {
    node: usize,
    entered_by: usize,
    next: usize,
}

/// The blocks and cut nodes of the graph on `n` nodes with these edges (parallel edges and
/// loops allowed; a loop belongs to no block). Isolated nodes are in no block.
pub fn blocks(n: usize, edges: &[(usize, usize)]) -> Blocks {
    let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (e, &(u, v)) in edges.iter().enumerate() {
        if u != v {
            adjacency[u].push((v, e));
            adjacency[v].push((u, e));
        }
    }
    let unseen = usize::MAX;
    let (mut order, mut low) = (vec![unseen; n], vec![0usize; n]);
    let mut clock = 0;
    let mut edge_stack: Vec<usize> = Vec::new();
    let mut found: Vec<Vec<usize>> = Vec::new();
    let mut stamp = vec![usize::MAX; n];
    for root in 0..n {
        if order[root] != unseen || adjacency[root].is_empty() {
            continue;
        }
        order[root] = clock;
        low[root] = clock;
        clock += 1;
        let mut path = vec![Frame {
            node: root,
            entered_by: usize::MAX,
            next: 0,
        }];
        while let Some(frame) = path.last_mut() {
            let v = frame.node;
            if let Some(&(w, e)) = adjacency[v].get(frame.next) {
                frame.next += 1;
                if e == frame.entered_by {
                    continue;
                }
                if order[w] == unseen {
                    edge_stack.push(e);
                    order[w] = clock;
                    low[w] = clock;
                    clock += 1;
                    path.push(Frame {
                        node: w,
                        entered_by: e,
                        next: 0,
                    });
                } else if order[w] < order[v] {
                    edge_stack.push(e);
                    low[v] = low[v].min(order[w]);
                }
                continue;
            }
            let entered_by = frame.entered_by;
            path.pop();
            let Some(parent) = path.last() else { break };
            let u = parent.node;
            low[u] = low[u].min(low[v]);
            if low[v] >= order[u] {
                // `u` separates `v`'s subtree: the edges above the tree edge u-v are a block.
                let mut block = Vec::new();
                let id = found.len();
                while let Some(e) = edge_stack.pop() {
                    for x in [edges[e].0, edges[e].1] {
                        if stamp[x] != id {
                            stamp[x] = id;
                            block.push(x);
                        }
                    }
                    if e == entered_by {
                        break;
                    }
                }
                block.sort_unstable();
                found.push(block);
            }
        }
    }
    let mut count = vec![0usize; n];
    for block in &found {
        for &v in block {
            count[v] += 1;
        }
    }
    Blocks {
        cut_nodes: (0..n).filter(|&v| count[v] >= 2).collect(),
        blocks: found,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Whether edges `e` and `f` are in one block, by brute force: no node whose removal puts
    /// them (their ends other than it) in different components.
    fn same_block(n: usize, edges: &[(usize, usize)], e: usize, f: usize) -> bool {
        (0..n).all(|cut| {
            let mut sets = petgraph::unionfind::UnionFind::<usize>::new(n);
            for &(u, v) in edges {
                if u != cut && v != cut {
                    sets.union(u, v);
                }
            }
            let side = |(u, v): (usize, usize)| if u == cut { v } else { u };
            let (a, b) = (side(edges[e]), side(edges[f]));
            a == cut || b == cut || sets.equiv(a, b)
        })
    }

    #[test]
    fn blocks_match_brute_force_on_random_multigraphs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut seen_cut_nodes = 0;
        for _ in 0..300 {
            let n = rng.random_range(2..10);
            let m = rng.random_range(1..14);
            let edges: Vec<(usize, usize)> = (0..m)
                .map(|_| (rng.random_range(0..n), rng.random_range(0..n)))
                .filter(|(u, v)| u != v)
                .collect();
            let found = blocks(n, &edges);
            // Each edge in exactly one block holding both its ends; two edges share a block
            // exactly when brute force says so.
            let block_of: Vec<usize> = edges
                .iter()
                .map(|&(u, v)| {
                    let holding: Vec<usize> = (0..found.blocks.len())
                        .filter(|&b| found.blocks[b].contains(&u) && found.blocks[b].contains(&v))
                        .collect();
                    assert_eq!(holding.len(), 1, "{edges:?} {found:?}");
                    holding[0]
                })
                .collect();
            for e in 0..edges.len() {
                for f in 0..edges.len() {
                    assert_eq!(
                        block_of[e] == block_of[f],
                        same_block(n, &edges, e, f),
                        "{edges:?}: edges {e} and {f} in {found:?}"
                    );
                }
            }
            // Cut nodes are petgraph's articulation points.
            let mut graph = petgraph::graph::UnGraph::<(), ()>::new_undirected();
            let ids: Vec<_> = (0..n).map(|_| graph.add_node(())).collect();
            for &(u, v) in &edges {
                graph.add_edge(ids[u], ids[v], ());
            }
            let mut expected: Vec<usize> =
                petgraph::algo::articulation_points::articulation_points(&graph)
                    .into_iter()
                    .map(|i| i.index())
                    .collect();
            expected.sort_unstable();
            assert_eq!(found.cut_nodes, expected, "{edges:?}");
            seen_cut_nodes += expected.len();
        }
        assert!(seen_cut_nodes > 50, "{seen_cut_nodes}");
    }

    #[test]
    fn two_triangles_on_a_node_are_two_blocks() {
        let edges = [(0, 1), (1, 2), (2, 0), (2, 3), (3, 4), (4, 2), (4, 5)];
        let found = blocks(7, &edges);
        assert_eq!(found.blocks, vec![vec![4, 5], vec![2, 3, 4], vec![0, 1, 2]]);
        assert_eq!(found.cut_nodes, vec![2, 4]);
    }
}
