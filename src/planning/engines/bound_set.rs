//! Bound sets for the Pareto DP: an upper bound set from the supported points of the front
//! (weighted-sum optima by dichotomic search, Aneja and Nair 1979), and the test that prunes a
//! partial walk whose every completion is weakly dominated by one of them (Ehrgott and
//! Gandibleux, "Bound sets for biobjective combinatorial optimization problems", C&OR 34,
//! 2007).
//!
//! A label `(d, p)` at a DP state has completions in the region `R = {(d + x, p + y) : x >=
//! r_d, y >= r_p, x + l y >= r_l for each weight l}`, the `r` being lower bounds on the rest of
//! the walk. The points no incumbent weakly dominates are those strictly below-left of some
//! local nadir `(d_{i+1}, p_i)` of the incumbents (sorted by distance). So the label can be
//! dropped when no nadir lies strictly inside `R`: everything it could still reach is matched
//! or beaten by a known walk, and the known walks are added to the front at the end.

use crate::algo::held_karp::TerminalTrees;
use crate::graph::{EdgeId, Graph, NodeId};
use crate::mission::Mission;
use crate::planning::front::{Bounds, FrontPoint};
use crate::planning::reduction::lex_trees::LexTrees;

/// The supported points found, by increasing distance, and the weights that found them.
pub(crate) struct SupportedPoints {
    /// Walks and their costs, by increasing distance (decreasing preference).
    pub points: Vec<FrontPoint>,
    /// The weights `l` of `distance + l * preference` the search used (the facets' normals).
    pub weights: Vec<f64>,
}

fn sums(graph: &Graph, walk: &[NodeId]) -> (f64, f64) {
    graph.walk_costs(walk).expect("walks follow edges")
}

/// The two lexicographic extremes (from `trees`) and up to `max_solves` weighted-sum optima
/// between them (fewer if `deadline` passes), each a scalar Held-Karp over shortest paths:
/// exact, so every point is non-dominated (a weight `l > 0` makes any optimum of `distance +
/// l * preference` non-dominated, so a plain `f64` sum does: half the table of a
/// lexicographic one). `None` when a terminal is unreachable.
///
/// Only segments that reach into `bounds` are refined: between supported points `a` and `b`
/// (by distance) lie only points of distance above `a`'s and preference above `b`'s, so with
/// `a` at or past the distance bound, or `b` at or past the preference bound, nothing there is
/// wanted. The corners the DP's boxes are cut from, clipped to the bounds, cover the same
/// region either way, and fewer incumbents and weights only prune less: the front within the
/// bounds is the same, for less work (lex with slack wants a sliver of the front).
pub(crate) fn supported_points(
    graph: &Graph,
    mission: &Mission,
    trees: &LexTrees,
    max_solves: usize,
    bounds: Bounds,
    deadline: crate::cancel::Until,
) -> Option<SupportedPoints> {
    let point = |walk: Vec<NodeId>| {
        let (distance, preference) = sums(graph, &walk);
        FrontPoint {
            distance,
            preference,
            walk,
        }
    };
    // The two extremes side by side: at 20 targets each Held-Karp takes a second or more.
    let (first, last) = rayon::join(|| trees.shortest_walk(), || trees.least_preference_walk());
    let (first, last) = (point(first?.1.clone()), point(last?.1));
    let mut points = vec![first.clone()];
    let mut weights = Vec::new();
    if last.distance > first.distance && last.preference < first.preference {
        // Dichotomic search: between two supported points a and b, the weight of their
        // segment; a point strictly below the segment is a new supported point.
        let mut stack = vec![(first, last.clone())];
        let mut found = vec![last];
        let mut solves = 0;
        while let Some((a, b)) = stack.pop() {
            if solves >= max_solves || deadline.passed() {
                break;
            }
            if a.distance >= bounds.distance || b.preference >= bounds.preference {
                continue;
            }
            let l = (b.distance - a.distance) / (a.preference - b.preference);
            weights.push(l);
            solves += 1;
            let costs = &trees.costs;
            let weighted = TerminalTrees::for_walk(&trees.adjacency, mission, |e: EdgeId| {
                let (d, p) = costs[e.index()];
                d + l * p
            });
            let Some((_, w)) = weighted.walk(mission) else {
                break;
            };
            let c = point(w);
            let on_segment = a.distance + l * a.preference;
            let value = c.distance + l * c.preference;
            if value < on_segment - 1e-9 * on_segment.abs().max(1.0)
                && c.distance > a.distance
                && c.distance < b.distance
            {
                stack.push((c.clone(), b));
                stack.push((a, c.clone()));
                found.push(c);
            }
        }
        points.extend(found);
    }
    points.sort_by(|a, b| {
        a.distance
            .total_cmp(&b.distance)
            .then(a.preference.total_cmp(&b.preference))
    });
    points.dedup_by(|b, a| b.distance == a.distance && b.preference == a.preference);
    weights.sort_by(f64::total_cmp);
    weights.dedup();
    Some(SupportedPoints { points, weights })
}

/// The local nadir points of an incumbent set sorted by distance: `(d_{i+1}, p_i)`.
pub(crate) fn nadirs(points: &[FrontPoint]) -> Vec<(f64, f64)> {
    points
        .windows(2)
        .map(|w| (w[1].distance, w[0].preference))
        .collect()
}

/// Whether a label's completion region (its lower bounds `lo_d`, `lo_p` and, for each
/// weight `weights[i]`, `lo_w[i]` on `distance + weights[i] * preference` of any completed
/// walk) holds a point strictly below-left of some nadir: only then can it still add a point.
/// Nadirs are sorted by increasing distance (so decreasing preference).
pub(crate) fn may_improve(
    nadirs: &[(f64, f64)],
    weights: &[f64],
    lo_d: f64,
    lo_p: f64,
    lo_w: impl Fn(usize) -> f64,
) -> bool {
    // Nadirs with d > lo_d: a suffix; with p > lo_p: a prefix.
    let from = nadirs.partition_point(|n| n.0 <= lo_d);
    let to = nadirs.partition_point(|n| n.1 > lo_p);
    (from..to).any(|i| {
        let (d, p) = nadirs[i];
        weights
            .iter()
            .enumerate()
            .all(|(k, &l)| d + l * p > lo_w(k))
    })
}
