//! The stage contract every MILP-style engine meets, and the stage runner: the stages each
//! objective runs (distance; lex: distance, preference under a distance cap, distance at that
//! preference; probe: the probe walk, distance under its preference, preference at that
//! distance; weighted), then the validation of the best plan.

use super::probe::probe_stage;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::model::formulation::{with_slack, Cap, Criterion, StageObjective};
use crate::planning::report::{Plan, SolveReport, SolveStatus, StageReport, StageStatus};
use crate::planning::settings::{Objective, Probe, SolveSettings};
use crate::planning::validation::{validate, Recomputed, Requirements};

/// The best solution of a MILP stage, as a walk with the model's costs for it.
pub(crate) struct StageSolution {
    pub(crate) walk: Vec<NodeId>,
    pub(crate) distance: f64,
    pub(crate) preference: f64,
}

/// What one stage returns: its report and, if it found one, its best walk.
pub(crate) struct StageResult {
    pub(crate) report: StageReport,
    pub(crate) solution: Option<StageSolution>,
}

/// An engine that solves one stage at a time: minimise `objective` subject to `caps`.
pub(crate) trait StageSolver {
    fn stage(
        &mut self,
        name: &str,
        objective: StageObjective,
        caps: Vec<Cap>,
    ) -> Result<StageResult>;
}

/// Runs the stages of the objective on `solver`, then keeps and validates the best plan.
pub(crate) fn run_stages(
    solver: &mut dyn StageSolver,
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    report: &mut SolveReport,
) -> Result<()> {
    let cap = |criterion, value| {
        vec![Cap {
            criterion,
            value: with_slack(value),
        }]
    };
    // Costs of a stage's walk, if it found one; the stage is kept either way.
    let mut stages: Vec<StageResult> = Vec::new();
    let mut push = |r: StageResult| {
        let costs = r.solution.as_ref().map(|s| (s.distance, s.preference));
        stages.push(r);
        costs
    };
    match settings.objective {
        Objective::Distance => {
            push(solver.stage("distance", StageObjective::Distance, vec![])?);
        }
        Objective::Weighted { lambda } => {
            push(solver.stage("weighted", StageObjective::Weighted(lambda), vec![])?);
        }
        Objective::Lex { eps } => {
            if let Some((d, _)) =
                push(solver.stage("distance", StageObjective::Distance, vec![])?)
            {
                let caps = cap(Criterion::Distance, (1.0 + eps) * d);
                let s2 = solver.stage("preference", StageObjective::Preference, caps)?;
                if let (Some((_, p)), true) = (push(s2), eps > 0.0) {
                    let caps = cap(Criterion::Preference, p);
                    push(solver.stage("distance-at-preference", StageObjective::Distance, caps)?);
                }
            }
        }
        Objective::Probe => {
            // The probe's costs (P0 and its walk's distance), from a probe walk (a stage report
            // of its own) or from an exact stage of the solver (already pushed).
            let exact_by_dp = settings.max_passes.is_none()
                && mission.targets().count() <= crate::algo::held_karp::MAX_TARGETS;
            let probe: Option<(Recomputed, Option<StageReport>)> = match settings.probe {
                Probe::Greedy => {
                    let (c, r) = probe_stage(graph, mission, Probe::Greedy, None)?;
                    Some((c, Some(r)))
                }
                Probe::Exact if exact_by_dp => {
                    let (c, r) = probe_stage(graph, mission, Probe::Exact, None)?;
                    Some((c, Some(r)))
                }
                Probe::Ordered => {
                    let s0 = solver.stage("pco-order", StageObjective::Distance, vec![])?;
                    let reference = s0.solution.as_ref().map(|s| s.walk.clone());
                    push(s0);
                    match reference {
                        Some(w) => {
                            let (c, r) = probe_stage(graph, mission, Probe::Ordered, Some(&w))?;
                            Some((c, Some(r)))
                        }
                        None => None,
                    }
                }
                Probe::Exact => {
                    let s0 = solver.stage("probe-exact", StageObjective::Preference, vec![])?;
                    let costs = s0.solution.as_ref().map(|s| Recomputed {
                        distance: s.distance,
                        preference: s.preference,
                    });
                    push(s0);
                    costs.map(|c| (c, None))
                }
            };
            let Some((probe, probe_report)) = probe else {
                return finish_stages(graph, mission, settings, stages, report);
            };
            if let Some(r) = probe_report {
                push(StageResult {
                    report: r,
                    solution: None,
                });
            }
            let mut caps = cap(Criterion::Preference, probe.preference);
            if settings.max_passes.is_none() {
                // The probe walk meets the preference cap, so the optimum is no longer than it
                // (with a pass limit the probe walk may break the limit, and so not bound it).
                caps.extend(cap(Criterion::Distance, probe.distance));
            }
            let mut s1 = solver.stage("distance", StageObjective::Distance, caps)?;
            if s1.report.status == StageStatus::Infeasible && settings.max_passes.is_some() {
                report.notes.push("no walk within the pass limit is as good by preference as the probe walk (which breaks the limit): distance is minimised without the probe's cap".into());
                s1 = solver.stage("distance-uncapped", StageObjective::Distance, vec![])?;
            }
            if let Some((d, _)) = push(s1) {
                let caps = cap(Criterion::Distance, d);
                push(solver.stage("preference", StageObjective::Preference, caps)?);
            }
        }
    }
    finish_stages(graph, mission, settings, stages, report)
}

/// Checks the stages' statuses, validates the best stage's walk and fills `report`.
fn finish_stages(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    stages: Vec<StageResult>,
    report: &mut SolveReport,
) -> Result<()> {
    let milp_stages: Vec<&StageResult> = stages
        .iter()
        .filter(|s| s.report.status != StageStatus::Heuristic)
        .collect();
    let first = milp_stages.first().expect("at least one MILP stage");
    // A later stage is always feasible: the previous stage's walk satisfies its caps.
    if let Some(late) = milp_stages[1..]
        .iter()
        .find(|s| s.report.status == StageStatus::Infeasible)
    {
        return Err(Error::Solver(format!(
            "stage '{}' was reported infeasible, but the previous stage's walk satisfies it",
            late.report.name
        )));
    }
    if first.report.status == StageStatus::Infeasible {
        report.status = SolveStatus::Infeasible;
        report.infeasible_reason = Some(match settings.max_passes {
            Some(n) => {
                format!("no walk visits every mandatory node with at most {n} passes per node")
            }
            None => "the MILP is infeasible".into(),
        });
    } else {
        let all_optimal = milp_stages
            .iter()
            .all(|s| s.report.status == StageStatus::Optimal);
        let memory_limited = milp_stages
            .iter()
            .any(|s| s.report.status == StageStatus::MemoryLimit);
        report.status = if all_optimal {
            SolveStatus::Optimal
        } else if memory_limited {
            report.notes.push(format!(
                "the branch and cut reached the memory limit ({}): the plan is its best walk, not proven optimal (raise --memory-limit)",
                crate::display::bytes(settings.memory_limit)
            ));
            SolveStatus::MemoryLimit
        } else {
            SolveStatus::TimeLimit
        };
        if let Some(best) = stages.iter().rev().find(|s| s.solution.is_some()) {
            let sol = best.solution.as_ref().expect("found with a solution");
            let mut req = Requirements {
                max_passes: settings.max_passes,
                ..Requirements::default()
            };
            for cap in &best.report.caps {
                match cap.criterion {
                    Criterion::Distance => req.distance_cap = Some(cap.value),
                    Criterion::Preference => req.preference_cap = Some(cap.value),
                }
            }
            report.plan = Some(validated_plan(
                graph,
                mission,
                sol.walk.clone(),
                (sol.distance, sol.preference),
                &req,
            )?);
            report.objective = best.report.objective;
            report.lower_bound = proven_bound(&best.report);
            report.lp_bound = crate::planning::report::LpBoundSummary::of(&best.report);
            if !std::ptr::eq(best, *milp_stages.last().expect("non-empty")) {
                report.notes.push(format!(
                    "the last stage found no solution; the plan is that of stage '{}'",
                    best.report.name
                ));
            }
        }
    }
    report.stages = stages.into_iter().map(|s| s.report).collect();
    Ok(())
}

/// The best proven lower bound on a stage's objective: the objective when the stage is proven
/// optimal, else the better of the search's dual bound and the LP bound (each at most the
/// objective).
fn proven_bound(stage: &StageReport) -> Option<f64> {
    if stage.status == StageStatus::Optimal {
        return stage.objective;
    }
    let best = [stage.dual_bound, stage.lp_bound]
        .into_iter()
        .flatten()
        .filter(|b| b.is_finite())
        .reduce(f64::max)?;
    Some(stage.objective.map_or(best, |o| best.min(o)))
}

/// Validates a walk and turns it into a plan; a failure is a bug.
pub(crate) fn validated_plan(
    graph: &Graph,
    mission: &Mission,
    walk: Vec<NodeId>,
    reported: (f64, f64),
    req: &Requirements,
) -> Result<Plan> {
    let costs = validate(graph, mission, &walk, Some(reported), req).map_err(Error::Validation)?;
    Ok(Plan {
        walk,
        distance: costs.distance,
        preference: costs.preference,
    })
}

/// A stage of an exact DP: optimal, with its value as the bound.
pub(crate) fn exact_stage(name: &str, value: f64, seconds: f64) -> StageReport {
    let mut r = StageReport::new(name);
    r.status = StageStatus::Optimal;
    r.objective = Some(value);
    r.dual_bound = Some(value);
    r.mip_gap = Some(0.0);
    r.seconds = seconds;
    r
}
