//! The reduced engine: each stage solved as a tour MILP ([`crate::planning::model::tour`]) on a
//! terminal multigraph ([`crate::planning::reduction::terminal_graph`]) by branch and cut, and
//! the tour expanded into a walk on the graph.
//!
//! Which pieces a stage needs: without caps, one least-cost piece per terminal pair by the
//! stage's own objective (plain Dijkstra); with caps, every Pareto piece no longer than the
//! distance cap (bi-objective label setting bounded by it). Cut sets are sets of terminals, so
//! they stay valid from stage to stage.

use super::lp_bound::{nonzeros, StageLp};
use super::stage_memory::{criterion_of, PairBounds, PieceRoot, PreviousStage};
use super::stages::{StageResult, StageSolution, StageSolver};
use super::uncapped_tour::{available, least_distance_steps, stage_bound, tour_values, PairCosts};
use crate::algo::Lex;
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::mission::Mission;
use crate::planning::cuts::Cut;
use crate::planning::model::formulation::{Cap, Criterion, StageObjective};
use crate::planning::model::linear::{LinearModel, Sense};
use crate::planning::model::tour::{compile, cut_shortfall, used_pieces, TourModel};
use crate::planning::reduction::pieces::{ParetoTrees, PieceCache};
use crate::planning::reduction::terminal_graph::TerminalGraph;
use crate::planning::report::{FirstTourReport, StageReport, StageStatus};
use crate::planning::settings::{LpBound, SolveSettings};
use crate::planning::solvers::branch_cut::{BranchCutOutcome, RootLp, SearchLimits};
use crate::planning::solvers::certificate::Certification;
use crate::planning::solvers::highs::{check_point, MilpStatus};
use crate::planning::solvers::restricted::{branch_and_cut_restricted, COLUMNS_PER_TERMINAL};
use std::sync::Arc;
use std::time::Instant;

/// The reduced engine for one solve: terminal graphs built so far, cuts (sets of terminals,
/// valid for every stage) and the last tour's order (the next stage's first incumbent).
pub(crate) struct ReducedRun<'a> {
    graph: &'a Graph,
    mission: &'a Mission,
    settings: &'a SolveSettings,
    deadline: Until,
    cache: Option<&'a mut PieceCache>,
    cuts: Vec<Cut>,
    /// Least-cost pieces, by the objective they were built for.
    cheapest: Vec<(StageObjective, TerminalGraph)>,
    /// Pareto pieces and the distance bound they were searched within.
    pareto: Option<(f64, TerminalGraph)>,
    /// The last stage's order of terminals.
    last_order: Option<Vec<usize>>,
    /// Rebuilds of the Pareto terminal graph so far (piece indices hold within one).
    pareto_generation: usize,
    /// The last capped stage on the Pareto terminal graph.
    previous: Option<PreviousStage>,
    /// Root bounds of the last stage without caps, by terminal pair.
    pair_bounds: Option<PairBounds>,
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
        deadline: Until,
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
            pareto_generation: 0,
            previous: None,
            pair_bounds: None,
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
            .at()
            .map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64())
    }

    /// The terminal graph a stage needs (built on first use); `None` if the deadline passed
    /// while its pieces (cheapest or Pareto) were searched, an error if its Pareto searches
    /// would hold more than the memory limit.
    fn terminal_graph(
        &mut self,
        objective: StageObjective,
        caps: &[Cap],
    ) -> Result<Option<&TerminalGraph>> {
        let (g, m) = (self.graph, self.mission);
        if caps.is_empty() {
            if let Some(i) = self.cheapest.iter().position(|(o, _)| *o == objective) {
                return Ok(Some(&self.cheapest[i].1));
            }
            let until = self.deadline;
            let tg = match objective {
                StageObjective::Distance => TerminalGraph::cheapest_until(
                    g,
                    m,
                    |e| Lex(g.distance(e), g.preference(e)),
                    until,
                ),
                StageObjective::Preference => TerminalGraph::cheapest_until(
                    g,
                    m,
                    |e| Lex(g.preference(e), g.distance(e)),
                    until,
                ),
                StageObjective::Weighted(l) => TerminalGraph::cheapest_until(
                    g,
                    m,
                    |e| g.distance(e) + l * g.preference(e),
                    until,
                ),
            };
            let Some(tg) = tg else {
                return Ok(None);
            };
            self.reduction_seconds += tg.seconds;
            self.cheapest.push((objective, tg));
            return Ok(self.cheapest.last().map(|(_, tg)| tg));
        }
        let bound = caps
            .iter()
            .filter(|c| c.criterion == Criterion::Distance)
            .map(|c| c.value)
            .fold(f64::INFINITY, f64::min);
        let fits = self.pareto.as_ref().is_some_and(|(b, _)| *b >= bound);
        if !fits {
            let limit = self.settings.memory_limit;
            let cache = self.cache.as_deref_mut();
            let Some(trees) = ParetoTrees::compute_until(g, m, bound, limit, cache, self.deadline)?
            else {
                return Ok(None);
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
            self.pareto_generation += 1;
            self.previous = None;
        }
        Ok(self.pareto.as_ref().map(|(_, tg)| tg))
    }

    /// A feasible tour to start from for a stage with caps: the better of the previous
    /// stage's order of terminals (least-distance pieces, so distance caps are met where
    /// possible) and the previous stage's own tour, each improved by piece swaps that keep the
    /// caps ([`improve_pieces`]). (Without caps, [`PairCosts`] gives the tour.)
    fn start_tour(&self, tg: &TerminalGraph, tour: &TourModel, caps: &[Cap]) -> Option<Vec<f64>> {
        let mut candidates = Vec::new();
        if let Some(order) = &self.last_order {
            candidates.extend(least_distance_steps(tg, tour, order));
        }
        if let Some(prev) = self
            .previous
            .as_ref()
            .filter(|p| p.generation == self.pareto_generation)
        {
            if let Ok(steps) = tg.steps(&prev.used) {
                let steps: Vec<usize> = steps.into_iter().map(|(p, _)| p).collect();
                if steps.iter().all(|&p| available(tour, p)) {
                    candidates.push(steps);
                }
            }
        }
        candidates
            .into_iter()
            .filter_map(|mut steps| {
                improve_pieces(tg, tour, caps, &mut steps);
                let x = tour_values(tour, &steps);
                satisfies_strictly(&tour.model, &x).then(|| (tour.model.objective.eval(&x), x))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, x)| x)
    }

    /// The previous stage, when its caps hold for every optimal tour of this one: this stage
    /// caps the previous one's objective at `v`, no lower than the previous tour's value, and
    /// minimises the criterion the previous one capped, so the previous tour is feasible here
    /// and no worse in this objective.
    fn implying_stage(
        &self,
        objective: StageObjective,
        caps: &[Cap],
    ) -> Option<(&PreviousStage, f64)> {
        let prev = self
            .previous
            .as_ref()
            .filter(|p| p.generation == self.pareto_generation)?;
        let [previous_cap] = prev.caps.as_slice() else {
            return None;
        };
        if criterion_of(objective)? != previous_cap.criterion {
            return None;
        }
        let before = criterion_of(prev.objective)?;
        let v = caps.iter().find(|c| c.criterion == before)?.value;
        // Below the earlier optimum (the epsilon-constraint loop's next step), the earlier
        // tour is not feasible here and the earlier caps need not hold.
        (v >= prev.value).then_some((prev, v))
    }

    /// Pieces in no optimal tour of this stage, by the implying stage's root LP: those whose
    /// root bound there (LP value plus reduced cost) exceeds this stage's cap `v` on it.
    fn excluded_pieces(&self, objective: StageObjective, caps: &[Cap]) -> Option<Vec<bool>> {
        let (prev, v) = self.implying_stage(objective, caps)?;
        let root = prev.root.as_ref()?;
        let margin = 1e-6 * v.abs().max(1.0);
        Some(
            root.x
                .iter()
                .zip(&root.reduced)
                .map(|(&x, &rc)| x <= 1e-9 && root.objective + rc > v + margin)
                .collect(),
        )
    }
}

/// Best-improvement piece swaps on a fixed order of terminals: each round replaces the piece
/// of one step by another piece of the same pair, the swap that lowers the stage objective
/// most while every cap still holds, until none does. `O(rounds * pieces)`.
pub(crate) fn improve_pieces(
    tg: &TerminalGraph,
    tour: &TourModel,
    caps: &[Cap],
    steps: &mut [usize],
) {
    let costs = tour.model.dense_objective();
    let cost = |p: usize| tour.piece_cols[p].map_or(f64::INFINITY, |c| costs[c.0]);
    let n = tg.nodes.len();
    let mut by_pair: Vec<Vec<usize>> = vec![Vec::new(); n * n];
    for (i, p) in tg.pieces.iter().enumerate() {
        if available(tour, i) {
            by_pair[p.a * n + p.b].push(i);
        }
    }
    let cap_of = |criterion| {
        caps.iter()
            .filter(|c| c.criterion == criterion)
            .map(|c| c.value)
            .fold(f64::INFINITY, f64::min)
    };
    let (max_distance, max_preference) =
        (cap_of(Criterion::Distance), cap_of(Criterion::Preference));
    let mut distance: f64 = steps.iter().map(|&p| tg.pieces[p].distance).sum();
    let mut preference: f64 = steps.iter().map(|&p| tg.pieces[p].preference).sum();
    // Each swap lowers the objective by more than a rounding error, so this ends.
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for (s, &cur) in steps.iter().enumerate() {
            let here = &tg.pieces[cur];
            for &q in &by_pair[here.a * n + here.b] {
                let there = &tg.pieces[q];
                let d = distance - here.distance + there.distance;
                let p = preference - here.preference + there.preference;
                let gain = cost(cur) - cost(q);
                let threshold = 1e-9 * cost(cur).abs().max(1.0);
                if d <= max_distance
                    && p <= max_preference
                    && gain > threshold
                    && best.is_none_or(|b| gain > b.0)
                {
                    best = Some((gain, s, q));
                }
            }
        }
        let Some((_, s, q)) = best else { break };
        let (old, new) = (&tg.pieces[steps[s]], &tg.pieces[q]);
        distance += new.distance - old.distance;
        preference += new.preference - old.preference;
        steps[s] = q;
    }
}

/// The tour model of a stage on `tg` with `cuts`, the `excluded` pieces' columns fixed at zero.
fn stage_model(
    tg: &TerminalGraph,
    objective: StageObjective,
    caps: &[Cap],
    cuts: &[Cut],
    excluded: Option<&[bool]>,
) -> TourModel {
    let mut tour = compile(tg, objective, caps, cuts);
    for (col, _) in tour
        .piece_cols
        .iter()
        .zip(excluded.into_iter().flatten())
        .filter(|(_, &e)| e)
    {
        if let Some(c) = col {
            tour.model.columns[c.0].upper = 0.0;
        }
    }
    tour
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
        // The implying stage's caps hold for every optimal tour here: with them the Pareto
        // pieces already searched serve, and its root LP leaves pieces out.
        let by_previous = self.excluded_pieces(objective, &caps);
        let mut model_caps = caps.clone();
        if let Some((prev, _)) = self.implying_stage(objective, &caps) {
            model_caps.extend(prev.caps.iter().cloned());
        }
        // Owned: the search below borrows `self` mutably.
        let Some(tg) = self.terminal_graph(objective, &model_caps)? else {
            // The time limit ended the pieces' searches: no walk to return.
            report.status = StageStatus::TimeLimit;
            report.seconds = started.elapsed().as_secs_f64();
            return Ok(StageResult {
                report,
                solution: None,
            });
        };
        let tg = Arc::new(tg.clone());
        let by_pairs = self
            .pair_bounds
            .as_ref()
            .filter(|_| !model_caps.is_empty())
            .and_then(|b| b.excluded(&tg, &model_caps));
        let excluded = either_excludes(by_previous, by_pairs);
        // The stage's model (the branch and cut adds the cuts), the excluded pieces' columns
        // fixed at zero.
        let compiling = Instant::now();
        let tour = stage_model(&tg, objective, &model_caps, &[], excluded.as_deref());
        // The search ends early enough for the final model's compilation and the checks after
        // it (on 2,392 cities a second): twice this compilation's time.
        let reserve = 2 * compiling.elapsed();
        report.excluded_pieces = excluded.as_ref().map(|e| e.iter().filter(|&&e| e).count());
        // The LP bound beside the search, built on its own thread: the stage's model with the
        // cuts known now, or without them where their rows (up to n^2/4 terms each) are too
        // many.
        let lp = self.start_lp_bound(&tg, objective, &model_caps, &excluded);
        // A local search gets at most a third of the time left, the 1-tree bound a twentieth;
        // the search the rest.
        let until = |part: u32| self.deadline.share(part);
        let uncapped = model_caps.is_empty().then(|| PairCosts::new(&tg, &tour));
        let first_order = uncapped.as_ref().map(|p| p.first_order(until(3)));
        let start = match (&uncapped, &first_order) {
            (Some(pairs), Some(order)) => pairs
                .values(&tg, &tour, order)
                // Strictly within every row: a tour that meets a lowered cap only within a
                // tolerance would be found again (the epsilon-constraint loop would not move).
                .filter(|x| satisfies_strictly(&tour.model, x)),
            _ => self.start_tour(&tg, &tour, &model_caps),
        };
        report.first_tour =
            start
                .as_ref()
                .filter(|_| uncapped.is_some())
                .map(|x| FirstTourReport {
                    objective: tour.model.objective.eval(x),
                    seconds: started.elapsed().as_secs_f64(),
                });
        // The stage's bound if a time limit stops the root LP (without one the search ends
        // proven, or at the memory limit).
        report.one_tree = match (&uncapped, &start, self.deadline.at()) {
            (Some(pairs), Some(x), Some(_)) => pairs.one_tree_report(&tour, x, until(20)),
            _ => None,
        };
        // After the root LP, the search again with candidates by reduced cost.
        let polish = |root: &RootLp| -> Option<Vec<f64>> {
            let (pairs, order) = (uncapped.as_ref()?, first_order.as_ref()?);
            let better = pairs.polished_order(&tg, &tour, root, order, until(3));
            pairs
                .values(&tg, &tour, &better)
                .filter(|x| satisfies_strictly(&tour.model, x))
        };
        let limits = SearchLimits {
            deadline: self.deadline.earlier_by(reserve),
            threads: self.settings.threads,
            node_limit: None,
            memory_limit: Some(self.settings.memory_limit),
            families: self.settings.cuts,
        };
        let first = COLUMNS_PER_TERMINAL * tg.nodes.len();
        let outcome = branch_and_cut_restricted(
            &tg,
            &tour,
            &mut self.cuts,
            start,
            Some(&polish),
            &limits,
            first,
        )?;
        // The final model; the tour must satisfy all of it and every cut found. The cuts are
        // checked on the tour's pieces: as rows on every column they would cost the time of
        // compiling thousands of rows of up to n^2/4 terms, after the time limit.
        let tour = compile(&tg, objective, &model_caps, &[]);
        self.check_tour(&tg, &tour, &outcome)?;
        let one_tree = report.one_tree.map(|b| b.bound);
        let (status, dual_bound) = stage_bound(&tour, &outcome, one_tree);
        report.certification = (status == MilpStatus::Optimal).then(|| {
            outcome.certification.clone().unwrap_or_else(|| {
                Certification::not(
                    "proven by the 1-tree bound, which is not computed in safe arithmetic",
                )
            })
        });
        report.root_bound = outcome.root.as_ref().map(|r| r.objective);
        report.status = status.into();
        report.objective = outcome.objective;
        report.dual_bound = dual_bound;
        report.mip_gap = match (outcome.objective, dual_bound) {
            (Some(o), Some(b)) => Some(((o - b) / o.abs().max(1e-12)).max(0.0)),
            _ => None,
        };
        report.columns = Some(tour.model.columns.len());
        report.rows = Some(tour.model.rows.len() + self.cuts.len());
        report.nodes = Some(outcome.nodes);
        lp.finish(
            &mut report,
            status == MilpStatus::Optimal,
            started.elapsed().as_secs_f64(),
            self.remaining(),
            || compile(&tg, objective, &model_caps, &self.cuts).model,
        )?;
        let solution = self.remember(&tg, &tour, &outcome, objective, &model_caps)?;
        report.seconds = started.elapsed().as_secs_f64();
        Ok(StageResult { report, solution })
    }
}

impl ReducedRun<'_> {
    /// The LP bound of the stage, started beside the search on its own thread: the stage's
    /// model with the cuts known now, or without them where their rows (up to n^2/4 terms
    /// each) are too many.
    fn start_lp_bound(
        &self,
        tg: &Arc<TerminalGraph>,
        objective: StageObjective,
        model_caps: &[Cap],
        excluded: &Option<Vec<bool>>,
    ) -> StageLp {
        let (tg, caps, cuts) = (Arc::clone(tg), model_caps.to_vec(), self.cuts.clone());
        let excluded = excluded.clone();
        // Every piece's column is in its ends' degree rows.
        StageLp::start(self.settings.lp_bound, tg.pieces.len(), move || {
            let with_cuts = stage_model(&tg, objective, &caps, &cuts, excluded.as_deref());
            if cuts.is_empty() || nonzeros(&with_cuts.model) <= LpBound::AUTO_MAX_NONZEROS {
                with_cuts.model
            } else {
                stage_model(&tg, objective, &caps, &[], excluded.as_deref()).model
            }
        })
    }

    /// The search's tour must satisfy the final model and every cut found. The cuts are
    /// checked on the tour's pieces: as rows on every column they would cost the time of
    /// compiling thousands of rows of up to n^2/4 terms, after the time limit.
    fn check_tour(
        &self,
        tg: &TerminalGraph,
        tour: &TourModel,
        outcome: &BranchCutOutcome,
    ) -> Result<()> {
        let (Some(x), Some(v)) = (&outcome.values, outcome.objective) else {
            return Ok(());
        };
        check_point(&tour.model, x, v)?;
        let used = used_pieces(&tour.piece_values(x));
        match (0..self.cuts.len()).find(|&i| cut_shortfall(tg, &used, &self.cuts[i]) > 1e-6) {
            Some(i) => Err(Error::Solver(format!(
                "the branch and cut's tour breaks its cut {i}"
            ))),
            None => Ok(()),
        }
    }

    /// The stage's walk from the search's tour, and what the next stages reuse of it: the
    /// order, the pair bounds of a stage without caps or the root of a capped one.
    fn remember(
        &mut self,
        tg: &TerminalGraph,
        tour: &TourModel,
        outcome: &BranchCutOutcome,
        objective: StageObjective,
        model_caps: &[Cap],
    ) -> Result<Option<StageSolution>> {
        Ok(match &outcome.values {
            None => None,
            Some(x) => {
                let used = tour.used(x);
                self.last_order = Some(tg.order(&used)?);
                if model_caps.is_empty() {
                    self.pair_bounds = outcome
                        .root
                        .as_ref()
                        .and_then(|r| PairBounds::new(tg, tour, objective, r));
                } else {
                    let by_piece = |v: &[f64], missing: f64| -> Vec<f64> {
                        tour.piece_cols
                            .iter()
                            .map(|c| c.map_or(missing, |c| v[c.0]))
                            .collect()
                    };
                    self.previous = Some(PreviousStage {
                        generation: self.pareto_generation,
                        objective,
                        value: outcome.objective.unwrap_or(f64::INFINITY),
                        caps: model_caps.to_vec(),
                        used: used.clone(),
                        root: outcome.root.as_ref().map(|r| PieceRoot {
                            objective: r.objective,
                            x: by_piece(&r.x, 0.0),
                            reduced: by_piece(&r.reduced, f64::NAN),
                        }),
                    });
                }
                Some(StageSolution {
                    walk: tg.expand(&used)?,
                    distance: tour.distance.eval(x),
                    preference: tour.preference.eval(x),
                })
            }
        })
    }
}

/// The pieces either rule leaves out (either list may be missing).
fn either_excludes(a: Option<Vec<bool>>, b: Option<Vec<bool>>) -> Option<Vec<bool>> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.iter().zip(&b).map(|(x, y)| *x || *y).collect()),
        (a, b) => a.or(b),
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
