//! The exact Pareto front by the epsilon-constraint method on the reduced model, for missions
//! with more targets than the Pareto DP takes.
//!
//! Reference: V. Chankong and Y. Y. Haimes, "Multiobjective Decision Making: Theory and
//! Methodology" (1983), the epsilon-constraint method; each step is solved exactly by the
//! reduced engine's branch and cut.

use super::reduced::ReducedRun;
use super::stages::{StageResult, StageSolver};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::mission::Mission;
use crate::planning::front::{Front, FrontPoint};
use crate::planning::model::formulation::{with_slack, Cap, Criterion, StageObjective};
use crate::planning::report::StageStatus;
use crate::planning::settings::SolveSettings;
use std::time::Instant;

/// Relative step by which the epsilon-constraint loop lowers the distance cap below the last
/// point: well above HiGHS's feasibility tolerance (`1e-7`), so the last point is cut off.
const FRONT_STEP: f64 = 1e-6;

/// The exact Pareto front by the epsilon-constraint method on the reduced model, for missions
/// with more targets than the Pareto DP takes: minimise preference subject to
/// `distance <= cap`, then distance at that preference; that is a non-dominated point; lower
/// the cap just below its distance and repeat until no walk is left. Points whose distances
/// differ by less than `1e-9` relative are taken as one (the cap is lowered by that much).
/// Each stage is a branch and cut; a stage stopped by the time limit is an error, since the
/// front would not be exact.
pub(crate) fn front_by_epsilon_constraint(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
) -> Result<Front> {
    let started = Instant::now();
    let deadline = settings.until(started);
    let mut run = ReducedRun::new(graph, mission, settings, deadline, None);
    let mut points: Vec<FrontPoint> = Vec::new();
    let mut cap = f64::INFINITY;
    let mut status = crate::planning::front::FrontStatus::Complete;
    // Some(true): proven; Some(false): no walk; None: out of time (the points so far stand).
    let optimal = |r: &StageResult| -> Result<Option<bool>> {
        match r.report.status {
            StageStatus::Optimal => Ok(Some(true)),
            StageStatus::Infeasible => Ok(Some(false)),
            StageStatus::TimeLimit | StageStatus::MemoryLimit => Ok(None),
            s => Err(Error::Solver(format!(
                "stage '{}' of the front ended {s:?}: the front would not be exact",
                r.report.name
            ))),
        }
    };
    // Why a stage that was not decided stopped.
    let stopped = |r: &StageResult| match r.report.status {
        StageStatus::MemoryLimit => crate::planning::front::FrontStatus::MemoryLimit,
        _ => crate::planning::front::FrontStatus::TimeLimit,
    };
    loop {
        let distance_cap: Vec<Cap> = if cap.is_finite() {
            vec![Cap {
                criterion: Criterion::Distance,
                value: cap,
            }]
        } else {
            vec![]
        };
        let least = run.stage(
            "preference",
            StageObjective::Preference,
            distance_cap.clone(),
        )?;
        match optimal(&least)? {
            Some(true) => {}
            Some(false) => break,
            None => {
                status = stopped(&least);
                break;
            }
        }
        let p = least
            .report
            .objective
            .expect("an optimal stage has a value");
        let mut caps = distance_cap;
        caps.push(Cap {
            criterion: Criterion::Preference,
            value: with_slack(p),
        });
        let shortest = run.stage("distance-at-preference", StageObjective::Distance, caps)?;
        match optimal(&shortest)? {
            Some(true) => {}
            None => {
                status = stopped(&shortest);
                break;
            }
            Some(false) => return Err(Error::Solver(
                "the distance stage of a front point was infeasible after its preference stage found a walk".into(),
            )),
        }
        let s = shortest.solution.expect("an optimal stage has a walk");
        if points
            .last()
            .is_some_and(|last| s.distance >= last.distance)
        {
            return Err(Error::Internal(format!(
                "the epsilon-constraint loop did not move below distance {}",
                s.distance
            )));
        }
        cap = s.distance - FRONT_STEP * s.distance.abs().max(1.0);
        points.push(FrontPoint {
            distance: s.distance,
            preference: s.preference,
            walk: s.walk,
        });
    }
    points.reverse();
    let pieces = run.pareto_piece_count();
    let total = started.elapsed().as_secs_f64();
    Ok(Front {
        status,
        points,
        reduction_seconds: run.reduction_seconds,
        dp_seconds: total - run.reduction_seconds,
        pieces,
    })
}
