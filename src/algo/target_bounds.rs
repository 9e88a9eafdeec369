//! Target pruning for the bi-objective searches: least completion costs to each target, and
//! the boxes every wanted piece lies in.
//!
//! The searches keep a label only while some extension of it to some target is neither
//! dominated by a piece already kept there nor outside every box of pieces wanted between
//! the source and that target. The boxes come from the caller (the front's planner derives
//! them from walk-level bounds, leg by leg); here they are limits on a piece's distance and
//! preference, compared with the label's cost plus its least completion.

use crate::algo::dijkstra::dijkstra_with_adjacency;
use crate::graph::{EdgeId, NodeId};

/// A box of wanted pieces between one source and one target: a piece is wanted only if its
/// costs are at most these limits.
#[derive(Debug, Clone, PartialEq)]
pub struct PieceBox {
    /// Limit on distance.
    pub distance: f64,
    /// Limit on preference.
    pub preference: f64,
}

/// The boxes of the pieces from one source: `boxes[i]` for those to target `i` (empty: no
/// piece to it is wanted).
#[derive(Debug, Clone, PartialEq)]
pub struct SourceBoxes {
    /// The pieces' source.
    pub source: NodeId,
    /// Boxes by target.
    pub boxes: Vec<Vec<PieceBox>>,
}

/// Completion bounds to a set of targets (one Dijkstra per target and cost) for
/// [`pareto_paths_to`](super::pareto_dijkstra::pareto_paths_to), and the boxes every wanted
/// piece lies in one of.
#[derive(Debug, Clone)]
pub struct TargetBounds {
    /// The targets.
    pub targets: Vec<NodeId>,
    /// `preference[i][v]`: the least preference of a path from node `v` to target `i`
    /// (infinite if none).
    pub preference: Vec<Vec<f64>>,
    /// `distance[i][v]`, likewise (empty without boxes).
    pub distance: Vec<Vec<f64>>,
    /// The boxes by source (a source without: every piece from it is wanted).
    pub boxes: Vec<SourceBoxes>,
}

impl TargetBounds {
    /// The bounds on a graph whose edges can be walked both ways, with the least distances
    /// too when `with_boxes` (boxes are set afterwards). `O(|targets| m log n)`, the
    /// Dijkstras in parallel.
    pub fn new(
        adjacency: &[Vec<(NodeId, EdgeId)>],
        targets: &[NodeId],
        cost: impl Fn(EdgeId) -> (f64, f64) + Copy + Sync,
        with_boxes: bool,
    ) -> Self {
        use rayon::prelude::*;
        let criteria: Vec<usize> = if with_boxes { vec![0, 1] } else { vec![1] };
        let mut least: Vec<Vec<Vec<f64>>> = criteria
            .par_iter()
            .map(|&c| {
                targets
                    .par_iter()
                    .map(|&t| {
                        dijkstra_with_adjacency(adjacency, t, |e| {
                            let (d, p) = cost(e);
                            if c == 0 {
                                d
                            } else {
                                p
                            }
                        })
                        .cost
                        .into_iter()
                        .map(|c| c.unwrap_or(f64::INFINITY))
                        .collect()
                    })
                    .collect()
            })
            .collect();
        let preference = least.pop().expect("the preference searches");
        Self {
            targets: targets.to_vec(),
            preference,
            distance: least.pop().unwrap_or_default(),
            boxes: Vec::new(),
        }
    }

    /// The least distance (`criterion` 0) or preference (1) of a path from node `v` to target
    /// `i` (distances need the bounds made `with_boxes`).
    pub fn least(&self, criterion: usize, i: usize, v: NodeId) -> f64 {
        if criterion == 0 {
            self.distance[i][v.index()]
        } else {
            self.preference[i][v.index()]
        }
    }
}

fn margin(x: f64) -> f64 {
    1e-9 * x.abs().max(1.0)
}

/// A box's limits for pieces from one source to one target, margins included.
#[derive(Debug, Clone)]
struct Limits {
    distance: f64,
    preference: f64,
}

/// [`TargetBounds`] laid out for one source: per node, the least completions to each target
/// side by side, and per target the boxes' limits.
pub(crate) struct Pruning {
    targets: Vec<usize>,
    /// `least[v * targets + i]`: least (distance, preference) from `v` to target `i`.
    least: Vec<(f64, f64)>,
    /// `limits[i]`: the boxes' limits for pieces to target `i` (none: every piece wanted).
    limits: Option<Vec<Vec<Limits>>>,
    /// Per node, the target that last wanted a label there.
    hint: Vec<u32>,
}

impl Pruning {
    /// The bounds for pieces from `source` on a graph of `n` nodes.
    pub(crate) fn new(b: &TargetBounds, source: NodeId, n: usize) -> Self {
        let k = b.targets.len();
        let boxes = b.boxes.iter().find(|x| x.source == source);
        let mut least = vec![(0.0, 0.0); n * k];
        for v in 0..n {
            for i in 0..k {
                least[v * k + i] = (b.distance.get(i).map_or(0.0, |l| l[v]), b.preference[i][v]);
            }
        }
        let with_margin = |l: f64| l + margin(l);
        let limits = boxes.map(|x| {
            x.boxes
                .iter()
                .map(|to_target| {
                    to_target
                        .iter()
                        .map(|x| Limits {
                            distance: with_margin(x.distance),
                            preference: with_margin(x.preference),
                        })
                        .collect()
                })
                .collect()
        });
        Self {
            targets: b.targets.iter().map(|t| t.index()).collect(),
            least,
            limits,
            hint: vec![0; n],
        }
    }

    /// Whether no extension of a label at `v` with costs `(d, p)` is wanted at any target:
    /// at each, dominated by a kept label (`best_pref`: the least preference kept at each
    /// node, all of no more distance) or outside every box. Monotone: `best_pref` only falls,
    /// so a label ruled out stays ruled out. The target that last wanted a label at `v` is
    /// asked first: labels at a node tend to head the same way.
    pub(crate) fn useless(&mut self, best_pref: &[f64], v: usize, d: f64, p: f64) -> bool {
        let first = self.hint[v] as usize;
        if self.wanted_at(best_pref, v, first, d, p) {
            return false;
        }
        match (0..self.targets.len()).find(|&i| i != first && self.wanted_at(best_pref, v, i, d, p))
        {
            Some(i) => {
                self.hint[v] = i as u32;
                false
            }
            None => true,
        }
    }

    /// Whether some extension of the label to target `i` is neither dominated nor outside
    /// every box.
    fn wanted_at(&self, best_pref: &[f64], v: usize, i: usize, d: f64, p: f64) -> bool {
        let k = self.targets.len();
        let (ld, lp) = self.least[v * k + i];
        let reach = p + lp;
        if best_pref[self.targets[i]] < reach - margin(reach) {
            return false;
        }
        let Some(limits) = &self.limits else {
            return true;
        };
        let limits = &limits[i];
        let reach_d = d + ld;
        limits
            .iter()
            .any(|x| reach_d <= x.distance && reach <= x.preference)
    }
}
