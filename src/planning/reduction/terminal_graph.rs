//! The terminal multigraph: terminals as nodes, one edge per piece between two terminals
//! (each with both costs and its node sequence in the graph), and the expansion of a tour on it
//! back into a walk.
//!
//! Edges are undirected because the graph is: a piece read backwards is a piece between the
//! same terminals with the same costs. See [`super::pieces`] for why pieces between
//! terminals are all an exact engine needs.

use super::pieces::ParetoTrees;
use crate::algo::dijkstra::{costed_adjacency, dijkstra_costed};
use crate::algo::PathCost;
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::graph::{EdgeId, Graph, NodeId};
use crate::mission::Mission;
use std::time::Instant;

/// A walk between two terminals.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Terminal indices, `a < b`.
    pub a: usize,
    pub b: usize,
    pub distance: f64,
    pub preference: f64,
    /// Nodes from terminal `a` to terminal `b`.
    pub path: Vec<NodeId>,
}

/// Terminals and the pieces between them.
#[derive(Debug, Clone, PartialEq)]
pub struct TerminalGraph {
    /// Index 0 is the start, then the targets in `mission.targets()` order, then the end
    /// unless it is already among them.
    pub nodes: Vec<NodeId>,
    /// Index of the end (0 for a closed walk).
    pub end: usize,
    pub pieces: Vec<Piece>,
    /// Time spent building it.
    pub seconds: f64,
}

/// The terminals of a mission, in [`TerminalGraph::nodes`] order, and the end's index.
fn terminals(mission: &Mission) -> (Vec<NodeId>, usize) {
    let mut nodes = vec![mission.start];
    nodes.extend(mission.targets());
    let end = match nodes.iter().position(|&v| v == mission.end) {
        Some(i) => i,
        None => {
            nodes.push(mission.end);
            nodes.len() - 1
        }
    };
    (nodes, end)
}

impl TerminalGraph {
    /// Every Pareto piece of `trees` between terminal pairs.
    pub fn pareto(trees: &ParetoTrees, mission: &Mission) -> TerminalGraph {
        let started = Instant::now();
        let (nodes, end) = terminals(mission);
        // Terminal i < end-only index has a search: the start's for 0, target i-1's otherwise.
        let tree_of = |i: usize| if i == 0 { trees.start_tree() } else { i - 1 };
        let mut pieces = Vec::new();
        for a in 0..nodes.len() {
            if a > trees.targets.len() {
                break; // the separate end has no search; its pairs come from the others
            }
            let t = tree_of(a);
            for (b, &to) in nodes.iter().enumerate().skip(a + 1) {
                for &label in trees.pieces(t, to) {
                    let l = trees.trees[t].labels[label as usize];
                    pieces.push(Piece {
                        a,
                        b,
                        distance: l.distance,
                        preference: l.preference,
                        path: trees.trees[t].path(label),
                    });
                }
            }
        }
        TerminalGraph {
            nodes,
            end,
            pieces,
            seconds: trees.seconds + started.elapsed().as_secs_f64(),
        }
    }

    /// One least-`cost` piece per terminal pair (Dijkstra from every terminal but a separate
    /// end, in parallel), with its distance and preference summed along it. Exact for
    /// objectives that `cost` orders, e.g. distance (with preference breaking ties) or a
    /// weighted sum.
    pub fn cheapest<C: PathCost + Send + Sync>(
        graph: &Graph,
        mission: &Mission,
        cost: impl Fn(EdgeId) -> C + Sync,
    ) -> TerminalGraph {
        Self::cheapest_until(graph, mission, cost, Until::never())
            .expect("searches without a deadline finish")
    }

    /// As [`TerminalGraph::cheapest`], `None` if `until` passes first (checked before each
    /// terminal's search: on a complete graph of 2,000 nodes the searches take tens of
    /// seconds, each a few milliseconds).
    pub fn cheapest_until<C: PathCost + Send + Sync>(
        graph: &Graph,
        mission: &Mission,
        cost: impl Fn(EdgeId) -> C + Sync,
        until: Until,
    ) -> Option<TerminalGraph> {
        use rayon::prelude::*;
        let started = Instant::now();
        let (nodes, end) = terminals(mission);
        // Costs beside the edges: on a complete graph (TSPLIB) the searches scan n^3 edges.
        let adjacency = costed_adjacency(graph, &cost);
        let from = |a: usize| -> Option<Vec<Piece>> {
            if until.passed() {
                return None;
            }
            let tree = dijkstra_costed(&adjacency, nodes[a]);
            let mut pieces = Vec::new();
            for (b, &to) in nodes.iter().enumerate().skip(a + 1) {
                let Some(path) = tree.path_to(to) else {
                    continue;
                };
                let (mut distance, mut preference) = (0.0, 0.0);
                for w in path.windows(2) {
                    let (_, e) = tree.pred[w[1].index()].expect("a path step has a predecessor");
                    distance += graph.distance(e);
                    preference += graph.preference(e);
                }
                pieces.push(Piece {
                    a,
                    b,
                    distance,
                    preference,
                    path,
                });
            }
            Some(pieces)
        };
        let by_source: Option<Vec<Vec<Piece>>> = (0..nodes.len().saturating_sub(1))
            .into_par_iter()
            .map(from)
            .collect();
        let pieces = by_source?.into_iter().flatten().collect();
        Some(TerminalGraph {
            nodes,
            end,
            pieces,
            seconds: started.elapsed().as_secs_f64(),
        })
    }

    /// Whether the walk must return to the start.
    pub fn is_closed(&self) -> bool {
        self.end == 0
    }

    /// The steps of a tour given as `(piece, times used)`: each piece with its direction
    /// (`true`: from `a` to `b`), from the start through every terminal to the end (for an
    /// open walk, the tour's closing end-start step is implicit).
    pub fn steps(&self, used: &[(usize, u32)]) -> Result<Vec<(usize, bool)>> {
        let n = self.nodes.len();
        let mut incident: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut instances: Vec<usize> = Vec::new();
        for &(p, times) in used {
            for _ in 0..times {
                let piece = &self.pieces[p];
                incident[piece.a].push(instances.len());
                incident[piece.b].push(instances.len());
                instances.push(p);
            }
        }
        let mut taken = vec![false; instances.len()];
        let mut steps = Vec::new();
        let mut at = 0;
        for step in 0..instances.len() {
            let Some(&i) = incident[at].iter().find(|&&i| !taken[i]) else {
                return Err(Error::Internal(format!(
                    "the tour breaks off at terminal {at} after {step} pieces"
                )));
            };
            taken[i] = true;
            let piece = &self.pieces[instances[i]];
            let forward = piece.a == at;
            steps.push((instances[i], forward));
            at = if forward { piece.b } else { piece.a };
            if at == self.end && !self.is_closed() {
                break;
            }
        }
        let mut seen = vec![false; n];
        seen[0] = true;
        for &(p, _) in &steps {
            seen[self.pieces[p].a] = true;
            seen[self.pieces[p].b] = true;
        }
        if taken.iter().any(|t| !t) || at != self.end || seen.iter().any(|s| !s) {
            return Err(Error::Internal(
                "the pieces chosen do not form one tour through every terminal".into(),
            ));
        }
        Ok(steps)
    }

    /// Terminals in the order a tour visits them (the start first; the end last, or the start
    /// again for a closed walk).
    pub fn order(&self, used: &[(usize, u32)]) -> Result<Vec<usize>> {
        let mut order = vec![0];
        for (p, forward) in self.steps(used)? {
            let piece = &self.pieces[p];
            order.push(if forward { piece.b } else { piece.a });
        }
        Ok(order)
    }

    /// The walk on the graph that a tour stands for (see [`TerminalGraph::steps`]).
    pub fn expand(&self, used: &[(usize, u32)]) -> Result<Vec<NodeId>> {
        let mut walk = vec![self.nodes[0]];
        for (p, forward) in self.steps(used)? {
            let path = self.pieces[p].path.iter();
            if forward {
                walk.extend(path.skip(1));
            } else {
                walk.extend(path.rev().skip(1));
            }
        }
        Ok(walk)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::Lex;

    #[test]
    fn the_end_gets_its_own_index_only_when_it_is_not_a_target() {
        let g = crate::io::edgelist::parse("a b 1\nb c 1\nc d 1\n", None).unwrap();
        let id = |l: &str| g.find(l).unwrap();
        let open = Mission::new(id("a"), id("d"), vec![id("c")]);
        assert_eq!(terminals(&open), (vec![id("a"), id("c"), id("d")], 2));
        let end_is_target = Mission::new(id("a"), id("d"), vec![id("d"), id("b")]);
        assert_eq!(
            terminals(&end_is_target),
            (vec![id("a"), id("b"), id("d")], 2)
        );
        let closed = Mission::new(id("a"), id("a"), vec![id("a"), id("c")]);
        assert_eq!(terminals(&closed), (vec![id("a"), id("c")], 0));
    }

    #[test]
    fn a_tour_expands_into_the_walk_it_stands_for() {
        let g = crate::io::edgelist::parse("a b 1\nb c 1\nc d 1\n", None).unwrap();
        let id = |l: &str| g.find(l).unwrap();
        // Closed walk a -> c -> a: the one a-c piece used twice.
        let m = Mission::new(id("a"), id("a"), vec![id("c")]);
        let tg = TerminalGraph::cheapest(&g, &m, |e| Lex(g.distance(e), g.preference(e)));
        assert_eq!(tg.pieces.len(), 1);
        let walk = tg.expand(&[(0, 2)]).unwrap();
        let labels: Vec<&str> = walk.iter().map(|&v| g.label(v)).collect();
        assert_eq!(labels, ["a", "b", "c", "b", "a"]);
        // Open walk a -> d through c; pieces a-c, a-d, c-d, of which a-c and c-d form the path.
        let m = Mission::new(id("a"), id("d"), vec![id("c")]);
        let tg = TerminalGraph::cheapest(&g, &m, |e| g.distance(e));
        let ac = tg.pieces.iter().position(|p| (p.a, p.b) == (0, 1)).unwrap();
        let cd = tg.pieces.iter().position(|p| (p.a, p.b) == (1, 2)).unwrap();
        let walk = tg.expand(&[(cd, 1), (ac, 1)]).unwrap();
        assert_eq!(walk.len(), 4);
        // A subtour is refused, not expanded into a walk that skips a terminal.
        let ad = tg.pieces.iter().position(|p| (p.a, p.b) == (0, 2)).unwrap();
        assert!(tg.expand(&[(ad, 1), (ac, 2)]).is_err());
    }
}
