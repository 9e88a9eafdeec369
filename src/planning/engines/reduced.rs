//! The reduced engine: each stage solved as a tour MILP ([`crate::planning::model::tour`]) on a
//! terminal multigraph ([`crate::planning::reduction::terminal_graph`]) by branch and cut, and
//! the tour expanded into a walk on the graph.
//!
//! Which pieces a stage needs: without caps, one least-cost piece per terminal pair by the
//! stage's own objective (plain Dijkstra); with caps, every Pareto piece no longer than the
//! distance cap (bi-objective label setting bounded by it). Cut sets are sets of terminals, so
//! they stay valid from stage to stage.

use super::stages::{StageResult, StageSolution, StageSolver};
use crate::algo::local_search::{good_order, Ends};
use crate::algo::Lex;
use crate::error::Result;
use crate::graph::Graph;
use crate::mission::Mission;
use crate::planning::model::formulation::{Cap, Criterion, StageObjective};
use crate::planning::model::linear::{LinearModel, Sense};
use crate::planning::model::tour::{compile, Cut, TourModel};
use crate::planning::reduction::pieces::{ParetoTrees, PieceCache};
use crate::planning::reduction::terminal_graph::TerminalGraph;
use crate::planning::report::StageReport;
use crate::planning::settings::SolveSettings;
use crate::planning::solvers::branch_cut::branch_and_cut;
use crate::planning::solvers::clarabel::lp_relaxation;
use crate::planning::solvers::highs::{check_point, MilpStatus};
use std::time::Instant;

/// The reduced engine for one solve: terminal graphs built so far, cuts (sets of terminals,
/// valid for every stage) and the last tour's order (the next stage's first incumbent).
pub(crate) struct ReducedRun<'a> {
    graph: &'a Graph,
    mission: &'a Mission,
    settings: &'a SolveSettings,
    deadline: Option<Instant>,
    cache: Option<&'a mut PieceCache>,
    cuts: Vec<Cut>,
    /// Least-cost pieces, by the objective they were built for.
    cheapest: Vec<(StageObjective, TerminalGraph)>,
    /// Pareto pieces and the distance bound they were searched within.
    pareto: Option<(f64, TerminalGraph)>,
    /// The last stage's order of terminals.
    last_order: Option<Vec<usize>>,
    /// Searches reused from the cache.
    pub(crate) reused_searches: usize,
    /// Time spent building terminal graphs.
    pub(crate) reduction_seconds: f64,
}

impl<'a> ReducedRun<'a> {
    /// An engine run for one solve; `cache` lends and keeps the Pareto searches.
    pub(crate) fn new(
        graph: &'a Graph,
        mission: &'a Mission,
        settings: &'a SolveSettings,
        deadline: Option<Instant>,
        cache: Option<&'a mut PieceCache>,
    ) -> Self {
        Self {
            graph,
            mission,
            settings,
            deadline,
            cache,
            cuts: Vec::new(),
            cheapest: Vec::new(),
            pareto: None,
            last_order: None,
            reused_searches: 0,
            reduction_seconds: 0.0,
        }
    }

    /// Pareto pieces of the capped stages' terminal graph (0 if no capped stage ran).
    pub(crate) fn pareto_piece_count(&self) -> usize {
        self.pareto.as_ref().map_or(0, |(_, tg)| tg.pieces.len())
    }

    fn remaining(&self) -> Option<f64> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64())
    }

    /// The terminal graph a stage needs (built on first use).
    fn terminal_graph(&mut self, objective: StageObjective, caps: &[Cap]) -> &TerminalGraph {
        let (g, m) = (self.graph, self.mission);
        if caps.is_empty() {
            if let Some(i) = self.cheapest.iter().position(|(o, _)| *o == objective) {
                return &self.cheapest[i].1;
            }
            let tg = match objective {
                StageObjective::Distance => {
                    TerminalGraph::cheapest(g, m, |e| Lex(g.distance(e), g.preference(e)))
                }
                StageObjective::Preference => {
                    TerminalGraph::cheapest(g, m, |e| Lex(g.preference(e), g.distance(e)))
                }
                StageObjective::Weighted(l) => {
                    TerminalGraph::cheapest(g, m, |e| g.distance(e) + l * g.preference(e))
                }
            };
            self.reduction_seconds += tg.seconds;
            self.cheapest.push((objective, tg));
            return &self.cheapest.last().expect("just pushed").1;
        }
        let bound = caps
            .iter()
            .filter(|c| c.criterion == Criterion::Distance)
            .map(|c| c.value)
            .fold(f64::INFINITY, f64::min);
        let fits = self.pareto.as_ref().is_some_and(|(b, _)| *b >= bound);
        if !fits {
            let trees = match self.cache.as_deref_mut() {
                Some(cache) => ParetoTrees::cached(g, m, cache),
                None => ParetoTrees::compute(g, m, bound),
            };
            self.reused_searches += trees.reused;
            let searched = if self.cache.is_some() {
                f64::INFINITY
            } else {
                bound
            };
            let tg = TerminalGraph::pareto(&trees, m);
            self.reduction_seconds += tg.seconds;
            self.pareto = Some((searched, tg));
        }
        &self.pareto.as_ref().expect("just built").1
    }

    /// A feasible tour to start from: a local-search tour for a stage without caps (one
    /// piece per pair, so a plain travelling-salesman problem), else the previous stage's
    /// order of terminals if it meets this stage's caps.
    fn start_tour(&self, tg: &TerminalGraph, tour: &TourModel, caps: &[Cap]) -> Option<Vec<f64>> {
        let n = tg.nodes.len();
        let costs = tour.model.dense_objective();
        let order = if caps.is_empty() {
            let mut pair_cost = vec![f64::INFINITY; n * n];
            for (p, col) in tg.pieces.iter().zip(&tour.piece_cols) {
                if let Some(c) = col {
                    let v = &mut pair_cost[p.a * n + p.b];
                    *v = v.min(costs[c.0]);
                    pair_cost[p.b * n + p.a] = *v;
                }
            }
            let ends = if tg.is_closed() {
                Ends::Cycle
            } else {
                Ends::Path { end: tg.end }
            };
            let kicks = (20 * n).min(2000);
            // The heuristic gets at most a third of the time left; the search the rest.
            let until = self.deadline.map(|d| {
                let now = Instant::now();
                now + d.saturating_duration_since(now) / 3
            });
            let mut order = good_order(n, ends, |a, b| pair_cost[a * n + b], kicks, 0, until);
            if tg.is_closed() {
                order.push(0);
            }
            order
        } else {
            self.last_order.clone()?
        };
        // The least-distance piece of each step (so distance caps are met where possible).
        let mut x = vec![0.0; tour.model.columns.len()];
        for w in order.windows(2) {
            let (a, b) = (w[0].min(w[1]), w[0].max(w[1]));
            let best = tg
                .pieces
                .iter()
                .zip(&tour.piece_cols)
                .filter(|(p, c)| (p.a, p.b) == (a, b) && c.is_some())
                .min_by(|(p, _), (q, _)| {
                    p.distance
                        .total_cmp(&q.distance)
                        .then(p.preference.total_cmp(&q.preference))
                })?;
            x[best.1.expect("filtered").0] += 1.0;
        }
        // Strictly within every row: a tour that meets a lowered cap only within a tolerance
        // would be found again (the epsilon-constraint loop would not move).
        satisfies_strictly(&tour.model, &x).then_some(x)
    }
}

impl StageSolver for ReducedRun<'_> {
    fn stage(
        &mut self,
        name: &str,
        objective: StageObjective,
        caps: Vec<Cap>,
    ) -> Result<StageResult> {
        let started = Instant::now();
        let mut report = StageReport::for_stage(name, objective, &caps);
        // Owned: the search below borrows `self` mutably.
        let tg = self.terminal_graph(objective, &caps).clone();
        let tour = compile(&tg, objective, &caps, &self.cuts);
        let start = self.start_tour(&tg, &tour, &caps);
        let outcome = branch_and_cut(
            &tg,
            &tour,
            &mut self.cuts,
            start,
            self.deadline,
            self.settings.threads,
        )?;
        // The final model, with every cut found; the tour must satisfy all of it.
        let tour = compile(&tg, objective, &caps, &self.cuts);
        if let (Some(x), Some(v)) = (&outcome.values, outcome.objective) {
            check_point(&tour.model, x, v)?;
        }
        report.status = outcome.status.into();
        report.objective = outcome.objective;
        report.dual_bound = outcome.dual_bound;
        report.mip_gap = match (outcome.objective, outcome.dual_bound) {
            (Some(o), Some(b)) => Some(((o - b) / o.abs().max(1e-12)).max(0.0)),
            _ => None,
        };
        report.columns = Some(tour.model.columns.len());
        report.rows = Some(tour.model.rows.len());
        report.nodes = Some(outcome.nodes);
        // The bound is skipped once time is out (clarabel checks its limit only between
        // iterations): the time limit covers the whole command.
        let time_left = self.remaining().is_none_or(|r| r >= 1.0);
        if self.settings.lp_bound && outcome.status == MilpStatus::Optimal && time_left {
            let lp_started = Instant::now();
            let lp = lp_relaxation(&tour.model, self.remaining())?;
            report.lp_bound = lp.bound().map(|b| b.value);
            report.lp_seconds = Some(lp_started.elapsed().as_secs_f64());
        }
        let solution = match &outcome.values {
            None => None,
            Some(x) => {
                let used = tour.used(x);
                self.last_order = Some(tg.order(&used)?);
                Some(StageSolution {
                    walk: tg.expand(&used)?,
                    distance: tour.distance.eval(x),
                    preference: tour.preference.eval(x),
                })
            }
        };
        report.seconds = started.elapsed().as_secs_f64();
        Ok(StageResult { report, solution })
    }
}

/// Whether `x` meets every row of `model` within `1e-12` relative (no solver tolerance).
pub(crate) fn satisfies_strictly(model: &LinearModel, x: &[f64]) -> bool {
    model.rows.iter().all(|row| {
        let lhs: f64 = row.terms.iter().map(|&(c, a)| a * x[c.0]).sum();
        let tol = 1e-12 * row.rhs.abs().max(1.0);
        match row.sense {
            Sense::Le => lhs <= row.rhs + tol,
            Sense::Ge => lhs >= row.rhs - tol,
            Sense::Eq => (lhs - row.rhs).abs() <= tol,
        }
    })
}
