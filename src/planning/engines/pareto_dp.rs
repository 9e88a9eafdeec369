//! The Pareto DP engine: the exact Pareto front of a mission by terminal reduction and a
//! bi-objective Held-Karp DP, and every objective read off it.
//!
//! Cut a walk at the first visit of each target: each piece joins two terminals (start,
//! targets, end). Replacing a piece by one between the same terminals that is no worse in both
//! criteria keeps the walk valid and no worse. So every non-dominated `(distance, preference)`
//! point is reached by concatenating Pareto-optimal pieces ([`pareto_paths`]) in some order of
//! the targets, and the DP over (visited set, last target) that keeps a Pareto set per state
//! finds them all, supported and unsupported. Exact without a pass limit (pieces may pass
//! through any node any number of times). Time `O(2^k k^2 F^2 P)` in the worst case, for `k`
//! targets, `F` labels per state and `P` pieces per terminal pair. Bounds on either criterion
//! prune every label that cannot end within them: its cost so far plus a lower bound on the rest
//! (a scalar Held-Karp over the cheapest pieces, run backwards) must stay within the bound.

//!
//! Reference for the label-setting searches: E. Q. V. Martins, "On a multicriteria shortest
//! path problem", EJOR 16 (1984); for the DP over subsets: M. Held and R. M. Karp, "A dynamic
//! programming approach to sequencing problems", J. SIAM 10 (1962).

use super::bound_set::{may_improve, nadirs, supported_points, SupportedPoints};
use crate::algo::pareto_dijkstra::{ParetoPaths, Stopped};
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::front::{Bounds, Front, FrontPoint, FrontStatus};
use crate::planning::reduction::lex_trees::LexTrees;
use crate::planning::reduction::piece_boxes::FrontBoxes;
use crate::planning::reduction::pieces::ParetoTrees;
use rayon::prelude::*;

/// Largest number of targets (mandatory nodes besides the start) the DP accepts.
pub(crate) const MAX_TARGETS: usize = 20;

/// Weighted-sum solves spent on the supported points that bound the DP: one, the weight of
/// the segment between the two lexicographic extremes. Each solve is a Held-Karp (a second at
/// 20 targets) and each weight a backward DP and a test per label; measured on street fronts
/// at 12 to 20 targets and lex with slack on the default terrain, one solve was faster than
/// 2, 4 or 8 (8: 1.6 to 1.8 times slower at 18 and 20 targets, with 1.2 GB instead of 0.75 GB
/// at 20) and than none (no weighted bound: 10 to 80 times slower on fronts).
const SUPPORTED_SOLVES: usize = 1;

fn check_targets(mission: &Mission) -> Result<()> {
    let k = mission.targets().count();
    if k > MAX_TARGETS {
        return Err(Error::setting(
            "engine",
            format!("the Pareto DP handles at most {MAX_TARGETS} mandatory nodes besides the start, got {k}; the reduced engine has no such limit"),
        ));
    }
    Ok(())
}

/// A DP label, 24 bytes: its costs, its predecessor (an index into the label arena,
/// `u32::MAX` for the start) and its piece, with its target in the top 5 bits.
#[derive(Debug, Clone, Copy)]
struct DpLabel {
    distance: f64,
    preference: f64,
    prev: u32,
    piece_and_target: u32,
}

const TARGET_SHIFT: u32 = 27;
const PIECE_MASK: u32 = (1 << TARGET_SHIFT) - 1;

impl DpLabel {
    fn piece(&self) -> u32 {
        self.piece_and_target & PIECE_MASK
    }
    fn target(&self) -> usize {
        (self.piece_and_target >> TARGET_SHIFT) as usize
    }
}

/// What to do with a piece's extension of a label.
enum Step {
    /// Keep the extended label.
    Keep,
    /// Drop it.
    Skip,
    /// Drop it and every later piece's (they come by increasing distance).
    Stop,
}

/// Appends to `out` the label `(prev, d0, p0)` extended by each piece of `search` to `to`
/// that `step` keeps (by its costs), tagged with `tag`, until `step` says stop.
fn extend_label(
    search: &ParetoPaths,
    to: NodeId,
    (prev, d0, p0): (u32, f64, f64),
    tag: usize,
    step: impl Fn(f64, f64) -> Step,
    out: &mut Vec<DpLabel>,
) {
    for &pi in &search.at[to.index()] {
        let l = search.labels[pi as usize];
        let (d, p) = (d0 + l.distance, p0 + l.preference);
        match step(d, p) {
            Step::Keep => out.push(DpLabel {
                distance: d,
                preference: p,
                prev,
                piece_and_target: pi | ((tag as u32) << TARGET_SHIFT),
            }),
            Step::Skip => {}
            Step::Stop => break,
        }
    }
}

/// What a label new at a DP state must pass to be kept: it may end within the bounds (its
/// costs plus the least rest of the walk from the state) and may add a point no incumbent has
/// ([`may_improve`]).
struct LabelTest<'a> {
    /// The state's least rest of the walk in distance, preference and each weighted sum.
    rest_d: f64,
    rest_p: f64,
    rest_w: Vec<f64>,
    bounds: Bounds,
    nadirs: &'a [(f64, f64)],
    weights: &'a [f64],
}

impl LabelTest<'_> {
    /// The test for a label of costs `(d, p)`. Pieces come by increasing distance, so once
    /// one ends past the distance bound, or at or past the last nadir's distance (no nadir is
    /// then beyond it: [`may_improve`] fails), every later one does too: stop there (on a
    /// street front at 18 targets, 94 % of the labels were tested only to be dropped, most of
    /// them past that point).
    fn step(&self, d: f64, p: f64) -> Step {
        let last_nadir = self.nadirs.last().map_or(f64::NEG_INFINITY, |n| n.0);
        let (lo_d, lo_p) = (d + self.rest_d, p + self.rest_p);
        if lo_d > self.bounds.distance || lo_d >= last_nadir {
            return Step::Stop;
        }
        let weights = self.weights;
        let kept = lo_p <= self.bounds.preference
            && may_improve(self.nadirs, weights, lo_d, lo_p, |w| {
                d + weights[w] * p + self.rest_w[w]
            });
        if kept {
            Step::Keep
        } else {
            Step::Skip
        }
    }
}

/// Keeps the non-dominated labels, sorted by distance then preference.
fn pareto_filter(v: &mut Vec<DpLabel>) {
    keep_non_dominated(v, |l| (l.distance, l.preference));
}

/// Sorts `v` by `(distance, preference)` (stable) and keeps each item whose preference is
/// below that of the last one kept: the non-dominated ones, one per cost vector.
fn keep_non_dominated<T>(v: &mut Vec<T>, costs: impl Fn(&T) -> (f64, f64)) {
    v.sort_by(|a, b| {
        let (a, b) = (costs(a), costs(b));
        a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1))
    });
    let mut last: Option<f64> = None;
    v.retain(|x| {
        let p = costs(x).1;
        let keep = last.is_none_or(|l| p < l);
        if keep {
            last = Some(p);
        }
        keep
    });
}

/// How the DP ended.
pub(crate) enum DpOutcome {
    /// The whole front (within the bounds).
    Complete(Front),
    /// The deadline passed first: the supported points found so far (feasible walks; each
    /// non-dominated, but the front is incomplete).
    TimeLimit {
        /// The supported points, by increasing distance.
        supported: Vec<FrontPoint>,
    },
    /// The labels would outgrow the memory budget: only the supported points are proven.
    MemoryLimit {
        /// The supported points (each exact and non-dominated), by increasing distance.
        supported: Vec<FrontPoint>,
        /// Bytes the DP held when it stopped, or would have needed at the start; `None` when
        /// its Pareto searches between terminals stopped (they would hold more than the
        /// budget).
        bytes: Option<u64>,
    },
}

/// The non-dominated points within `bounds` (all of them, with [`Bounds::NONE`]), in at most
/// `memory_limit` bytes of searches and DP; `lex` holds the mission's trees
/// ([`LexTrees::new`]).
pub(crate) fn front_within(
    graph: &Graph,
    mission: &Mission,
    lex: &LexTrees,
    bounds: Bounds,
    memory_limit: u64,
    deadline: Until,
) -> Result<DpOutcome> {
    check_targets(mission)?;
    let supported = supported_points(graph, mission, lex, SUPPORTED_SOLVES, bounds, deadline)
        .ok_or_else(unreachable_terminal)?;
    // Every front point within the bounds lies in a box below a local nadir of the supported
    // points (or at a supported point): only pieces of walks in those boxes are searched for.
    let (first, last) = (
        &supported.points[0],
        &supported.points[supported.points.len() - 1],
    );
    let corners = nadirs(&supported.points)
        .into_iter()
        .chain(supported.points.iter().map(|p| (p.distance, p.preference)));
    let corners: Vec<(f64, f64)> = corners
        .map(|(d, p)| (d.min(bounds.distance), p.min(bounds.preference)))
        .filter(|&(d, p)| d >= first.distance && p >= last.preference)
        .collect();
    let front = FrontBoxes {
        corners,
        walk_least: [first.distance, last.preference],
    };
    // No corner: no walk within the bounds, and the DP finds none either.
    let boxes = (!front.corners.is_empty()).then_some(&front);
    let trees = ParetoTrees::compute_in_boxes(
        graph,
        mission,
        lex,
        bounds.distance,
        boxes,
        deadline,
        memory_limit,
    );
    let trees = match trees {
        Ok(trees) => trees,
        Err(Stopped::Deadline) => {
            return Ok(DpOutcome::TimeLimit {
                supported: supported.points,
            })
        }
        Err(Stopped::Memory(_)) => {
            return Ok(DpOutcome::MemoryLimit {
                supported: supported.points,
                bytes: None,
            })
        }
    };
    front_with_supported(&trees, mission, bounds, memory_limit, deadline, supported)
}

fn unreachable_terminal() -> Error {
    Error::Internal("a terminal is unreachable after the reachability check".into())
}

/// As [`front_within`], on searches already run (bounded by at least `bounds.distance`).
// The states are indexed by (mask, target): index loops read clearer than iterators here.
#[allow(clippy::needless_range_loop)]
pub(crate) fn front_from_trees(
    graph: &Graph,
    lex: &LexTrees,
    trees: &ParetoTrees,
    mission: &Mission,
    bounds: Bounds,
    memory_limit: u64,
    deadline: Until,
) -> Result<DpOutcome> {
    check_targets(mission)?;
    let supported = supported_points(graph, mission, lex, SUPPORTED_SOLVES, bounds, deadline)
        .ok_or_else(unreachable_terminal)?;
    front_with_supported(trees, mission, bounds, memory_limit, deadline, supported)
}

/// As [`front_from_trees`], with the supported points already found.
#[allow(clippy::needless_range_loop)]
fn front_with_supported(
    pareto: &ParetoTrees,
    mission: &Mission,
    bounds: Bounds,
    memory_limit: u64,
    deadline: Until,
    supported: SupportedPoints,
) -> Result<DpOutcome> {
    let started = std::time::Instant::now();
    let out_of_time = || deadline.passed();
    let incumbents: Vec<FrontPoint> = supported
        .points
        .iter()
        .filter(|p| p.distance <= bounds.distance && p.preference <= bounds.preference)
        .cloned()
        .collect();
    if out_of_time() {
        return Ok(DpOutcome::TimeLimit {
            supported: supported.points,
        });
    }
    let nadir = nadirs(&supported.points);
    // The facets' weights: each costs a backward Held-Karp and one bound per state.
    let weights: &[f64] = &supported.weights;
    let targets = &pareto.targets;
    let k = targets.len();
    let start_tree = pareto.start_tree();
    let piece_count = pareto.piece_count(mission.end);
    let reduction_seconds = pareto.seconds;
    let tree_memory = pareto.bytes();
    let trees = &pareto.trees;
    let full = if k == 0 { 0 } else { (1usize << k) - 1 };
    let states = (full + 1) * k.max(1);
    // Fixed memory: the lower bounds (2 + weights) and the arena offsets, before any label.
    let fixed = tree_memory + (states as u64) * (8 * (2 + weights.len() as u64) + 4);
    if fixed > memory_limit {
        return Ok(DpOutcome::MemoryLimit {
            supported: supported.points,
            bytes: Some(fixed),
        });
    }
    let rest = completion_bounds(pareto, mission.end, weights);
    if out_of_time() {
        return Ok(DpOutcome::TimeLimit {
            supported: supported.points,
        });
    }
    // A label is kept if it may end within the bounds and may add a point no incumbent has.
    let mut test = LabelTest {
        rest_d: 0.0,
        rest_p: 0.0,
        rest_w: vec![0.0; weights.len()],
        bounds,
        nadirs: &nadir,
        weights,
    };
    let label_bytes = std::mem::size_of::<DpLabel>() as u64;
    let mut arena: Vec<DpLabel> = Vec::new();
    let mut offsets: Vec<u32> = vec![0; states + 1];
    let mut cand: Vec<DpLabel> = Vec::new();
    for mask in 1..=full {
        if out_of_time() {
            return Ok(DpOutcome::TimeLimit {
                supported: supported.points,
            });
        }
        for t in 0..k {
            let state = mask * k + t;
            if mask & (1 << t) != 0 {
                let prev_mask = mask ^ (1 << t);
                cand.clear();
                test.rest_d = rest[0][state];
                test.rest_p = rest[1][state];
                for (w, r) in test.rest_w.iter_mut().enumerate() {
                    *r = rest[2 + w][state];
                }
                let test = &test;
                let mut extend = |prev: u32, d0: f64, p0: f64, tree: usize| {
                    let from = (prev, d0, p0);
                    extend_label(
                        &trees[tree],
                        targets[t],
                        from,
                        t,
                        |d, p| test.step(d, p),
                        &mut cand,
                    );
                };
                if prev_mask == 0 {
                    extend(u32::MAX, 0.0, 0.0, start_tree);
                } else {
                    for j in (0..k).filter(|j| prev_mask & (1 << j) != 0) {
                        let s = prev_mask * k + j;
                        for li in offsets[s]..offsets[s + 1] {
                            let l = arena[li as usize];
                            extend(li, l.distance, l.preference, j);
                        }
                    }
                }
                pareto_filter(&mut cand);
                arena.extend_from_slice(&cand);
                let bytes =
                    fixed + (arena.capacity() as u64 + cand.capacity() as u64) * label_bytes;
                if bytes > memory_limit || arena.len() >= u32::MAX as usize {
                    return Ok(DpOutcome::MemoryLimit {
                        supported: supported.points,
                        bytes: Some(bytes),
                    });
                }
            }
            offsets[state + 1] = arena.len() as u32;
        }
    }
    let finals = final_labels(&arena, &offsets, trees, start_tree, mission.end, bounds, k);
    let mut points = walks_of(&finals, &arena, trees, start_tree, mission.start);
    // The incumbents pruned their own copies: put them back, keep the non-dominated.
    points.extend(incumbents);
    keep_non_dominated(&mut points, |p| (p.distance, p.preference));
    Ok(DpOutcome::Complete(Front {
        points,
        reduction_seconds,
        dp_seconds: started.elapsed().as_secs_f64(),
        pieces: piece_count,
        status: FrontStatus::Complete,
    }))
}

/// The last leg to `end` from every label of a state with every target visited (`arena`
/// between `offsets`; from the start when `k` is 0), within `bounds`, Pareto-filtered. Each is
/// tagged with the tree its piece comes from: the last target's (or the start's).
fn final_labels(
    arena: &[DpLabel],
    offsets: &[u32],
    trees: &[std::sync::Arc<ParetoPaths>],
    start_tree: usize,
    end: NodeId,
    bounds: Bounds,
    k: usize,
) -> Vec<DpLabel> {
    let full = if k == 0 { 0 } else { (1usize << k) - 1 };
    let mut finals: Vec<DpLabel> = Vec::new();
    let within = |d: f64, p: f64| {
        if d <= bounds.distance && p <= bounds.preference {
            Step::Keep
        } else {
            Step::Skip
        }
    };
    let mut to_end = |prev: u32, d0: f64, p0: f64, tree: usize, target: usize| {
        extend_label(
            &trees[tree],
            end,
            (prev, d0, p0),
            target,
            within,
            &mut finals,
        );
    };
    if k == 0 {
        to_end(u32::MAX, 0.0, 0.0, start_tree, 0);
    } else {
        for j in 0..k {
            let s = full * k + j;
            for li in offsets[s]..offsets[s + 1] {
                let l = arena[li as usize];
                to_end(li, l.distance, l.preference, j, j);
            }
        }
    }
    pareto_filter(&mut finals);
    finals
}

/// `rest[c][mask * k + j]`: the least cost `c` (distance, preference, then each weighted sum
/// of `weights`) from target `j`, having visited `mask`, through the other targets to `end`,
/// over the cheapest pieces: a lower bound on every completion. One backward DP a criterion,
/// in parallel.
fn completion_bounds(pareto: &ParetoTrees, end: NodeId, weights: &[f64]) -> Vec<Vec<f64>> {
    let targets = &pareto.targets;
    let k = targets.len();
    let trees = &pareto.trees;
    let pieces = |from: usize, to: NodeId| pareto.pieces(from, to);
    let full = if k == 0 { 0 } else { (1usize << k) - 1 };
    let states = (full + 1) * k.max(1);
    let criteria = 2 + weights.len();
    let piece_cost = |tree: usize, i: u32, c: usize| {
        let l = trees[tree].labels[i as usize];
        match c {
            0 => l.distance,
            1 => l.preference,
            w => l.distance + weights[w - 2] * l.preference,
        }
    };
    let cheapest = |tree: usize, to: NodeId, c: usize| -> f64 {
        pieces(tree, to)
            .iter()
            .map(|&i| piece_cost(tree, i, c))
            .fold(f64::INFINITY, f64::min)
    };
    // cheap[c][j * (k + 1) + t]: the cheapest piece from target j to target t (t = k: the end).
    let cheap: Vec<Vec<f64>> = (0..criteria)
        .map(|c| {
            (0..k * (k + 1))
                .map(|i| {
                    let (j, t) = (i / (k + 1), i % (k + 1));
                    cheapest(j, if t == k { end } else { targets[t] }, c)
                })
                .collect()
        })
        .collect();
    let mut rest = vec![vec![f64::INFINITY; states]; criteria];
    // One backward DP per criterion, in parallel. The rest after stepping to t, from a
    // larger set, is the same for every j of the set: read once a set. The sets' members are
    // walked bit by bit (testing every bit mispredicted half the branches).
    let members = |mut set: usize| {
        std::iter::from_fn(move || {
            (set != 0).then(|| {
                let i = set.trailing_zeros() as usize;
                set &= set - 1;
                i
            })
        })
    };
    rest.par_iter_mut().enumerate().for_each(|(c, rest_c)| {
        let cheap = &cheap[c];
        let mut after = vec![f64::INFINITY; k];
        for mask in (1..=full).rev() {
            let missing = full & !mask;
            for t in members(missing) {
                after[t] = rest_c[(mask | (1 << t)) * k + t];
            }
            for j in members(mask) {
                let row = &cheap[j * (k + 1)..(j + 1) * (k + 1)];
                rest_c[mask * k + j] = if mask == full {
                    row[k]
                } else {
                    let mut best = f64::INFINITY;
                    for t in members(missing) {
                        best = best.min(row[t] + after[t]);
                    }
                    best
                };
            }
        }
    });
    rest
}

/// The walks of the final labels `finals`: back from each through `arena`, each piece's path
/// from the tree it was taken in (the start's for the first leg).
fn walks_of(
    finals: &[DpLabel],
    arena: &[DpLabel],
    trees: &[std::sync::Arc<ParetoPaths>],
    start_tree: usize,
    start: NodeId,
) -> Vec<FrontPoint> {
    let tree_of = |prev: u32| {
        if prev == u32::MAX {
            start_tree
        } else {
            arena[prev as usize].target()
        }
    };
    finals
        .iter()
        .map(|fl| {
            // Walk back: the last piece into the end, then each target's piece.
            let mut legs: Vec<Vec<NodeId>> = vec![trees[tree_of(fl.prev)].path(fl.piece())];
            let mut at = fl.prev;
            while at != u32::MAX {
                let l = arena[at as usize];
                legs.push(trees[tree_of(l.prev)].path(l.piece()));
                at = l.prev;
            }
            legs.reverse();
            let mut walk = vec![start];
            for leg in legs {
                walk.extend_from_slice(&leg[1..]);
            }
            FrontPoint {
                distance: fl.distance,
                preference: fl.preference,
                walk,
            }
        })
        .collect()
}
