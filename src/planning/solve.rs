//! The dispatcher: checks a mission, picks the engine (`engines/`) and returns its report;
//! every plan it returns has passed the independent validator.

use super::engines::epsilon_constraint::front_by_epsilon_constraint;
use super::engines::full::MilpRun;
use super::engines::pareto_dp::{front_within, DpOutcome, MAX_TARGETS};
use super::engines::pareto_solve::solve_pareto;
use super::engines::reduced::ReducedRun;
use super::engines::scalar_dp::solve_scalar_dp;
use super::engines::stages::run_stages;
use super::front::{Bounds, Front, FrontStatus};
use super::reduction::lex_trees::LexTrees;
use super::reduction::pieces::PieceCache;
use super::report::{SolveReport, SolveStatus};
use super::settings::{default_memory_limit, CheckedSettings, Engine, SolveSettings};
use super::validation::{validate, Requirements};
use crate::cancel::{CancelToken, Until};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::mission::Mission;
use std::time::{Duration, Instant};

/// Plans a mission. Every returned plan has passed [`validate`].
///
/// ```
/// use agvplan::planning::{solve, Objective, SolveSettings, SolveStatus};
/// let g = agvplan::io::edgelist::parse("s a 1 5\na d 1 5\ns b 2 0\nb d 2 0\n", None).unwrap();
/// let m = agvplan::mission::Mission::new(g.find("s").unwrap(), g.find("d").unwrap(), vec![]);
/// let r = solve(&g, &m, &SolveSettings::default().objective(Objective::Lex { eps: 1.0 })).unwrap();
/// assert_eq!(r.status, SolveStatus::Optimal);
/// let p = r.plan.unwrap();
/// assert_eq!((p.distance, p.preference), (4.0, 0.0)); // within twice the shortest distance
/// ```
pub fn solve(graph: &Graph, mission: &Mission, settings: &SolveSettings) -> Result<SolveReport> {
    let checked = settings.check()?;
    solve_checked(graph, mission, &checked)
}

/// As [`solve`], with settings already checked.
pub fn solve_checked(
    graph: &Graph,
    mission: &Mission,
    checked: &CheckedSettings,
) -> Result<SolveReport> {
    solve_cached(graph, mission, checked, None)
}

/// As [`solve_checked`]; the engines on Pareto pieces (`dp`, `reduced`) take their searches
/// from `cache` where still valid, and store new ones there (see [`PieceCache`]).
pub fn solve_cached(
    graph: &Graph,
    mission: &Mission,
    checked: &CheckedSettings,
    cache: Option<&mut PieceCache>,
) -> Result<SolveReport> {
    let started = Instant::now();
    let until = checked.get().until(started);
    let _running = crate::interrupt::enter();
    if until.cancelled() {
        return Err(Error::Interrupted);
    }
    let outcome = solve_uninterrupted(graph, mission, checked, cache, started, until);
    if !until.cancelled() {
        return outcome;
    }
    // Asked to stop: the best plan found, said to be interrupted (a proven one stays proven);
    // a search that stopped without one has nothing to return.
    let mut report = outcome.map_err(|_| Error::Interrupted)?;
    if report.status == SolveStatus::TimeLimit {
        report.status = SolveStatus::Interrupted;
        report
            .notes
            .push("asked to stop (a cancel token or Ctrl-C): the best walk found by then; its stages say time-limit".into());
    }
    Ok(report)
}

fn solve_uninterrupted(
    graph: &Graph,
    mission: &Mission,
    checked: &CheckedSettings,
    cache: Option<&mut PieceCache>,
    started: Instant,
    deadline: Until,
) -> Result<SolveReport> {
    let settings = checked.get();
    check_mission(graph, mission)?;
    if settings.objective.needs_preferences() {
        require_preferences(graph, &format!("objective {}", settings.objective.name()))?;
    }
    let mut report = SolveReport::new(settings.objective, settings.engine);
    if let Some(v) = mission.unreachable_node(graph) {
        let role = if mission.mandatory.contains(&v) {
            "mandatory node"
        } else {
            "end"
        };
        report.infeasible_reason = Some(format!(
            "{role} '{}' is not reachable from the start '{}'",
            graph.label(v),
            graph.label(mission.start)
        ));
        report.solve_seconds = started.elapsed().as_secs_f64();
        return Ok(report);
    }
    report.engine = settings.resolved_engine(mission.targets().count());
    if settings.engine == Engine::Auto {
        report.notes.push(match report.engine {
            Engine::Full => "engine auto: a pass limit is set, so the full-graph MILP runs (the engines on Pareto pieces are exact only without one)".into(),
            Engine::Reduced => format!(
                "engine auto: more than {} mandatory nodes, so the reduced MILP runs",
                SolveSettings::AUTO_DP_MAX_TARGETS
            ),
            _ => format!(
                "engine auto: at most {} mandatory nodes and no pass limit, so the Pareto DP runs",
                SolveSettings::AUTO_DP_MAX_TARGETS
            ),
        });
    }
    match report.engine {
        Engine::ScalarDp => solve_scalar_dp(graph, mission, settings, &mut report)?,
        Engine::Dp => {
            let mut cache = cache;
            match solve_pareto(graph, mission, settings, cache.as_deref_mut(), &mut report) {
                // Auto keeps within the memory budget by switching to the reduced MILP.
                Err(e @ (Error::MemoryLimit { .. } | Error::PieceMemoryLimit { .. }))
                    if settings.engine == Engine::Auto =>
                {
                    let limit = crate::display::bytes(settings.memory_limit);
                    report.notes.push(match e {
                        Error::MemoryLimit { bytes, .. } => format!(
                            "the Pareto DP would hold {}, over the {limit} memory limit: the reduced MILP ran instead",
                            crate::display::bytes(bytes)
                        ),
                        _ => format!(
                            "the Pareto DP's searches between terminals would hold more than the {limit} memory limit: the reduced MILP ran instead"
                        ),
                    });
                    report.engine = Engine::Reduced;
                    report.stages.clear();
                    reduced_or_full(graph, mission, settings, deadline, cache, &mut report)?;
                }
                other => other?,
            }
        }
        Engine::Reduced => reduced_or_full(graph, mission, settings, deadline, cache, &mut report)?,
        Engine::Full | Engine::Auto => run_full(graph, mission, settings, deadline, &mut report)?,
    }
    drop_subdivision_detours(graph, mission, &mut report)?;
    report.solve_seconds = started.elapsed().as_secs_f64();
    Ok(report)
}

/// A plan's detours into a parallel edge and straight back (possible only where they cost
/// nothing the objective counts) removed, its costs summed again and the walk validated again:
/// the walk then prints as it runs.
fn drop_subdivision_detours(
    graph: &Graph,
    mission: &Mission,
    report: &mut SolveReport,
) -> Result<()> {
    let Some(plan) = report.plan.as_mut() else {
        return Ok(());
    };
    if !graph.has_subdivisions() {
        return Ok(());
    }
    let walk = graph.without_subdivision_detours(&plan.walk);
    if walk.len() == plan.walk.len() {
        return Ok(());
    }
    let (distance, preference) = graph
        .walk_costs(&walk)
        .ok_or_else(|| Error::Internal("a walk without its detours left the graph".into()))?;
    validate(
        graph,
        mission,
        &walk,
        Some((distance, preference)),
        &Requirements::default(),
    )
    .map_err(Error::Validation)?;
    *plan = super::report::Plan {
        walk,
        distance,
        preference,
    };
    Ok(())
}

/// The reduced MILP; under `auto`, the full MILP instead when the Pareto searches between
/// terminals would not fit in the memory limit (the full MILP needs none).
fn reduced_or_full(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    deadline: Until,
    cache: Option<&mut PieceCache>,
    report: &mut SolveReport,
) -> Result<()> {
    let mut run = ReducedRun::new(graph, mission, settings, deadline, cache);
    match run_stages(&mut run, graph, mission, settings, report) {
        Err(Error::PieceMemoryLimit { limit }) if settings.engine == Engine::Auto => {
            report.notes.push(format!(
                "the Pareto searches between terminals would hold more than the {} memory limit: the full MILP ran instead",
                crate::display::bytes(limit)
            ));
            report.engine = Engine::Full;
            report.stages.clear();
            run_full(graph, mission, settings, deadline, report)
        }
        other => {
            other?;
            report.reduction_seconds = Some(run.reduction_seconds);
            report.reused_searches = Some(run.reused_searches);
            Ok(())
        }
    }
}

/// The full MILP on the whole graph.
fn run_full(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    deadline: Until,
    report: &mut SolveReport,
) -> Result<()> {
    let mut run = MilpRun::new(graph, mission, settings, deadline);
    run_stages(&mut run, graph, mission, settings, report)
}

/// An error naming the first edge without a preference, for `what` that needs them all.
fn require_preferences(graph: &Graph, what: &str) -> Result<()> {
    match graph
        .edge_ids()
        .find(|&e| graph.edge(e).preference.is_none())
    {
        Some(e) => {
            let (u, v) = graph.endpoints(e);
            Err(Error::InvalidGraph(format!(
                "{what} needs a preference on every edge; edge {}-{} has none",
                graph.label(u),
                graph.label(v)
            )))
        }
        None => Ok(()),
    }
}

fn check_mission(graph: &Graph, mission: &Mission) -> Result<()> {
    let n = graph.node_count();
    if n == 0 {
        return Err(Error::InvalidGraph("the graph is empty".into()));
    }
    let bad = std::iter::once(mission.start)
        .chain(std::iter::once(mission.end))
        .chain(mission.mandatory.iter().copied())
        .find(|v| v.index() >= n);
    match bad {
        Some(v) => Err(Error::InvalidMission(format!(
            "node index {} is not in the graph ({n} nodes)",
            v.index()
        ))),
        None => Ok(()),
    }
}

/// How [`pareto_front_by`] computes the front.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrontMethod {
    /// The Pareto DP up to its target limit (16 mandatory nodes besides the start), the
    /// epsilon-constraint method above.
    #[default]
    Auto,
    /// The Pareto DP: terminal reduction and a bi-objective Held-Karp DP.
    Dp,
    /// The epsilon-constraint method on the reduced model (branch and cut per point).
    EpsilonConstraint,
}

/// The exact Pareto front of a mission (no pass limit), every walk validated; as
/// [`pareto_front_by`] with [`FrontMethod::Auto`].
///
/// ```
/// use agvplan::planning::pareto_front;
/// let g = agvplan::io::edgelist::parse("s a 1 5\na d 1 5\ns b 2 0\nb d 2 0\n", None).unwrap();
/// let m = agvplan::mission::Mission::new(g.find("s").unwrap(), g.find("d").unwrap(), vec![]);
/// let front = pareto_front(&g, &m).unwrap();
/// let points: Vec<(f64, f64)> = front.points.iter().map(|p| (p.distance, p.preference)).collect();
/// assert_eq!(points, vec![(2.0, 10.0), (4.0, 0.0)]);
/// ```
pub fn pareto_front(graph: &Graph, mission: &Mission) -> Result<Front> {
    pareto_front_by(graph, mission, FrontMethod::Auto)
}

/// The exact Pareto front of a mission (no pass limit) by the chosen method, every walk
/// validated, within the default memory budget.
pub fn pareto_front_by(graph: &Graph, mission: &Mission, method: FrontMethod) -> Result<Front> {
    pareto_front_with(graph, mission, method, default_memory_limit())
}

/// As [`pareto_front_by`] within `memory_limit` bytes for the DP's searches and labels. When
/// the DP would outgrow it, the front holds the supported points only (each exact) and its
/// status says so ([`FrontStatus::MemoryLimit`], with [`Front::gaps`] bounding what is
/// missing).
pub fn pareto_front_with(
    graph: &Graph,
    mission: &Mission,
    method: FrontMethod,
    memory_limit: u64,
) -> Result<Front> {
    pareto_front_within(graph, mission, method, memory_limit, None, None)
}

/// As [`pareto_front_with`], stopping after `time_limit` seconds (reading aside): then the
/// front holds the points proven by then, each exact and non-dominated, and its status is
/// [`FrontStatus::TimeLimit`] (the DP's supported points; the epsilon-constraint loop's points
/// from the least-preference end).
pub fn pareto_front_within(
    graph: &Graph,
    mission: &Mission,
    method: FrontMethod,
    memory_limit: u64,
    time_limit: Option<f64>,
    cancel: Option<CancelToken>,
) -> Result<Front> {
    let started = Instant::now();
    let at = time_limit.map(|t| started + Duration::from_secs_f64(t.max(0.0)));
    let until = Until::new(at, cancel);
    crate::interrupt::guarded(until, || {
        front_uninterrupted(graph, mission, method, memory_limit, started, until)
    })
}

fn front_uninterrupted(
    graph: &Graph,
    mission: &Mission,
    method: FrontMethod,
    memory_limit: u64,
    started: Instant,
    deadline: Until,
) -> Result<Front> {
    check_mission(graph, mission)?;
    require_preferences(graph, "a Pareto front")?;
    if let Some(v) = mission.unreachable_node(graph) {
        return Err(Error::InvalidMission(format!(
            "node '{}' is not reachable from the start '{}'",
            graph.label(v),
            graph.label(mission.start)
        )));
    }
    let use_dp = match method {
        FrontMethod::Auto => mission.targets().count() <= MAX_TARGETS,
        FrontMethod::Dp => true,
        FrontMethod::EpsilonConstraint => false,
    };
    let front = if use_dp {
        let lex = LexTrees::new(graph, mission);
        match front_within(graph, mission, &lex, Bounds::NONE, memory_limit, deadline)? {
            DpOutcome::Complete(front) => front,
            DpOutcome::TimeLimit { supported } => Front {
                points: supported,
                reduction_seconds: 0.0,
                dp_seconds: started.elapsed().as_secs_f64(),
                pieces: 0,
                status: FrontStatus::TimeLimit,
            },
            DpOutcome::MemoryLimit { supported, .. } => Front {
                points: supported,
                reduction_seconds: 0.0,
                dp_seconds: 0.0,
                pieces: 0,
                status: FrontStatus::MemoryLimit,
            },
        }
    } else {
        let left = deadline
            .at()
            .map(|d| d.saturating_duration_since(Instant::now()));
        let settings = SolveSettings::default()
            .lp_bound(crate::planning::LpBound::Never)
            .time_limit(left.map(|l| l.as_secs_f64()))
            .cancel(deadline.token());
        front_by_epsilon_constraint(graph, mission, &settings)?
    };
    for p in &front.points {
        validate(
            graph,
            mission,
            &p.walk,
            Some((p.distance, p.preference)),
            &Requirements::default(),
        )
        .map_err(Error::Validation)?;
    }
    Ok(front)
}
