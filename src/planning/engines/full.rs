//! The full engine: the paper's flow MILP on the whole graph ([`FlowFormulation`]), one HiGHS
//! solve per stage, connectivity by multi-commodity flow or by cut rounds (components of
//! integer solutions, optionally first the cuts the LP relaxation violates, by maximum flow).
//! The only engine exact with a pass limit.

use super::lp_bound::StageLp;
use super::stages::{StageResult, StageSolution, StageSolver};
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::model::formulation::{
    Cap, CompiledModel, Connectivity, FlowFormulation, StageObjective,
};
use crate::planning::model::linear::LinearModel;
use crate::planning::model::walk::{arc_counts, extract_walk};
use crate::planning::report::StageReport;
use crate::planning::settings::{LpBound, SolveSettings};
use crate::planning::solvers::highs::{self as milp, MilpSettings, MilpStatus};
use petgraph::unionfind::UnionFind;
use std::time::Instant;

/// The full-graph MILP engine for one solve: its connectivity, deadline and the cut sets found
/// so far (valid for every stage).
pub(crate) struct MilpRun<'a> {
    graph: &'a Graph,
    mission: &'a Mission,
    settings: &'a SolveSettings,
    connectivity: Connectivity,
    deadline: Until,
    /// Cut sets found so far (cut rounds); valid for every stage.
    cuts: Vec<Vec<NodeId>>,
}

impl<'a> MilpRun<'a> {
    pub(crate) fn new(
        graph: &'a Graph,
        mission: &'a Mission,
        settings: &'a SolveSettings,
        deadline: Until,
    ) -> Self {
        let connectivity = settings.connectivity.resolve(mission.targets().count());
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
            .at()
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
                if let Some(source_side) = source_side.filter(|_| flow < 1.0 - 1e-6) {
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
        // The first round's model; the LP bound beside the search solves a copy of it.
        let mut first = Some(self.compile(objective, &caps));
        let lp = {
            let model = match (&first, self.settings.lp_bound) {
                (Some(c), LpBound::Auto) => c.model.clone(),
                _ => LinearModel::default(),
            };
            let nonzeros = super::lp_bound::nonzeros(&model);
            StageLp::start(self.settings.lp_bound, nonzeros, move || model)
        };
        let (compiled, outcome) = loop {
            let compiled = first
                .take()
                .unwrap_or_else(|| self.compile(objective, &caps));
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
        lp.finish(
            &mut report,
            outcome.status == MilpStatus::Optimal,
            started.elapsed().as_secs_f64(),
            self.remaining(),
            || compiled.model.clone(),
        )?;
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

/// Values of the arc columns, in dense arc order.
fn column_values(compiled: &CompiledModel, x: &[f64]) -> Vec<f64> {
    compiled.arc_cols.iter().map(|c| x[c.0]).collect()
}
