//! Turning a set of used arcs into a walk (Hierholzer's algorithm), after dropping the parts not
//! connected to the start.
//!
//! Complexity `O(V + A)`. Reference: C. Hierholzer and C. Wiener, "Ueber die Moeglichkeit, einen
//! Linienzug ohne Wiederholung und ohne Unterbrechung zu umfahren", Math. Annalen 6 (1873).

use crate::error::{Error, Result};
use crate::graph::{Arc, Graph, NodeId};

/// A walk built from arcs, with what had to be dropped.
#[derive(Debug, Clone)]
pub struct ExtractedWalk {
    /// The walk's nodes, start to end.
    pub nodes: Vec<NodeId>,
    /// The arcs kept, in walk order.
    pub arcs: Vec<Arc>,
    /// Arcs that formed cycles not connected to the start (left out of the walk).
    pub dropped_arcs: usize,
}

/// Rounds MILP arc values to counts; a value far from an integer is a bug.
pub fn arc_counts(values: &[f64]) -> Result<Vec<u32>> {
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let r = v.round();
            if (v - r).abs() > 1e-5 || r < 0.0 {
                Err(Error::Solver(format!("arc {i} has a fractional value {v}")))
            } else {
                Ok(r as u32)
            }
        })
        .collect()
}

/// Builds the walk from `start` to `end` that uses every arc (counted by `counts`, dense arc
/// index) of the start's connected component once; the other components are dropped.
pub fn extract_walk(
    graph: &Graph,
    start: NodeId,
    end: NodeId,
    counts: &[u32],
) -> Result<ExtractedWalk> {
    let n = graph.node_count();
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut undirected: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, &c) in counts.iter().enumerate() {
        let a = graph.arc(i);
        for _ in 0..c {
            out[a.from.index()].push(i);
        }
        if c > 0 {
            undirected[a.from.index()].push(a.to.index());
            undirected[a.to.index()].push(a.from.index());
        }
    }
    // Weakly connected component of the start over used arcs.
    let mut keep = vec![false; n];
    keep[start.index()] = true;
    let mut stack = vec![start.index()];
    while let Some(u) = stack.pop() {
        for &v in &undirected[u] {
            if !keep[v] {
                keep[v] = true;
                stack.push(v);
            }
        }
    }
    let mut dropped_arcs = 0usize;
    for (u, arcs) in out.iter_mut().enumerate() {
        if !keep[u] {
            dropped_arcs += arcs.len();
            arcs.clear();
        }
        // Pop from the back: reverse so arcs are taken in index order.
        arcs.reverse();
    }
    let total: usize = out.iter().map(Vec::len).sum();

    // Hierholzer, iterative: the trail is emitted in reverse.
    let mut stack: Vec<(usize, Option<usize>)> = vec![(start.index(), None)];
    let mut trail: Vec<(usize, Option<usize>)> = Vec::with_capacity(total + 1);
    while let Some(&(u, _)) = stack.last() {
        if let Some(arc) = out[u].pop() {
            stack.push((graph.arc(arc).to.index(), Some(arc)));
        } else {
            trail.push(stack.pop().expect("stack is non-empty"));
        }
    }
    trail.reverse();
    if trail.len() != total + 1 {
        return Err(Error::Solver(format!(
            "the used arcs do not form one walk: {} of {} arcs reached",
            trail.len() - 1,
            total
        )));
    }
    let nodes: Vec<NodeId> = trail.iter().map(|&(v, _)| NodeId::new(v)).collect();
    if *nodes.last().expect("trail has the start") != end {
        return Err(Error::Solver(format!(
            "the walk built from the arcs ends at node {} instead of {}",
            graph.label(*nodes.last().unwrap()),
            graph.label(end)
        )));
    }
    let arcs = trail
        .iter()
        .filter_map(|&(_, a)| a.map(|i| graph.arc(i)))
        .collect();
    Ok(ExtractedWalk {
        nodes,
        arcs,
        dropped_arcs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disconnected_cycles_are_dropped() {
        // s-a-d path plus a separate triangle x-y-z used as a cycle.
        let g =
            crate::io::edgelist::parse("s a 1\na d 1\nx y 1\ny z 1\nz x 1\nd x 5\n", None).unwrap();
        let id = |l: &str| g.find(l).unwrap();
        let mut counts = vec![0u32; g.arc_count()];
        let mut use_arc = |u: &str, v: &str| {
            let i = g
                .arcs()
                .position(|a| a.from == id(u) && a.to == id(v))
                .unwrap();
            counts[i] += 1;
        };
        use_arc("s", "a");
        use_arc("a", "d");
        use_arc("x", "y");
        use_arc("y", "z");
        use_arc("z", "x");
        let w = extract_walk(&g, id("s"), id("d"), &counts).unwrap();
        assert_eq!(w.nodes, vec![id("s"), id("a"), id("d")]);
        assert_eq!(w.dropped_arcs, 3);
    }

    #[test]
    fn closed_walk_with_revisits() {
        let g = crate::io::edgelist::parse("c x 1\nc y 1\nc z 1\n", None).unwrap();
        let id = |l: &str| g.find(l).unwrap();
        let counts = vec![1u32; g.arc_count()]; // every edge both ways
        let w = extract_walk(&g, id("x"), id("x"), &counts).unwrap();
        assert_eq!(w.nodes.len(), 7);
        assert_eq!(w.nodes.first(), Some(&id("x")));
        assert_eq!(w.nodes.last(), Some(&id("x")));
    }

    #[test]
    fn unbalanced_arcs_are_an_error() {
        let g = crate::io::edgelist::parse("s a 1\na d 1\n", None).unwrap();
        let mut counts = vec![0u32; g.arc_count()];
        counts[0] = 1; // s -> a only
        assert!(extract_walk(&g, g.find("s").unwrap(), g.find("d").unwrap(), &counts).is_err());
    }
}
