//! The boxes of the pieces an exact front needs, source by source and target by target.
//!
//! Every front point the supported points do not dominate lies below-left of a corner
//! `(D, P)` (a local nadir, or a supported point itself), so its walk costs at most `D` in
//! distance and `P` in preference. Cut the walk at its first visits of the targets: the piece
//! on leg `(a, b)` then costs at most `corner - leg_bound(a, b) + least(a, b)` in each
//! criterion, where `leg_bound(a, b)` is the
//! least cost over visiting orders that take that leg ([`leg_bounds`]) and `least(a, b)` the
//! least cost between `a` and `b` (swap every other piece for its least one). Legs that no
//! near-optimal order takes get no box, so the searches need not reach far terminals.

use crate::algo::held_karp::MAX_TARGETS;
use crate::algo::leg_bounds::{leg_bounds, LegBounds};
use crate::algo::pareto_dijkstra::{PieceBox, SourceBoxes, TargetBounds};
use crate::graph::NodeId;
use crate::mission::Mission;

/// Above this many targets the leg bounds (`2^k k^2` per criterion) are replaced by the least
/// walk cost, a weaker but valid bound for every leg.
const LEG_BOUND_TARGETS: usize = 16;

/// Walk-level bounds on the wanted front points.
#[derive(Debug, Clone)]
pub struct FrontBoxes {
    /// Corners `(distance, preference)`: each wanted point lies below-left of one.
    pub corners: Vec<(f64, f64)>,
    /// The least distance and the least preference of a walk (lower bounds suffice).
    pub walk_least: [f64; 2],
}

/// The boxes of the pieces from each of `sources` (terminals of `mission`) to each target of
/// `bounds` (made `with_boxes`).
pub(crate) fn piece_boxes(
    bounds: &TargetBounds,
    mission: &Mission,
    sources: &[NodeId],
    front: &FrontBoxes,
) -> Vec<SourceBoxes> {
    use rayon::prelude::*;
    let targets: Vec<NodeId> = mission.targets().collect();
    let k = targets.len();
    let position = |v: NodeId| {
        bounds
            .targets
            .iter()
            .position(|&t| t == v)
            .expect("every terminal is a target of the bounds")
    };
    let (start, end) = (mission.start, mission.end);
    let leg = |c: usize, x: NodeId, y: NodeId| bounds.least(c, position(y), x);
    let legs: Vec<LegBounds> = (0..2)
        .into_par_iter()
        .map(|c| {
            if k <= LEG_BOUND_TARGETS.min(MAX_TARGETS) {
                leg_bounds(
                    k,
                    |j| leg(c, start, targets[j]),
                    |i, j| leg(c, targets[i], targets[j]),
                    |i| leg(c, targets[i], end),
                    leg(c, start, end),
                )
            } else {
                let least = front.walk_least[c];
                LegBounds {
                    from_start: vec![least; k],
                    between: vec![least; k * k],
                    to_end: vec![least; k],
                    start_to_end: if k == 0 { least } else { f64::INFINITY },
                }
            }
        })
        .collect();
    // The least order cost through a piece from `a` to node `y`, over the legs it can be.
    let leg_bound = |c: usize, a: NodeId, y: NodeId| -> f64 {
        let b = &legs[c];
        let from = if a == start {
            None
        } else {
            targets.iter().position(|&t| t == a)
        };
        let mut best = f64::INFINITY;
        for (j, &t) in targets.iter().enumerate() {
            if t == y {
                best = best.min(match from {
                    None => b.from_start[j],
                    Some(i) if i != j => b.between[i * k + j],
                    Some(_) => f64::INFINITY,
                });
            }
        }
        if y == end {
            best = best.min(match from {
                None if k == 0 => b.start_to_end,
                None => f64::INFINITY,
                Some(i) => b.to_end[i],
            });
        }
        best
    };
    sources
        .iter()
        .map(|&a| {
            let boxes = bounds
                .targets
                .iter()
                .enumerate()
                .map(|(i, &y)| {
                    let fixed: Vec<(f64, f64)> = (0..2)
                        .map(|c| (leg_bound(c, a, y), bounds.least(c, i, a)))
                        .collect();
                    front
                        .corners
                        .iter()
                        .filter_map(|&corner| {
                            let limits: Option<Vec<f64>> = fixed
                                .iter()
                                .enumerate()
                                .map(|(c, &(bound, least))| {
                                    let top = if c == 0 { corner.0 } else { corner.1 };
                                    // Room for rounding in the sums of least legs.
                                    let limit = top - bound + least + 1e-9 * top.abs().max(1.0);
                                    (bound.is_finite() && least.is_finite() && limit >= least)
                                        .then_some(limit)
                                })
                                .collect();
                            limits.map(|l| PieceBox {
                                distance: l[0],
                                preference: l[1],
                            })
                        })
                        .collect()
                })
                .collect();
            SourceBoxes { source: a, boxes }
        })
        .collect()
}
