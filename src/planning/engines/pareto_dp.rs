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

use super::probe::probe_stage;
use super::scalar_dp::scalar_dp;
use super::stages::{exact_stage, validated_plan};
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::front::{Bounds, Front, FrontPoint};
use crate::planning::model::formulation::with_slack;
use crate::planning::reduction::pieces::{ParetoTrees, PieceCache};
use crate::planning::report::{SolveReport, SolveStatus};
use crate::planning::settings::{Objective, Probe, SolveSettings};
use crate::planning::validation::Requirements;
use std::time::Instant;

/// Largest number of targets (mandatory nodes besides the start) the DP accepts.
pub(crate) const MAX_TARGETS: usize = 16;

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

#[derive(Debug, Clone, Copy)]
struct DpLabel {
    distance: f64,
    preference: f64,
    /// Previous target (`u8::MAX`: the start) and the label index in its state.
    prev: u8,
    prev_label: u32,
    /// The piece's label index in the previous terminal's tree.
    piece: u32,
}

/// Keeps the non-dominated labels, sorted by distance then preference.
fn pareto_filter(mut v: Vec<DpLabel>) -> Vec<DpLabel> {
    v.sort_by(|a, b| {
        a.distance
            .total_cmp(&b.distance)
            .then(a.preference.total_cmp(&b.preference))
    });
    let mut out: Vec<DpLabel> = Vec::with_capacity(v.len());
    for l in v {
        if out.last().is_none_or(|last| l.preference < last.preference) {
            out.push(l);
        }
    }
    out
}

/// The non-dominated points within `bounds` (all of them, with [`Bounds::NONE`]).
pub(crate) fn front_within(graph: &Graph, mission: &Mission, bounds: Bounds) -> Result<Front> {
    check_targets(mission)?;
    let trees = ParetoTrees::compute(graph, mission, bounds.distance);
    front_from_trees(&trees, mission, bounds)
}

/// As [`front_within`], on searches already run (bounded by at least `bounds.distance`).
pub(crate) fn front_from_trees(
    trees: &ParetoTrees,
    mission: &Mission,
    bounds: Bounds,
) -> Result<Front> {
    check_targets(mission)?;
    let targets = &trees.targets;
    let k = targets.len();
    let started = std::time::Instant::now();
    let start_tree = trees.start_tree();
    let pieces = |from: usize, to: NodeId| trees.pieces(from, to);
    let piece_count = trees.piece_count(mission.end);
    let reduction_seconds = trees.seconds;
    let trees = &trees.trees;
    // rest[c][mask * k + j]: least criterion-c cost from target j, having visited `mask`,
    // through the other targets to the end (cheapest pieces, so a lower bound).
    let cheapest = |tree: usize, to: NodeId, c: usize| -> f64 {
        pieces(tree, to)
            .iter()
            .map(|&i| {
                let l = trees[tree].labels[i as usize];
                if c == 0 {
                    l.distance
                } else {
                    l.preference
                }
            })
            .fold(f64::INFINITY, f64::min)
    };
    let full_mask = if k == 0 { 0 } else { (1usize << k) - 1 };
    let mut rest = vec![vec![f64::INFINITY; (full_mask + 1) * k.max(1)]; 2];
    for (c, rest_c) in rest.iter_mut().enumerate() {
        for mask in (1..=full_mask).rev() {
            for j in (0..k).filter(|j| mask & (1 << j) != 0) {
                rest_c[mask * k + j] = if mask == full_mask {
                    cheapest(j, mission.end, c)
                } else {
                    (0..k)
                        .filter(|t| mask & (1 << t) == 0)
                        .map(|t| cheapest(j, targets[t], c) + rest_c[(mask | (1 << t)) * k + t])
                        .fold(f64::INFINITY, f64::min)
                };
            }
        }
    }
    let within = |mask: usize, t: usize, d: f64, p: f64| {
        d + rest[0][mask * k + t] <= bounds.distance
            && p + rest[1][mask * k + t] <= bounds.preference
    };

    let full = full_mask;
    let mut states: Vec<Vec<DpLabel>> = vec![Vec::new(); (full + 1) * k.max(1)];
    for mask in 1..=full {
        for t in (0..k).filter(|t| mask & (1 << t) != 0) {
            let prev_mask = mask ^ (1 << t);
            let mut cand = Vec::new();
            let mut extend = |prev: u8, prev_label: u32, d0: f64, p0: f64, tree: usize| {
                for &pi in pieces(tree, targets[t]) {
                    let l = trees[tree].labels[pi as usize];
                    let (d, p) = (d0 + l.distance, p0 + l.preference);
                    if within(mask, t, d, p) {
                        cand.push(DpLabel {
                            distance: d,
                            preference: p,
                            prev,
                            prev_label,
                            piece: pi,
                        });
                    }
                }
            };
            if prev_mask == 0 {
                extend(u8::MAX, 0, 0.0, 0.0, start_tree);
            } else {
                for j in (0..k).filter(|j| prev_mask & (1 << j) != 0) {
                    for (li, l) in states[prev_mask * k + j].iter().enumerate() {
                        extend(j as u8, li as u32, l.distance, l.preference, j);
                    }
                }
            }
            states[mask * k + t] = pareto_filter(cand);
        }
    }
    // Last leg to the end.
    let mut finals: Vec<(DpLabel, u8)> = Vec::new();
    let to_end =
        |last: u8, prev_label: u32, d0: f64, p0: f64, tree: usize, out: &mut Vec<(DpLabel, u8)>| {
            for &pi in pieces(tree, mission.end) {
                let l = trees[tree].labels[pi as usize];
                let (d, p) = (d0 + l.distance, p0 + l.preference);
                if d <= bounds.distance && p <= bounds.preference {
                    out.push((
                        DpLabel {
                            distance: d,
                            preference: p,
                            prev: last,
                            prev_label,
                            piece: pi,
                        },
                        last,
                    ));
                }
            }
        };
    if k == 0 {
        to_end(u8::MAX, 0, 0.0, 0.0, start_tree, &mut finals);
    } else {
        for j in 0..k {
            for (li, l) in states[full * k + j].iter().enumerate() {
                to_end(j as u8, li as u32, l.distance, l.preference, j, &mut finals);
            }
        }
    }
    let kept = pareto_filter(finals.iter().map(|f| f.0).collect());
    let tree_of = |prev: u8| {
        if prev == u8::MAX {
            start_tree
        } else {
            prev as usize
        }
    };
    let points = kept
        .iter()
        .map(|fl| {
            // Walk back: the last piece into the end, then each target's piece.
            let mut legs: Vec<Vec<NodeId>> = vec![trees[tree_of(fl.prev)].path(fl.piece)];
            let (mut mask, mut at, mut li) = (full, fl.prev, fl.prev_label);
            while at != u8::MAX {
                let l = states[mask * k + at as usize][li as usize];
                legs.push(trees[tree_of(l.prev)].path(l.piece));
                mask ^= 1 << at;
                at = l.prev;
                li = l.prev_label;
            }
            legs.reverse();
            let mut walk = vec![mission.start];
            for leg in legs {
                walk.extend_from_slice(&leg[1..]);
            }
            FrontPoint {
                distance: fl.distance,
                preference: fl.preference,
                walk,
            }
        })
        .collect();
    Ok(Front {
        points,
        reduction_seconds,
        dp_seconds: started.elapsed().as_secs_f64(),
        pieces: piece_count,
    })
}

/// The Pareto engine: a front restricted by a distance cap that cannot exclude the answer,
/// then the objective's point on it.
pub(crate) fn solve_pareto(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    mut cache: Option<&mut PieceCache>,
    report: &mut SolveReport,
) -> Result<()> {
    let started = Instant::now();
    let mut reused = None;
    // With a cache, unbounded searches (reusable later); without, bounded ones (faster).
    let mut front_within = |b: Bounds| -> Result<Front> {
        match cache.as_deref_mut() {
            Some(c) => {
                let trees = ParetoTrees::cached(graph, mission, c);
                reused = Some(trees.reused);
                front_from_trees(&trees, mission, b)
            }
            None => front_within(graph, mission, b),
        }
    };
    // The scalar DP's answers bound the point sought in both criteria.
    let unreachable =
        || Error::Internal("a terminal is unreachable after the reachability check".into());
    let lex_optimum = || -> Result<(f64, f64)> {
        scalar_dp(graph, mission, Objective::Distance)?
            .map(|a| (a.distance, a.preference))
            .ok_or_else(unreachable)
    };
    let bounds = |d: f64, p: f64| Bounds {
        distance: with_slack(d),
        preference: with_slack(p),
    };
    let mut stages = Vec::new();
    let (point, caps) = match settings.objective {
        Objective::Distance => {
            let (d, p) = lex_optimum()?;
            let front = front_within(bounds(d, p))?;
            report.reduction_seconds = Some(front.reduction_seconds);
            let p = front.shortest().cloned();
            stages.push(exact_stage("distance", d, started.elapsed().as_secs_f64()));
            (p, Requirements::default())
        }
        Objective::Lex { eps } => {
            let (d, p) = lex_optimum()?;
            let cap = with_slack((1.0 + eps) * d);
            let front = front_within(bounds((1.0 + eps) * d, p))?;
            report.reduction_seconds = Some(front.reduction_seconds);
            let p = front.lex(eps).cloned();
            let secs = started.elapsed().as_secs_f64();
            stages.push(exact_stage("distance", d, secs));
            if let Some(pt) = &p {
                stages.push(exact_stage("preference", pt.preference, secs));
                if eps > 0.0 {
                    stages.push(exact_stage("distance-at-preference", pt.distance, secs));
                }
            }
            let req = Requirements {
                distance_cap: Some(cap),
                ..Requirements::default()
            };
            (p, req)
        }
        Objective::Weighted { lambda } => {
            let w = scalar_dp(graph, mission, settings.objective)?
                .map(|a| a.distance + lambda * a.preference)
                .ok_or_else(unreachable)?;
            // A point of value w has distance at most w and preference at most w / lambda.
            let p_max = if lambda > 0.0 {
                w / lambda
            } else {
                f64::INFINITY
            };
            let front = front_within(bounds(w, p_max))?;
            report.reduction_seconds = Some(front.reduction_seconds);
            let p = front.weighted(lambda).cloned();
            if let Some(pt) = &p {
                let value = pt.distance + lambda * pt.preference;
                stages.push(exact_stage(
                    "weighted",
                    value,
                    started.elapsed().as_secs_f64(),
                ));
            }
            (p, Requirements::default())
        }
        Objective::Probe => {
            let reference = match settings.probe {
                Probe::Ordered => Some(
                    scalar_dp(graph, mission, Objective::Distance)?
                        .ok_or_else(unreachable)?
                        .walk,
                ),
                _ => None,
            };
            let (probe, r) = probe_stage(graph, mission, settings.probe, reference.as_deref())?;
            stages.push(r);
            // The probe walk itself has preference P0: the answer is no longer than it.
            let front = front_within(bounds(probe.distance, probe.preference))?;
            report.reduction_seconds = Some(front.reduction_seconds);
            let p = front.within_preference(probe.preference).cloned();
            let secs = started.elapsed().as_secs_f64();
            if let Some(pt) = &p {
                stages.push(exact_stage("distance", pt.distance, secs));
                stages.push(exact_stage("preference", pt.preference, secs));
            }
            let req = Requirements {
                preference_cap: Some(with_slack(probe.preference)),
                ..Requirements::default()
            };
            (p, req)
        }
    };
    report.reused_searches = reused;
    let point = point.ok_or_else(|| {
        Error::Internal("the Pareto DP found no walk within a cap that a walk meets".into())
    })?;
    report.plan = Some(validated_plan(
        graph,
        mission,
        point.walk,
        (point.distance, point.preference),
        &caps,
    )?);
    report.objective = stages.last().and_then(|s| s.objective);
    report.stages = stages;
    report.status = SolveStatus::Optimal;
    Ok(())
}
