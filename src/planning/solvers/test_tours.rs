//! Random tour instances for the solvers' tests.

use super::tour_lp::Lp;
use crate::algo::Lex;
use crate::mission::Mission;
use crate::planning::cuts::Cut;
use crate::planning::model::tour::TourModel;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use rand::{Rng, SeedableRng};

/// A complete graph on `n` random points (integer distances, preferences 0-4), every node
/// mandatory: a closed tour from the first node, or a path to the last.
pub(crate) fn random_tour(seed: u64, n: usize, closed: bool) -> TerminalGraph {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let pts: Vec<(f64, f64)> = (0..n)
        .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
        .collect();
    let mut text = String::new();
    for i in 0..n {
        for j in i + 1..n {
            let d = ((pts[i].0 - pts[j].0).hypot(pts[i].1 - pts[j].1)).round() + 1.0;
            let p: u32 = rng.random_range(0..5);
            text.push_str(&format!("v{i} v{j} {d} {p}\n"));
        }
    }
    let g = crate::io::edgelist::parse(&text, None).unwrap();
    let all: Vec<_> = g.node_ids().collect();
    let end = if closed { all[0] } else { all[n - 1] };
    let m = Mission::new(all[0], end, all.clone());
    TerminalGraph::cheapest(&g, &m, |e| Lex(g.distance(e), g.preference(e)))
}

/// The LP of `tour` with the rows of the `cuts` marked `in_lp`, on `core` (every column
/// without one), without a deadline.
pub(super) fn lp_with(
    tg: &TerminalGraph,
    tour: &TourModel,
    cuts: &[Cut],
    in_lp: &[bool],
    core: Option<Vec<bool>>,
) -> Lp {
    let never = crate::cancel::Until::never();
    Lp::new(tg, tour, cuts, in_lp, None, never, core).unwrap()
}

/// The column values of the tour through the terminals in index order: a poor tour, on
/// columns outside any small restriction or core.
pub(crate) fn index_order_tour(tg: &TerminalGraph) -> Vec<f64> {
    let order: Vec<usize> = (0..tg.nodes.len())
        .chain(tg.is_closed().then_some(0))
        .collect();
    let mut x = vec![0.0; tg.pieces.len()];
    for w in order.windows(2) {
        let pair = (w[0].min(w[1]), w[0].max(w[1]));
        x[tg.pieces.iter().position(|p| (p.a, p.b) == pair).unwrap()] = 1.0;
    }
    x
}

/// The column values of a point given by its terminal pairs' values (`(a, b)`, `a < b`;
/// pairs not given are 0).
pub(crate) fn pair_point(
    tg: &TerminalGraph,
    pairs: &std::collections::BTreeMap<(usize, usize), f64>,
) -> Vec<f64> {
    tg.pieces
        .iter()
        .map(|p| {
            pairs
                .get(&(p.a.min(p.b), p.a.max(p.b)))
                .copied()
                .unwrap_or(0.0)
        })
        .collect()
}

/// Calls `visit` with every permutation of `items[k..]` (after `items[..k]`), in place.
pub(crate) fn permute(items: &mut [usize], k: usize, visit: &mut dyn FnMut(&[usize])) {
    if k == items.len() {
        visit(items);
        return;
    }
    for i in k..items.len() {
        items.swap(k, i);
        permute(items, k + 1, visit);
        items.swap(k, i);
    }
}
