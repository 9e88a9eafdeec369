//! The exact cross-check engine, independent of the MILP: shortest paths between terminals
//! (Dijkstra) and Held-Karp over the mandatory set.
//!
//! Exact when there is no pass limit: cut an optimal walk at the first visit of each mandatory
//! node; each piece can be replaced by a shortest path between its ends without making the walk
//! worse. For `distance` and `lex` (eps 0) the costs are lexicographic pairs (distance,
//! preference); for `weighted`, the scalar `distance + lambda * preference`.

use super::stages::{exact_stage, validated_plan};
use crate::algo::held_karp::{terminal_walk, MAX_TARGETS};
use crate::algo::Lex;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::report::{SolveReport, SolveStatus, StageReport};
use crate::planning::settings::Objective;
use crate::planning::settings::SolveSettings;
use crate::planning::validation::Requirements;
use std::time::Instant;

/// The DP engine's answer before validation: a walk, the engine's own cost sums, stage reports.
pub(crate) struct DpAnswer {
    pub(crate) walk: Vec<NodeId>,
    pub(crate) distance: f64,
    pub(crate) preference: f64,
    pub(crate) stages: Vec<StageReport>,
}

/// Solves with the DP engine; `Ok(None)` when some terminal is unreachable.
pub(crate) fn scalar_dp(
    graph: &Graph,
    mission: &Mission,
    objective: Objective,
) -> Result<Option<DpAnswer>> {
    let k = mission.targets().count();
    if k > MAX_TARGETS {
        return Err(Error::setting(
            "engine",
            format!("the scalar-dp engine handles at most {MAX_TARGETS} mandatory nodes besides the start, got {k}"),
        ));
    }
    let started = Instant::now();
    let sums = |walk: &[NodeId]| graph.walk_costs(walk).expect("dp walks follow edges");
    let finish = |name: &str, value: f64| exact_stage(name, value, started.elapsed().as_secs_f64());
    let answer = match objective {
        Objective::Distance | Objective::Lex { .. } => {
            let Some((cost, walk)) = terminal_walk(graph, mission, |e| {
                Lex(graph.distance(e), graph.preference(e))
            }) else {
                return Ok(None);
            };
            let mut stages = vec![finish("distance", cost.0)];
            if matches!(objective, Objective::Lex { .. }) {
                stages.push(finish("preference", cost.1));
            }
            DpAnswer {
                walk,
                distance: cost.0,
                preference: cost.1,
                stages,
            }
        }
        Objective::Weighted { lambda } => {
            let Some((cost, walk)) = terminal_walk(graph, mission, |e| {
                graph.distance(e) + lambda * graph.preference(e)
            }) else {
                return Ok(None);
            };
            let (distance, preference) = sums(&walk);
            DpAnswer {
                walk,
                distance,
                preference,
                stages: vec![finish("weighted", cost)],
            }
        }
        Objective::Probe => {
            return Err(Error::Internal(
                "the scalar DP was asked for the probe objective, which settings refuse".into(),
            ))
        }
    };
    Ok(Some(answer))
}

/// The scalar-dp engine: [`scalar_dp`], then validation.
pub(crate) fn solve_scalar_dp(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    report: &mut SolveReport,
) -> Result<()> {
    let Some(answer) = scalar_dp(graph, mission, settings.objective)? else {
        report.infeasible_reason = Some("a terminal is unreachable".into());
        return Ok(());
    };
    let plan = validated_plan(
        graph,
        mission,
        answer.walk,
        (answer.distance, answer.preference),
        &Requirements::default(),
    )?;
    report.objective = answer.stages.last().and_then(|s| s.objective);
    // Held-Karp is exact: the optimum is its own bound.
    report.lower_bound = report.objective;
    report.stages = answer.stages;
    report.status = SolveStatus::Optimal;
    report.plan = Some(plan);
    Ok(())
}
