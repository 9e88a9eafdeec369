//! The Pareto DP as a planner: the objective's point found on the front of the DP
//! ([`super::pareto_dp`]) within bounds from the scalar DP, and how a DP outcome becomes a
//! front or an error.

use super::pareto_dp::{front_from_trees, front_within, DpOutcome};
use super::probe::probe_stage;
use super::scalar_dp::scalar_dp;
use super::stages::{exact_stage, validated_plan};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::mission::Mission;
use crate::planning::front::{Bounds, Front, FrontPoint, FrontStatus};
use crate::planning::model::formulation::with_slack;
use crate::planning::reduction::lex_trees::LexTrees;
use crate::planning::reduction::pieces::{ParetoTrees, PieceCache};
use crate::planning::report::{SolveReport, SolveStatus, StageReport, StageStatus};
use crate::planning::settings::{Objective, Probe, SolveSettings};
use crate::planning::validation::Requirements;
use std::time::Instant;

/// The front of an outcome (after a time limit, the supported points within `bounds`, with
/// that status), or the memory-limit error for the planner's stages.
pub(crate) fn complete(outcome: DpOutcome, limit: u64, bounds: Bounds) -> Result<Front> {
    match outcome {
        DpOutcome::Complete(f) => Ok(f),
        DpOutcome::TimeLimit { supported } => Ok(Front {
            points: supported
                .into_iter()
                .filter(|p| p.distance <= bounds.distance && p.preference <= bounds.preference)
                .collect(),
            reduction_seconds: 0.0,
            dp_seconds: 0.0,
            pieces: 0,
            status: FrontStatus::TimeLimit,
        }),
        DpOutcome::MemoryLimit {
            bytes: Some(bytes), ..
        } => Err(Error::MemoryLimit { bytes, limit }),
        DpOutcome::MemoryLimit { bytes: None, .. } => Err(Error::PieceMemoryLimit { limit }),
    }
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
    let limit = settings.memory_limit;
    let deadline = settings.until(started);
    let mut timed_out = false;
    // The terminals' trees, shared by the scalar optimum, the supported points and the
    // searches' bounds.
    let lex = LexTrees::new(graph, mission);
    let lex = &lex;
    let mut front_within = |b: Bounds| -> Result<Front> {
        let outcome = match cache.as_deref_mut() {
            Some(c) => {
                let trees = ParetoTrees::cached(graph, mission, c, limit, deadline)?;
                reused = Some(trees.reused);
                front_from_trees(graph, lex, &trees, mission, b, limit, deadline)?
            }
            None => front_within(graph, mission, lex, b, limit, deadline)?,
        };
        let front = complete(outcome, limit, b)?;
        timed_out |= front.status == FrontStatus::TimeLimit;
        Ok(front)
    };
    // The scalar DP's answers bound the point sought in both criteria.
    let unreachable =
        || Error::Internal("a terminal is unreachable after the reachability check".into());
    let lex_optimum = || -> Result<(f64, f64)> {
        lex.shortest_walk()
            .map(|(c, _)| (c.0, c.1))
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
                Probe::Ordered => Some(lex.shortest_walk().ok_or_else(unreachable)?.1.clone()),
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
    let answer = Answer {
        point,
        caps,
        stages,
    };
    record(graph, mission, settings, answer, timed_out, report)
}

/// The point a front gave for the objective, the caps its walk must meet, and the stages'
/// reports.
struct Answer {
    point: Option<FrontPoint>,
    caps: Requirements,
    stages: Vec<StageReport>,
}

/// Writes `answer` into `report`: status (`timed_out`: the DP stopped, so the point is
/// feasible, not proven), the validated plan, objective and bound.
fn record(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    answer: Answer,
    timed_out: bool,
    report: &mut SolveReport,
) -> Result<()> {
    let Answer {
        point,
        caps,
        mut stages,
    } = answer;
    if timed_out {
        // The point read off the supported points is feasible, not proven; the shortest
        // distance (from the scalar DP) is proven for distance and lex.
        let proven_first = matches!(
            settings.objective,
            Objective::Distance | Objective::Lex { .. }
        );
        for (i, s) in stages.iter_mut().enumerate() {
            if i == 0 && proven_first || s.status == StageStatus::Heuristic {
                continue;
            }
            s.status = StageStatus::TimeLimit;
            s.dual_bound = None;
        }
        report.status = SolveStatus::TimeLimit;
        report.notes.push("the time limit ended the Pareto DP: the plan is the best supported point found, not proven optimal".into());
    } else {
        if point.is_none() {
            return Err(Error::Internal(
                "the Pareto DP found no walk within a cap that a walk meets".into(),
            ));
        }
        report.status = SolveStatus::Optimal;
    }
    if let Some(point) = point {
        report.plan = Some(validated_plan(
            graph,
            mission,
            point.walk,
            (point.distance, point.preference),
            &caps,
        )?);
    }
    report.objective = stages.last().and_then(|s| s.objective);
    // The DP is exact: a proven optimum is its own bound (gap 0).
    report.lower_bound = match report.status {
        SolveStatus::Optimal => report.objective,
        _ => None,
    };
    report.stages = stages;
    Ok(())
}
