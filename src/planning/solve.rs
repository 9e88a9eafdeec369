//! Solve strategies: the stages each objective runs, on the MILP or the DP engine, and the
//! validation every returned plan passes.

use super::dp;
use super::formulation::{
    Cap, CompiledModel, Connectivity, Criterion, FlowFormulation, StageObjective,
};
use super::milp::{self, MilpSettings, MilpStatus};
use super::pieces::{ParetoTrees, PieceCache};
use super::probe::probe_walk;
use super::reduced::ReducedRun;
use super::relaxation::lp_relaxation;
use super::report::{Plan, SolveReport, SolveStatus, StageReport, StageStatus};
use super::settings::{CheckedSettings, ConnectivityChoice, Engine, Objective, SolveSettings};
use super::validation::{validate, Requirements};
use super::walk::{arc_counts, extract_walk};
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use petgraph::unionfind::UnionFind;
use std::time::{Duration, Instant};

/// Relative slack added to a cap taken from a previous stage's optimum, so that float
/// summation order cannot cut off that optimum.
const CAP_SLACK: f64 = 1e-9;

pub(crate) fn with_slack(v: f64) -> f64 {
    v + CAP_SLACK * v.abs().max(1.0)
}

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
    let settings = checked.get();
    let started = Instant::now();
    check_mission(graph, mission)?;
    if settings.objective.needs_preferences() {
        require_preferences(graph, &format!("objective {}", settings.objective.name()))?;
    }
    let mut report = SolveReport {
        status: SolveStatus::Infeasible,
        objective_kind: settings.objective,
        engine: settings.engine,
        plan: None,
        objective: None,
        lower_bound: None,
        stages: Vec::new(),
        infeasible_reason: None,
        notes: Vec::new(),
        reduction_seconds: None,
        reused_searches: None,
        solve_seconds: 0.0,
    };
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
    let deadline = settings
        .time_limit
        .map(|t| started + Duration::from_secs_f64(t));
    match report.engine {
        Engine::ScalarDp => solve_dp(graph, mission, settings, &mut report)?,
        Engine::Dp => solve_pareto(graph, mission, settings, cache, &mut report)?,
        Engine::Reduced => {
            let mut run = ReducedRun::new(graph, mission, settings, deadline, cache);
            run_stages(&mut run, graph, mission, settings, &mut report)?;
            report.reduction_seconds = Some(run.reduction_seconds);
            report.reused_searches = Some(run.reused_searches);
        }
        Engine::Full | Engine::Auto => {
            let mut run = MilpRun::new(graph, mission, settings, deadline);
            run_stages(&mut run, graph, mission, settings, &mut report)?
        }
    }
    report.solve_seconds = started.elapsed().as_secs_f64();
    Ok(report)
}

/// An error naming the first edge without a preference, for `what` that needs them all.
fn require_preferences(graph: &Graph, what: &str) -> Result<()> {
    match graph
        .edge_ids()
        .find(|&e| graph.edge(e).preference.is_none())
    {
        Some(e) => {
            let (u, v) = graph.endpoints(e);
            Err(Error::InvalidSetting(format!(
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

/// Validates a walk and turns it into a plan; a failure is a bug.
fn validated_plan(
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

fn solve_dp(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    report: &mut SolveReport,
) -> Result<()> {
    let Some(answer) = dp::solve(graph, mission, settings.objective)? else {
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
    report.lower_bound = None;
    report.stages = answer.stages;
    report.status = SolveStatus::Optimal;
    report.plan = Some(plan);
    Ok(())
}

/// The paper's probe walk (least preference first) as a heuristic stage, with its costs
/// recomputed by the validator.
fn probe_stage(
    graph: &Graph,
    mission: &Mission,
) -> Result<(super::validation::Recomputed, StageReport)> {
    let started = Instant::now();
    let walk = probe_walk(graph, mission)
        .ok_or_else(|| Error::Solver("the probe walk found no path".into()))?;
    let probe = validate(graph, mission, &walk, None, &Requirements::default())
        .map_err(Error::Validation)?;
    let mut r = StageReport::new("probe");
    r.status = StageStatus::Heuristic;
    r.objective = Some(probe.preference);
    r.seconds = started.elapsed().as_secs_f64();
    Ok((probe, r))
}

/// A stage of an exact DP: optimal, with its value as the bound.
fn exact_stage(name: &str, value: f64, seconds: f64) -> StageReport {
    let mut r = StageReport::new(name);
    r.status = StageStatus::Optimal;
    r.objective = Some(value);
    r.dual_bound = Some(value);
    r.mip_gap = Some(0.0);
    r.seconds = seconds;
    r
}

/// The Pareto engine: a front restricted by a distance cap that cannot exclude the answer,
/// then the objective's point on it.
fn solve_pareto(
    graph: &Graph,
    mission: &Mission,
    settings: &SolveSettings,
    mut cache: Option<&mut PieceCache>,
    report: &mut SolveReport,
) -> Result<()> {
    use crate::planning::front::{Bounds, Front};
    let started = Instant::now();
    let mut reused = None;
    // With a cache, unbounded searches (reusable later); without, bounded ones (faster).
    let mut front_within = |b: Bounds| -> Result<Front> {
        match cache.as_deref_mut() {
            Some(c) => {
                let trees = ParetoTrees::cached(graph, mission, c);
                reused = Some(trees.reused);
                Front::from_trees(&trees, mission, b)
            }
            None => Front::compute(graph, mission, b),
        }
    };
    // The scalar DP's answers bound the point sought in both criteria.
    let unreachable = || Error::Solver("a terminal is unreachable".into());
    let lex_optimum = || -> Result<(f64, f64)> {
        dp::solve(graph, mission, Objective::Distance)?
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
            let w = dp::solve(graph, mission, settings.objective)?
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
            let (probe, r) = probe_stage(graph, mission)?;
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
        Error::Solver("the Pareto DP found no walk within a cap that a walk meets".into())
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

/// The best solution of a MILP stage, as a walk with the model's costs for it.
pub(crate) struct StageSolution {
    pub walk: Vec<NodeId>,
    pub distance: f64,
    pub preference: f64,
}

pub(crate) struct StageResult {
    pub report: StageReport,
    pub solution: Option<StageSolution>,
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

struct MilpRun<'a> {
    graph: &'a Graph,
    mission: &'a Mission,
    settings: &'a SolveSettings,
    connectivity: Connectivity,
    deadline: Option<Instant>,
    /// Cut sets found so far (cut rounds); valid for every stage.
    cuts: Vec<Vec<NodeId>>,
}

impl<'a> MilpRun<'a> {
    fn new(
        graph: &'a Graph,
        mission: &'a Mission,
        settings: &'a SolveSettings,
        deadline: Option<Instant>,
    ) -> Self {
        let connectivity = match settings.connectivity {
            ConnectivityChoice::Fixed(c) => c,
            ConnectivityChoice::Auto => {
                if mission.targets().count() <= SolveSettings::MULTI_COMMODITY_MAX_TARGETS {
                    Connectivity::MultiCommodity
                } else {
                    Connectivity::CutRounds
                }
            }
        };
        Self {
            graph,
            mission,
            settings,
            connectivity,
            deadline,
            cuts: Vec::new(),
        }
    }

    fn remaining(&self) -> Option<f64> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64())
    }

    fn compile(&self, objective: StageObjective, caps: &[Cap]) -> CompiledModel {
        FlowFormulation::new(self.graph, self.mission)
            .max_passes(self.settings.max_passes)
            .connectivity(self.connectivity)
            .caps(caps)
            .cuts(&self.cuts)
            .minimise(objective)
    }

    /// Components of the used arcs that do not contain the start but contain a mandatory node.
    fn disconnected_targets(&self, counts: &[u32]) -> Vec<Vec<NodeId>> {
        let n = self.graph.node_count();
        let mut sets = UnionFind::<usize>::new(n);
        let mut used = vec![false; n];
        for (i, &c) in counts.iter().enumerate() {
            if c > 0 {
                let a = self.graph.arc(i);
                used[a.from.index()] = true;
                used[a.to.index()] = true;
                sets.union(a.from.index(), a.to.index());
            }
        }
        let root_s = sets.find_mut(self.mission.start.index());
        // Groups in order of their smallest node, whatever the union-find's roots.
        let mut groups: Vec<(usize, Vec<NodeId>)> = Vec::new();
        for (v, &is_used) in used.iter().enumerate() {
            if is_used {
                let r = sets.find_mut(v);
                if r != root_s {
                    match groups.iter_mut().find(|(root, _)| *root == r) {
                        Some((_, g)) => g.push(NodeId::new(v)),
                        None => groups.push((r, vec![NodeId::new(v)])),
                    }
                }
            }
        }
        let is_target: Vec<bool> = {
            let mut t = vec![false; n];
            for m in self.mission.targets() {
                t[m.index()] = true;
            }
            t
        };
        groups
            .into_iter()
            .map(|(_, g)| g)
            .filter(|g| g.iter().any(|v| is_target[v.index()]))
            .collect()
    }

    /// Cuts violated by the LP relaxation, found by a maximum flow from the start to each
    /// target over the fractional arc values (a flow below 1 gives the violated cut: the minimum
    /// cut's far side), added in rounds until the LP satisfies them all. This gives the integer
    /// rounds the subtour relaxation's bound from the start.
    fn fractional_cuts(&mut self, objective: StageObjective, caps: &[Cap]) -> Result<()> {
        use crate::algo::max_flow::FlowNetwork;
        const MAX_ROUNDS: usize = 500;
        let targets: Vec<NodeId> = self.mission.targets().collect();
        for _ in 0..MAX_ROUNDS {
            if self.remaining().is_some_and(|t| t <= 0.0) {
                break;
            }
            let compiled = self.compile(objective, caps);
            let settings = MilpSettings {
                time_limit: self.remaining(),
                threads: self.settings.threads,
            };
            let lp = milp::solve(&compiled.model.relaxed(), &settings)?;
            let Some(x) = lp.values else { break };
            let x = column_values(&compiled, &x);
            let n = self.graph.node_count();
            let mut net = FlowNetwork::new(n);
            for (i, &v) in x.iter().enumerate() {
                if v > 1e-9 {
                    let a = self.graph.arc(i);
                    net.add_arc(a.from.index(), a.to.index(), v);
                }
            }
            let mut found: Vec<Vec<NodeId>> = Vec::new();
            for &k in &targets {
                // A cut found this round may already separate k.
                if found.iter().any(|c| c.contains(&k)) {
                    continue;
                }
                let (flow, source_side) = net.max_flow(self.mission.start.index(), k.index(), 1.0);
                if flow < 1.0 - 1e-6 {
                    let far: Vec<NodeId> = (0..n)
                        .filter(|&v| !source_side[v])
                        .map(NodeId::new)
                        .collect();
                    if !self.cuts.contains(&far) && !found.contains(&far) {
                        found.push(far);
                    }
                }
            }
            if found.is_empty() {
                break;
            }
            self.cuts.extend(found);
        }
        Ok(())
    }
}

impl StageSolver for MilpRun<'_> {
    fn stage(
        &mut self,
        name: &str,
        objective: StageObjective,
        caps: Vec<Cap>,
    ) -> Result<StageResult> {
        let started = Instant::now();
        let mut report = StageReport::for_stage(name, objective, &caps);
        let mut rounds = 0usize;
        if self.connectivity == Connectivity::LpCutRounds {
            self.fractional_cuts(objective, &caps)?;
        }
        let (compiled, outcome) = loop {
            let compiled = self.compile(objective, &caps);
            let remaining = self.remaining();
            let settings = MilpSettings {
                time_limit: remaining,
                threads: self.settings.threads,
            };
            let outcome = milp::solve(&compiled.model, &settings)?;
            rounds += 1;
            if self.connectivity.uses_cuts() {
                if let Some(x) = &outcome.values {
                    let counts = arc_counts(&column_values(&compiled, x))?;
                    let new_cuts = self.disconnected_targets(&counts);
                    if !new_cuts.is_empty() {
                        self.cuts.extend(new_cuts);
                        if outcome.status == MilpStatus::TimeLimit {
                            // The incumbent is disconnected: no valid walk, stop here.
                            let mut o = outcome;
                            o.values = None;
                            o.objective = None;
                            break (compiled, o);
                        }
                        continue;
                    }
                }
            }
            break (compiled, outcome);
        };
        report.status = outcome.status.into();
        report.objective = outcome.objective;
        report.dual_bound = outcome.dual_bound;
        report.mip_gap = outcome.mip_gap;
        report.columns = Some(compiled.model.columns.len());
        report.rows = Some(compiled.model.rows.len());
        if self.connectivity.uses_cuts() {
            report.cut_rounds = Some(rounds);
        }
        if self.settings.lp_bound && outcome.status != MilpStatus::Infeasible {
            let lp_started = Instant::now();
            let lp = lp_relaxation(&compiled.model, self.remaining())?;
            report.lp_bound = lp.bound().map(|b| b.value);
            report.lp_seconds = Some(lp_started.elapsed().as_secs_f64());
        }
        let solution = match outcome.values {
            None => None,
            Some(values) => {
                let counts = arc_counts(&column_values(&compiled, &values))?;
                let walk = extract_walk(self.graph, self.mission.start, self.mission.end, &counts)?;
                let kept = |costs: &dyn Fn(crate::graph::EdgeId) -> f64| -> f64 {
                    walk.arcs.iter().map(|a| costs(a.edge)).sum()
                };
                let distance = kept(&|e| self.graph.distance(e));
                let preference = kept(&|e| self.graph.preference(e));
                if walk.dropped_arcs == 0 {
                    // Without dropped cycles, the walk's costs must equal the MILP's.
                    let d_milp = compiled.distance.eval(&values);
                    if (d_milp - distance).abs() > 1e-6 * distance.abs().max(1.0) {
                        return Err(Error::Validation(format!(
                            "MILP distance {d_milp} differs from its walk's {distance}"
                        )));
                    }
                }
                Some(StageSolution {
                    walk: walk.nodes,
                    distance,
                    preference,
                })
            }
        };
        report.seconds = started.elapsed().as_secs_f64();
        Ok(StageResult { report, solution })
    }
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
            let (probe, r) = probe_stage(graph, mission)?;
            push(StageResult {
                report: r,
                solution: None,
            });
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
        report.status = if all_optimal {
            SolveStatus::Optimal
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
            report.lower_bound = best.report.lp_bound;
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

/// Values of the arc columns, in dense arc order.
fn column_values(compiled: &CompiledModel, x: &[f64]) -> Vec<f64> {
    compiled.arc_cols.iter().map(|c| x[c.0]).collect()
}

/// The exact Pareto front of a mission (no pass limit), every walk validated: by the Pareto
/// DP up to [`crate::planning::front::MAX_TARGETS`] targets, by the epsilon-constraint method
/// on the reduced model above.
pub fn pareto_front(graph: &Graph, mission: &Mission) -> Result<crate::planning::front::Front> {
    use crate::planning::front::{Bounds, Front};
    check_mission(graph, mission)?;
    require_preferences(graph, "a Pareto front")?;
    if let Some(v) = mission.unreachable_node(graph) {
        return Err(Error::InvalidMission(format!(
            "node '{}' is not reachable from the start '{}'",
            graph.label(v),
            graph.label(mission.start)
        )));
    }
    let front = if mission.targets().count() <= crate::planning::front::MAX_TARGETS {
        Front::compute(graph, mission, Bounds::NONE)?
    } else {
        let settings = SolveSettings::default().lp_bound(false);
        super::reduced::front_by_epsilon_constraint(graph, mission, &settings)?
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
