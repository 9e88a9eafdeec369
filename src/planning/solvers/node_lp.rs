//! One node of the branch and cut ([`super::branch_cut`]): its LP solved, cut and priced until
//! it violates no cut found and every column outside the core is priced, then its bound, its
//! point and its safe bound ([`super::safe_bound`]).
//!
//! The rounds of fractional separation are limited (the root's far more than the others'); an
//! integral point is separated until it is a tour that meets every row (each round adds a cut
//! it violates, so this ends).

use super::open_nodes::Node;
use super::safe_bound::SafeBound;
use super::tour_lp::{Lp, LpResult, INTEGRALITY};
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::planning::cuts::exact_blossom::exact_blossoms;
use crate::planning::cuts::local_cut::local_cuts;
use crate::planning::cuts::support::{Neighbours, Support};
use crate::planning::cuts::tighten::tightened;
use crate::planning::cuts::{component_cuts, separate, Cut, CutFamilies, TerminalSet};
use crate::planning::model::tour::TourModel;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use std::collections::HashMap;

/// Separation rounds per node at most (the root's are not limited but by `MAX_ROOT_ROUNDS`).
const MAX_NODE_ROUNDS: usize = 30;
const MAX_ROOT_ROUNDS: usize = 2000;
/// Optimal solves a cut row's dual must stay zero for before it is deleted from the LP (at
/// every node: kept for 200 solves in the tree, cut rows doubled the LP of pr439 and tripled
/// that of rat195, whose proof took 26.6 s against 12.3 s with them deleted after 10).
const DROP_AGE: u32 = 10;

/// An optimal LP point of the root and its reduced costs, by column: a tour using column `j`
/// (at zero in `x`) costs at least `objective + reduced[j]` (LP duality).
#[derive(Debug, Clone)]
pub struct RootLp {
    pub objective: f64,
    pub x: Vec<f64>,
    pub reduced: Vec<f64>,
    /// The same LP's safe bound ([`super::safe_bound`]), if it has one.
    pub safe: Option<SafeBound>,
    /// The cuts (indices in the search's list) whose rows have a nonzero dual in this LP: with
    /// them alone the LP has the same bound.
    pub binding: Vec<usize>,
}

/// The branch and cut's LP with its cuts: the rows found so far (in the LP or deleted), and
/// what a node's LPs need to know of the search (its deadline and memory limit).
pub(super) struct CutLp<'a> {
    pub(super) tg: &'a TerminalGraph,
    pub(super) tour: &'a TourModel,
    pub(super) cuts: &'a mut Vec<Cut>,
    pub(super) lp: Lp,
    /// Whether each cut is in the LP (deleted ones are not, until violated again).
    pub(super) in_lp: Vec<bool>,
    /// Each cut's index by its sets and weights (they determine its right-hand side).
    index_of: HashMap<(Vec<TerminalSet>, Vec<i32>), usize>,
    /// No LP solve starts after it.
    deadline: Until,
    /// Bytes the search may hold at most ([`CutLp::bytes`] with its open nodes).
    memory_limit: Option<u64>,
    /// The cut families separated beyond subtours.
    families: CutFamilies,
    /// The root's last LP (every column priced), once solved.
    pub(super) root: Option<RootLp>,
    /// Whether the memory limit stopped a node's cut rounds.
    pub(super) memory_stopped: bool,
    /// Whether the root separates local cuts: decided when they are first asked for.
    local_cuts_on: Option<bool>,
    /// The root LP value at which local cuts last found nothing (not tried again there).
    local_cuts_dry_at: Option<f64>,
    /// The root LP value at each exact blossom separation so far (see [`EXACT_TAIL_ROUNDS`]).
    exact_at: Vec<f64>,
    /// Whether exact blossoms tailed off: not separated again.
    exact_tailed: bool,
}

/// Exact blossom rounds over which the root's bound must close at least
/// [`EXACT_TAIL_SHARE`] of its gap to the incumbent, or exact blossoms stop for the rest of
/// the search (tailing off, as Concorde's cutting loop stops a family that no longer moves the
/// bound). Without the rule (`--cuts all` before it, one run each): pr1002's root rose by
/// under 1 % of its gap a round for 160 rounds (0.43 of it in 200 s) and did not end, so the
/// search never branched; d657's closed 13 % of its gap in 10 rounds and was proven in 187 s
/// (316 s without exact blossoms). With it, at 5 % over 5 rounds: pr1002 64.3 s (65.0 s
/// without exact blossoms), d657 210 s; at 2 %, 87.8 and 197 s.
pub const EXACT_TAIL_ROUNDS: usize = 5;

/// The share of the gap [`EXACT_TAIL_ROUNDS`] exact blossom rounds must close.
pub const EXACT_TAIL_SHARE: f64 = 0.05;

/// The least relative gap between the incumbent and the root LP, when the other families
/// first find nothing there, at which the root separates local cuts. On pr76 (0.83 % there)
/// local cuts closed 16 % of the root's gap in 15 s and the proof took 18.6 s against 3.6 s
/// without them; on ts225 (3.45 %) they took the gap at 60 s from 2.75 % to 1.09 %
/// (`results/bench-tsplib.md`).
pub const LOCAL_CUTS_GAP: f64 = 0.01;

/// What a node's LPs are told of the search: whether a bound prunes (against its incumbent),
/// and the bytes its open nodes hold.
pub(super) struct NodeContext<'p> {
    pub(super) prunes: &'p dyn Fn(f64) -> bool,
    /// The incumbent's value, if there is one.
    pub(super) incumbent: Option<f64>,
    pub(super) open_bytes: u64,
}

/// How a node's LPs ended.
pub(super) enum NodeLp {
    /// Its LP optimum over every column, not pruned.
    Solved(SolvedNode),
    /// Pruned by its bound, infeasible, or stopped by a limit (the search tells which):
    /// `proven` is the best bound its LPs proved (kept if a limit reopens it), `safe` its safe
    /// bound when it was pruned, `why` the reason it has none.
    Closed {
        proven: f64,
        safe: Option<f64>,
        why: &'static str,
    },
}

/// A node's solved LP.
pub(super) struct SolvedNode {
    /// Its bound (every column priced).
    pub(super) objective: f64,
    pub(super) x: Vec<f64>,
    pub(super) integral: bool,
    /// Reduced cost of every column: at the root exact, below it for a column outside the
    /// core possibly a lower bound above zero ([`Lp::screened_reduced_costs`]).
    pub(super) reduced: Vec<f64>,
    /// Its safe bound under the node's column bounds.
    pub(super) safe: Option<SafeBound>,
}

/// One LP solve's optimum, clamped into the node's bounds.
struct Point {
    core_objective: f64,
    x: Vec<f64>,
    core_reduced: Vec<f64>,
    duals: Vec<f64>,
}

/// What to do after a solve's point was looked at.
enum Step {
    /// Solve the LP again (rows or columns were added, or it is solved strictly now).
    Again,
    /// The node is done.
    Done(NodeLp),
}

impl<'a> CutLp<'a> {
    /// The LP `lp` of `tour` with the rows of the `cuts` marked `in_lp` (the others in the
    /// pool), under `deadline` and `memory_limit`, separating `families`.
    pub(super) fn new(
        tg: &'a TerminalGraph,
        tour: &'a TourModel,
        cuts: &'a mut Vec<Cut>,
        in_lp: Vec<bool>,
        lp: Lp,
        (deadline, memory_limit): (Until, Option<u64>),
        families: CutFamilies,
    ) -> Self {
        let index_of = cuts.iter().enumerate().map(|(i, c)| (c.key(), i)).collect();
        CutLp {
            in_lp,
            tg,
            tour,
            cuts,
            lp,
            index_of,
            deadline,
            memory_limit,
            families,
            root: None,
            memory_stopped: false,
            local_cuts_on: None,
            local_cuts_dry_at: None,
            exact_at: Vec::new(),
            exact_tailed: false,
        }
    }

    /// Bytes the search holds, estimated: its LP ([`Lp::bytes`], with HiGHS's copy), its open
    /// nodes (`open`) and its cuts (with their index by sets).
    pub(super) fn bytes(&self, open: u64) -> u64 {
        let cuts: usize = self
            .cuts
            .iter()
            .map(|c| {
                let sets: usize =
                    c.sets.iter().map(|s| 24 + 8 * s.len()).sum::<usize>() + 4 * c.weights.len();
                // The sets twice: in the list and as the key of the index by sets.
                std::mem::size_of::<Cut>() + 2 * sets + 48
            })
            .sum();
        self.lp.bytes() + open + cuts as u64
    }

    /// Whether the search, with `open` bytes of open nodes, holds more than its memory limit.
    pub(super) fn over_memory(&self, open: u64) -> bool {
        self.memory_limit.is_some_and(|l| self.bytes(open) > l)
    }

    /// Adds the cuts of `found` not in the LP yet (new ones to the search's list, deleted ones
    /// back); returns how many rows were added.
    fn add_cuts(&mut self, found: Vec<Cut>) -> usize {
        let mut added = 0;
        for cut in found {
            let index = match self.index_of.get(&cut.key()) {
                Some(&i) if self.in_lp[i] => continue,
                Some(&i) => i,
                None => {
                    self.index_of.insert(cut.key(), self.cuts.len());
                    self.cuts.push(cut);
                    self.in_lp.push(false);
                    self.cuts.len() - 1
                }
            };
            self.lp.add_cut(self.tg, &self.cuts[index], index);
            self.in_lp[index] = true;
            added += 1;
        }
        added
    }

    /// The families separated at every point: all but exact blossoms, which run at the root
    /// only, at a point priced over every column (their maximum flows a round cost the
    /// search's nodes more than they gained there, as measured on TSPLIB).
    fn cheap_families(&self) -> CutFamilies {
        CutFamilies {
            exact_blossoms: false,
            local_cuts: false,
            ..self.families
        }
    }

    /// The pool: cuts found before and deleted from the LP that the point violates by more
    /// than `1e-6` (as Concorde's cut pool).
    fn pooled(&self, support: &Support) -> Vec<Cut> {
        if self.in_lp.iter().all(|&in_lp| in_lp) {
            return Vec::new();
        }
        let mut neighbours = Neighbours::new(support);
        self.cuts
            .iter()
            .zip(&self.in_lp)
            .filter(|&(c, &in_lp)| !in_lp && neighbours.shortfall(c) > 1e-6)
            .map(|(c, _)| c.clone())
            .collect()
    }

    /// Cuts violated at a fractional point: those the cheap families find, or if none, the
    /// pool's ([`CutLp::pooled`]), or if none, the LP's combs tightened (when the families
    /// ask for it). The pool comes after the heuristics: searched at every round, it cost
    /// more than it saved.
    fn separate_cheaply(&self, pieces: &[f64]) -> Vec<Cut> {
        let found = separate(self.tg, pieces, self.cheap_families());
        if !found.is_empty() {
            return found;
        }
        let support = Support::new(self.tg, pieces);
        let pooled = self.pooled(&support);
        if !pooled.is_empty() || !self.families.tightening {
            return pooled;
        }
        let in_lp: Vec<&Cut> = self
            .cuts
            .iter()
            .zip(&self.in_lp)
            .filter(|(_, &in_lp)| in_lp)
            .map(|(c, _)| c)
            .collect();
        tightened(&support, &in_lp)
    }

    /// Cuts violated at a root point of LP value `objective` that the cheap families meet:
    /// exact blossoms (until they tail off, [`CutLp::exact_tails_off`]), or if none, local
    /// cuts (each when the families ask for it). Local cuts only if the gap to the
    /// `incumbent` is at least [`LOCAL_CUTS_GAP`] when they are first asked for (then until
    /// the root ends), and not again at a value where they found nothing.
    fn separate_at_root(
        &mut self,
        pieces: &[f64],
        incumbent: Option<f64>,
        objective: f64,
    ) -> Result<Vec<Cut>> {
        if self.families.exact_blossoms && !self.exact_tails_off(incumbent, objective) {
            self.exact_at.push(objective);
            let found = exact_blossoms(self.tg, pieces);
            if !found.is_empty() {
                return Ok(found);
            }
        }
        let wide = *self.local_cuts_on.get_or_insert_with(|| {
            incumbent.is_none_or(|ub| ub - objective >= LOCAL_CUTS_GAP * ub.abs())
        });
        let dry_here = self
            .local_cuts_dry_at
            .is_some_and(|at| (objective - at).abs() <= 1e-9 * objective.abs().max(1.0));
        if !self.families.local_cuts || !wide || dry_here {
            return Ok(Vec::new());
        }
        let found = local_cuts(self.tg, pieces, &self.deadline)?;
        if found.is_empty() {
            self.local_cuts_dry_at = Some(objective);
        }
        Ok(found)
    }

    /// Whether exact blossoms have tailed off at a root LP value `objective` ([`tails_off`]
    /// on the values they ran at); once they have, for the rest of the search.
    fn exact_tails_off(&mut self, incumbent: Option<f64>, objective: f64) -> bool {
        self.exact_tailed = self.exact_tailed || tails_off(&self.exact_at, incumbent, objective);
        self.exact_tailed
    }

    /// After a round of cuts: solve again, or stop at the deadline or the memory limit (the
    /// new rows have no dual yet; the bound is that of the solve they were found at).
    fn after_a_round(
        &mut self,
        search: &NodeContext,
        core_objective: f64,
        duals: &[f64],
        proven: &mut f64,
    ) -> Step {
        let out_of_time = self.deadline.passed();
        self.memory_stopped = !out_of_time && self.over_memory(search.open_bytes);
        if out_of_time || self.memory_stopped {
            *proven = proven.max(self.lp.corrected_bound(core_objective, duals));
            return Step::Done(infeasible(*proven, None));
        }
        Step::Again
    }

    /// Before each solve, as the LP is solved thousands of times (HiGHS passes over the whole
    /// matrix at each solve, and strong branching solves it twice a candidate): deletes the
    /// cut rows slack for `DROP_AGE` solves in a row once they are a quarter of the rows, in
    /// place (the basis kept). A deleted cut comes back when separation or the pool finds it
    /// violated again.
    fn drop_slack_cuts(&mut self) -> Result<()> {
        if self.lp.aged_cuts(DROP_AGE) >= (self.lp.rows.len() / 4).max(100) {
            for c in self.lp.drop_aged(DROP_AGE)? {
                self.in_lp[c] = false;
            }
        }
        Ok(())
    }

    /// Solves `node`'s LP with cuts and pricing (the LP's bounds are the node's already).
    pub(super) fn solve_node(&mut self, node: &Node, search: &NodeContext) -> Result<NodeLp> {
        let max_rounds = if node.depth == 0 {
            MAX_ROOT_ROUNDS
        } else {
            MAX_NODE_ROUNDS
        };
        let mut rounds = 0;
        // The best bound this node's LPs proved so far (Lagrangian, every column priced): what
        // it keeps if a limit stops it before its cuts are done.
        let mut proven = node.bound;
        loop {
            self.drop_slack_cuts()?;
            let point = match self.lp.solve()? {
                LpResult::Optimal {
                    objective,
                    mut x,
                    reduced,
                    duals,
                } => {
                    // Into the node's bounds: HiGHS may step outside them within its
                    // tolerance, and a branch from outside would repeat the node.
                    for (j, v) in x.iter_mut().enumerate() {
                        let (lo, hi) = self.lp.node_bounds(j);
                        *v = v.clamp(lo, hi);
                    }
                    Point {
                        core_objective: objective,
                        x,
                        core_reduced: reduced,
                        duals,
                    }
                }
                // Infeasible on the core: the whole LP decides.
                LpResult::Infeasible { .. } if self.lp.enter_all()? => continue,
                LpResult::Infeasible { ray } => {
                    let safe = ray.and_then(|r| self.lp.safe_ray_bound(&r, &node.fixes));
                    return Ok(infeasible(proven, safe));
                }
                // A limit ended the solve: the search's deadline check keeps the node open.
                LpResult::TimedOut | LpResult::Stopped(_) => return Ok(infeasible(proven, None)),
            };
            match self.look_at(node, search, point, (&mut rounds, max_rounds), &mut proven)? {
                Step::Again => continue,
                Step::Done(done) => return Ok(done),
            }
        }
    }

    /// Separates, prices and checks one LP point of `node`.
    fn look_at(
        &mut self,
        node: &Node,
        search: &NodeContext,
        point: Point,
        (rounds, max_rounds): (&mut usize, usize),
        proven: &mut f64,
    ) -> Result<Step> {
        let prunes = search.prunes;
        let Point {
            core_objective,
            x,
            core_reduced,
            duals,
        } = point;
        // The core's value bounds nothing until the columns outside are priced; before that
        // it only steers (a core value that prunes is priced first).
        let pieces = self.tour.piece_values(&x);
        let integral = x.iter().all(|v| (v - v.round()).abs() <= INTEGRALITY);
        let found = if prunes(core_objective) {
            Vec::new()
        } else if integral {
            component_cuts(self.tg, &pieces)
        } else if *rounds < max_rounds {
            self.separate_cheaply(&pieces)
        } else {
            Vec::new() // enough rounds here: branch on this point
        };
        if self.add_cuts(found) > 0 {
            *rounds += 1;
            return Ok(self.after_a_round(search, core_objective, &duals, proven));
        }
        let priced = self.lp.price(core_objective, &core_reduced, &duals)?;
        *proven = proven.max(priced.bound);
        if priced.entered > 0 {
            return Ok(Step::Again);
        }
        // The root's families only at a point priced over every column, when the cheaper
        // families find nothing more: before that, pricing and those families still move it.
        if node.depth == 0 && !integral && !prunes(core_objective) && *rounds < max_rounds {
            let found = self.separate_at_root(&pieces, search.incumbent, core_objective)?;
            if self.add_cuts(found) > 0 {
                *rounds += 1;
                return Ok(self.after_a_round(search, core_objective, &duals, proven));
            }
        }
        let objective = priced.bound.min(core_objective);
        let mut reduced = priced.reduced;
        if node.depth == 0 {
            // Fixing and restriction read the root's reduced costs: exact ones.
            self.lp.exact_outside(&duals, &mut reduced);
        }
        let safe = self.lp.safe_bound(&duals, &node.fixes);
        if node.depth == 0 {
            self.root = Some(RootLp {
                objective,
                x: x.clone(),
                reduced: reduced.clone(),
                safe: safe.clone(),
                binding: self.lp.binding_cuts(&duals),
            });
        }
        if prunes(objective) {
            return Ok(Step::Done(NodeLp::Closed {
                proven: *proven,
                safe: safe.map(|s| s.value),
                why: "a node pruned by its LP without a safe bound",
            }));
        }
        if !integral && prunes(core_objective) {
            // Pruned on the core, not on the whole LP: separate this point after all.
            let found = if *rounds < max_rounds {
                self.separate_cheaply(&pieces)
            } else {
                Vec::new()
            };
            if self.add_cuts(found) > 0 {
                *rounds += 1;
                return Ok(Step::Again);
            }
        }
        if integral {
            if let Some(step) = self.check_integral_point(&x, &pieces)? {
                return Ok(step);
            }
        }
        Ok(Step::Done(NodeLp::Solved(SolvedNode {
            objective,
            x,
            integral,
            reduced,
            safe,
        })))
    }

    /// An integral LP point that is not yet a tour of the model: one that breaks a row beyond
    /// rounding (a cap HiGHS accepted within its tolerance) is excluded, or the node solved
    /// strictly; one with subtours the core value kept from separation gets its cuts. `None`
    /// when it is a tour.
    fn check_integral_point(&mut self, x: &[f64], pieces: &[f64]) -> Result<Option<Step>> {
        let rounded: Vec<f64> = x.iter().map(|v| v.round()).collect();
        if !self.lp.meets_rows(&rounded) {
            if rounded.iter().any(|&v| v != 0.0 && v != 1.0) {
                // No single row excludes just this point: solve the node strictly.
                if self.lp.strict() {
                    return Err(Error::Solver(
                        "an integral LP point with a column at 2 breaks a row beyond HiGHS's strictest tolerance".into(),
                    ));
                }
                self.lp.set_strict(true)?;
                return Ok(Some(Step::Again));
            }
            let ones: Vec<(usize, f64)> = rounded
                .iter()
                .enumerate()
                .filter(|(_, &v)| v == 1.0)
                .map(|(j, _)| (j, 1.0))
                .collect();
            let k = ones.len() as f64;
            self.lp.add_ranged_row(ones, f64::NEG_INFINITY, k - 1.0);
            return Ok(Some(Step::Again));
        }
        let subtours: Vec<Cut> = component_cuts(self.tg, pieces);
        if subtours.is_empty() {
            return Ok(None);
        }
        // Its subtours were not separated because the core value pruned: do it now.
        if self.add_cuts(subtours) == 0 {
            return Err(Error::Solver(
                "an integral LP point breaks a subtour cut that is in the LP".into(),
            ));
        }
        Ok(Some(Step::Again))
    }
}

/// Whether exact blossoms, separated at the root LP values `history`, have tailed off at
/// `objective`: the last [`EXACT_TAIL_ROUNDS`] rounds closed less than [`EXACT_TAIL_SHARE`]
/// of the gap to the `incumbent` there was before them (never without an incumbent or that
/// many rounds).
fn tails_off(history: &[f64], incumbent: Option<f64>, objective: f64) -> bool {
    let (Some(ub), Some(at)) = (incumbent, history.len().checked_sub(EXACT_TAIL_ROUNDS)) else {
        return false;
    };
    let then = history[at];
    objective - then < EXACT_TAIL_SHARE * (ub - then)
}

/// A node whose LP is infeasible (with the safe bound of its dual ray, if any), or stopped,
/// with the bound `proven` its LPs gave.
fn infeasible(proven: f64, safe: Option<f64>) -> NodeLp {
    NodeLp::Closed {
        proven,
        safe,
        why: "a node's LP was infeasible without a dual ray that proves it",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_blossoms_tail_off_when_their_last_rounds_close_little_of_the_gap() {
        // Gap 100 to the incumbent 200 five rounds ago: closing 4 of it tails off, 6 does not.
        let history = [100.0, 101.0, 102.0, 103.0, 104.0];
        assert!(tails_off(&history, Some(200.0), 104.0));
        assert!(!tails_off(&history, Some(200.0), 106.0));
        // The window is the last EXACT_TAIL_ROUNDS rounds: an early jump does not count.
        let later = [0.0, 100.0, 101.0, 102.0, 103.0, 104.0];
        assert!(tails_off(&later, Some(200.0), 104.0));
        // Too few rounds, or no incumbent: never.
        assert!(!tails_off(&history[1..], Some(200.0), 104.0));
        assert!(!tails_off(&history, None, 100.0));
    }
}
