//! Branch and cut for the tour model ([`crate::planning::model::tour`]), with HiGHS's dual simplex as the LP
//! solver (the `highs` crate: one LP kept across nodes, so each re-solve starts from the last
//! basis).
//!
//! At every node the LP is solved and the cuts it violates are added (exact subtour
//! separation by minimum cuts, then combs by the blossom heuristic) until it violates none;
//! the node is pruned when its bound reaches the incumbent, an integral tour becomes the
//! incumbent, and otherwise it branches on a column ([`super::branching`]). Nodes are taken best
//! bound first. Cuts are globally valid, so each one found stays in the LP for every node.
//! This is what a MILP solver without lazy constraints cannot do: HiGHS's own search would
//! accept integer points with subtours and need a new solve per round of cuts.
//! Reference: Padberg and Rinaldi, "A branch-and-cut algorithm for the resolution of
//! large-scale symmetric traveling salesman problems", SIAM Review 33 (1991).
//!
//! Every part of the tree it closes is closed by a safe bound as well ([`super::certificate`]),
//! so an optimum it proves is also certified, or says why not. The search reads top to bottom
//! in [`Search::run`]: take the least-bound node, solve its LP with cuts ([`super::node_lp`]),
//! keep an integral point, fix columns by reduced cost, branch.

use super::branching::{self, Branch, Pseudocosts};
use super::certificate::{CertificateLog, Certification};
use super::highs::MilpStatus;
pub use super::node_lp::RootLp;
use super::node_lp::{CutLp, NodeContext, NodeLp};
use super::open_nodes::{Node, OpenNodes};
use super::safe_bound::SafeBound;
use super::tour_lp::{core_columns, Lp, INTEGRALITY};
use crate::cancel::Until;
use crate::error::Result;
use crate::planning::cuts::{Cut, CutFamilies};
use crate::planning::model::tour::TourModel;
use crate::planning::reduction::terminal_graph::TerminalGraph;

/// Columns of each terminal in the LP's first core (see [`super::tour_lp`]).
const CORE_PER_TERMINAL: usize = 10;

/// What bounds one branch and cut.
#[derive(Debug, Clone, Copy, Default)]
pub struct SearchLimits {
    /// No LP solve starts after it.
    pub deadline: Until,
    /// HiGHS threads.
    pub threads: Option<u32>,
    /// Nodes solved at most; a search stopped by it ends `TimeLimit` with `node_limited`.
    pub node_limit: Option<usize>,
    /// Bytes the search may hold at most ([`CutLp::bytes`]), checked before each node and after
    /// each round of cuts; a search stopped by it ends `MemoryLimit`.
    pub memory_limit: Option<u64>,
    /// The cut families separated beyond subtour elimination.
    pub families: CutFamilies,
}

/// How a branch and cut ended.
#[derive(Debug, Clone)]
pub struct BranchCutOutcome {
    pub status: MilpStatus,
    /// Column values of the best tour found.
    pub values: Option<Vec<f64>>,
    pub objective: Option<f64>,
    /// Least bound of the nodes left open (the objective when optimal).
    pub dual_bound: Option<f64>,
    /// Branch-and-cut nodes solved.
    pub nodes: usize,
    /// The root's last LP, with every root cut: a valid bound for the whole stage.
    pub root: Option<RootLp>,
    /// Whether the node limit stopped it (its status is then `TimeLimit`).
    pub node_limited: bool,
    /// Whether its optimum is certified by safe bounds (`None` unless optimal).
    pub certification: Option<Certification>,
}

/// Branch and cut on `tour` (compiled without cuts) and the cuts in `cuts`, each a row of the
/// LP from the start; cuts found are appended to `cuts`. `incumbent` is a feasible tour's
/// column values, if one is known.
pub fn branch_and_cut(
    tg: &TerminalGraph,
    tour: &TourModel,
    cuts: &mut Vec<Cut>,
    incumbent: Option<Vec<f64>>,
    limits: &SearchLimits,
) -> Result<BranchCutOutcome> {
    search(tg, tour, cuts, incumbent, limits, Some(CORE_PER_TERMINAL))
}

/// [`branch_and_cut`] with only the cuts listed in `in_lp` (indices in `cuts`) as rows of its
/// first LP, the others in its pool: a search after a root starts from the root's binding cuts
/// ([`RootLp::binding`]) and has the root's bound, where every cut found there made its LP
/// (and each node's solve) several times larger.
pub fn branch_and_cut_from(
    tg: &TerminalGraph,
    tour: &TourModel,
    cuts: &mut Vec<Cut>,
    in_lp: &[usize],
    incumbent: Option<Vec<f64>>,
    limits: &SearchLimits,
) -> Result<BranchCutOutcome> {
    let mut flags = vec![false; cuts.len()];
    for &c in in_lp {
        flags[c] = true;
    }
    let core = Some(CORE_PER_TERMINAL);
    Search::new(tg, tour, cuts, flags, incumbent, limits, core)?.run()
}

/// [`branch_and_cut`] with the LP's first core of `core_per_terminal` columns a terminal
/// (`None`: every column in the LP from the start).
fn search(
    tg: &TerminalGraph,
    tour: &TourModel,
    cuts: &mut Vec<Cut>,
    incumbent: Option<Vec<f64>>,
    limits: &SearchLimits,
    core_per_terminal: Option<usize>,
) -> Result<BranchCutOutcome> {
    let every_cut = vec![true; cuts.len()];
    Search::new(
        tg,
        tour,
        cuts,
        every_cut,
        incumbent,
        limits,
        core_per_terminal,
    )?
    .run()
}

/// Why a search stopped before it was done.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Stop {
    /// The deadline passed, or a stop was requested.
    Time,
    /// The node limit was reached.
    Nodes,
    /// The memory limit was reached.
    Memory,
}

/// The root LP kept for reduced-cost fixing: its bound, point and reduced costs, and its safe
/// bound.
struct FixingRoot {
    objective: f64,
    x: Vec<f64>,
    reduced: Vec<f64>,
    safe: Option<SafeBound>,
}

/// One branch and cut under way.
struct Search<'a> {
    /// The LP with its cuts.
    cut: CutLp<'a>,
    limits: SearchLimits,
    /// The objective's coefficient of every column.
    costs: Vec<f64>,
    /// Every cost within `1e-9` of an integer: a bound above `best - 1` then prunes.
    integral_costs: bool,
    /// Every cost exactly an integer (the certificate's rule, stricter than pruning's).
    exactly_integral: bool,
    /// The incumbent: its value and column values.
    best: Option<(f64, Vec<f64>)>,
    heap: OpenNodes,
    next_id: usize,
    nodes: usize,
    fixing_root: Option<FixingRoot>,
    /// The incumbent value the last reduced-cost fixing used.
    fixed_for: Option<f64>,
    pseudocosts: Pseudocosts,
    stop: Option<Stop>,
    certificate: CertificateLog,
}

impl<'a> Search<'a> {
    fn new(
        tg: &'a TerminalGraph,
        tour: &'a TourModel,
        cuts: &'a mut Vec<Cut>,
        in_lp: Vec<bool>,
        incumbent: Option<Vec<f64>>,
        limits: &SearchLimits,
        core_per_terminal: Option<usize>,
    ) -> Result<Self> {
        let costs = tour.model.dense_objective();
        let integral_costs = costs.iter().all(|c| (c - c.round()).abs() <= 1e-9);
        let exactly_integral = super::safe_bound::exactly_integral(&costs);
        let core = core_columns(tg, tour, &costs, incumbent.as_deref(), core_per_terminal);
        let lp = Lp::new(
            tg,
            tour,
            cuts,
            &in_lp,
            limits.threads,
            limits.deadline,
            core,
        )?;
        let cut = CutLp::new(
            tg,
            tour,
            cuts,
            in_lp,
            lp,
            (limits.deadline, limits.memory_limit),
            limits.families,
        );
        let best = incumbent.map(|x| (value(&costs, &x), x));
        let mut heap = OpenNodes::default();
        heap.push(Node {
            bound: f64::NEG_INFINITY,
            certified: f64::NEG_INFINITY,
            depth: 0,
            id: 0,
            fixes: Vec::new(),
        });
        Ok(Search {
            pseudocosts: Pseudocosts::new(costs.len()),
            cut,
            limits: *limits,
            costs,
            integral_costs,
            exactly_integral,
            best,
            heap,
            next_id: 1,
            nodes: 0,
            fixing_root: None,
            fixed_for: None,
            stop: None,
            certificate: CertificateLog::new(),
        })
    }

    /// The search, node by node, best bound first.
    fn run(mut self) -> Result<BranchCutOutcome> {
        while let Some(node) = self.heap.pop() {
            if self.prunes(node.bound) {
                self.certificate
                    .close(Some(node.certified), "a node's bound from strong branching");
                continue;
            }
            if let Some(stop) = self.limit_before() {
                self.heap.push(node);
                self.stop = Some(stop);
                break;
            }
            self.nodes += 1;
            self.prepare_lp(&node)?;
            let (best, integral) = (&self.best, self.integral_costs);
            let context = NodeContext {
                prunes: &|bound| prunes(best, integral, bound),
                incumbent: best.as_ref().map(|b| b.0),
                open_bytes: self.heap.bytes(),
            };
            let ended = self.cut.solve_node(&node, &context)?;
            if self.cut.memory_stopped {
                self.stop = Some(Stop::Memory);
            }
            let solved = match ended {
                NodeLp::Solved(s) => s,
                NodeLp::Closed { proven, safe, why } => {
                    if self.stopped_inside(&node, proven) {
                        break;
                    }
                    self.certificate.close(safe, why);
                    continue;
                }
            };
            if node.depth == 0 {
                self.fixing_root = Some(FixingRoot {
                    objective: solved.objective,
                    x: solved.x.clone(),
                    reduced: solved.reduced.clone(),
                    safe: solved.safe.clone(),
                });
            }
            if solved.integral {
                self.certificate.close(
                    solved.safe.as_ref().map(|s| s.value),
                    "an integral node without a safe bound",
                );
                self.keep_tour(&solved.x);
            }
            self.fix_by_reduced_cost()?;
            if !solved.integral {
                self.branch(
                    &node,
                    &solved.x,
                    solved.objective,
                    solved.safe.map(|s| s.value),
                )?;
            }
        }
        Ok(self.outcome())
    }

    /// Whether `bound` proves that the subtree it bounds holds no better tour.
    fn prunes(&self, bound: f64) -> bool {
        prunes(&self.best, self.integral_costs, bound)
    }

    /// The limit that stops the search before it solves its next node, if one does.
    fn limit_before(&self) -> Option<Stop> {
        if self.limits.node_limit.is_some_and(|l| self.nodes >= l) {
            Some(Stop::Nodes)
        } else if self.limits.deadline.passed() {
            Some(Stop::Time)
        } else if self.over_memory() {
            Some(Stop::Memory)
        } else {
            None
        }
    }

    /// Whether the search holds more than its memory limit.
    fn over_memory(&self) -> bool {
        self.cut.over_memory(self.heap.bytes())
    }

    /// After a node's LPs ended without a point: whether a limit stopped them (the node is
    /// then reopened with the bound `proven` its LPs gave, and the search stops).
    fn stopped_inside(&mut self, node: &Node, proven: f64) -> bool {
        let memory = self.stop == Some(Stop::Memory);
        if !memory && !self.limits.deadline.passed() {
            return false;
        }
        self.heap.push(Node {
            bound: proven,
            fixes: node.fixes.clone(),
            ..*node
        });
        self.stop.get_or_insert(Stop::Time);
        true
    }

    /// Sets the LP to `node`'s bounds.
    fn prepare_lp(&mut self, node: &Node) -> Result<()> {
        let cut = &mut self.cut;
        cut.lp.set_strict(false)?;
        cut.lp.set_bounds(&node.fixes);
        Ok(())
    }

    /// Makes the integral point `x` the incumbent if it is better.
    fn keep_tour(&mut self, x: &[f64]) {
        let x: Vec<f64> = x.iter().map(|v| v.round()).collect();
        let v = value(&self.costs, &x);
        if self.best.as_ref().is_none_or(|(ub, _)| v < *ub) {
            self.best = Some((v, x));
        }
    }

    /// Reduced-cost fixing: a tour with column j away from its root LP value costs at least
    /// the root bound plus |reduced cost|, valid for the whole search (cuts only tighten). Run
    /// once per incumbent value; each column fixed closes its other side, by the root's safe
    /// bound in the certificate.
    fn fix_by_reduced_cost(&mut self) -> Result<()> {
        let ub = self.best.as_ref().map(|b| b.0);
        let Some(root) = self.fixing_root.take() else {
            return Ok(());
        };
        if ub.is_none() || ub == self.fixed_for {
            self.fixing_root = Some(root);
            return Ok(());
        }
        self.fixed_for = ub;
        for j in 0..root.x.len() {
            let (lo, hi) = (self.cut.lp.lower[j], self.cut.lp.upper[j]);
            if lo == hi {
                continue;
            }
            let rc = root.reduced[j];
            let (v, gain) = if root.x[j] <= lo + INTEGRALITY && self.prunes(root.objective + rc) {
                (lo, root.safe.as_ref().map(|s| s.reduced_low[j].max(0.0)))
            } else if root.x[j] >= hi - INTEGRALITY && self.prunes(root.objective - rc) {
                (
                    hi,
                    root.safe.as_ref().map(|s| (-s.reduced_high[j]).max(0.0)),
                )
            } else {
                continue;
            };
            let safe = root.safe.as_ref().zip(gain);
            let bound = safe.map(|(s, g)| super::directed::add_down(s.value, g));
            self.certificate.close(
                bound,
                "a column fixed by reduced cost without a safe root bound",
            );
            self.cut.lp.fix(j, v);
        }
        self.fixing_root = Some(root);
        self.cut.lp.compact()
    }

    /// Branches on a column of the fractional point `x` (value `objective`) of `node`, whose
    /// LP has the safe bound `safe`: pushes the children not pruned by their bounds.
    fn branch(&mut self, node: &Node, x: &[f64], objective: f64, safe: Option<f64>) -> Result<()> {
        let Branch {
            column: j,
            value: xj,
            child_bounds,
            child_safe,
        } = branching::choose(
            &mut self.cut.lp,
            &node.fixes,
            x,
            objective,
            &mut self.pseudocosts,
        )?;
        let (lo, hi) = self.cut.lp.bounds_under(&node.fixes, j);
        let parent = safe.unwrap_or(f64::NEG_INFINITY).max(node.certified);
        for (side, (clo, chi)) in [(xj.ceil(), hi), (lo, xj.floor())].into_iter().enumerate() {
            let certified = parent.max(child_safe[side]);
            if child_bounds[side] == f64::INFINITY || self.prunes(child_bounds[side]) {
                let why = "a child pruned by strong branching without a safe bound";
                self.certificate
                    .close(Some(certified).filter(|b| b.is_finite()), why);
                continue;
            }
            let mut fixes = node.fixes.clone();
            fixes.push((j, clo, chi));
            self.heap.push(Node {
                bound: child_bounds[side],
                certified,
                depth: node.depth + 1,
                id: self.next_id,
                fixes,
            });
            self.next_id += 1;
        }
        Ok(())
    }

    /// How the search ended: status, incumbent, bound and certificate.
    fn outcome(self) -> BranchCutOutcome {
        let open_bound = self
            .heap
            .iter()
            .map(|n| n.bound)
            .filter(|b| !self.prunes(*b))
            .fold(f64::INFINITY, f64::min);
        // Stopped by a limit: which one.
        let stopped = if self.stop == Some(Stop::Memory) {
            MilpStatus::MemoryLimit
        } else {
            MilpStatus::TimeLimit
        };
        let timed_out = self.stop.is_some();
        let (status, dual_bound) = if timed_out && open_bound.is_finite() {
            let b = self
                .best
                .as_ref()
                .map_or(open_bound, |(ub, _)| open_bound.min(*ub));
            // A Lagrangian bound can fall below zero (the correction for the columns outside
            // the core outweighing it); with costs of one sign, 0 bounds every tour.
            let nonnegative = self.costs.iter().all(|c| *c >= 0.0);
            (stopped, Some(if nonnegative { b.max(0.0) } else { b }))
        } else if timed_out && open_bound == f64::NEG_INFINITY {
            (stopped, None)
        } else {
            match &self.best {
                Some((ub, _)) => (MilpStatus::Optimal, Some(*ub)),
                None => (MilpStatus::Infeasible, None),
            }
        };
        let certification = match (&status, &self.best) {
            (MilpStatus::Optimal, Some((_, x))) => Some(self.certificate.verdict(
                &self.costs,
                x,
                self.exactly_integral,
            )),
            _ => None,
        };
        BranchCutOutcome {
            status,
            objective: self.best.as_ref().map(|b| b.0),
            values: self.best.map(|b| b.1),
            dual_bound,
            nodes: self.nodes,
            root: self.cut.root,
            node_limited: self.stop == Some(Stop::Nodes),
            certification,
        }
    }
}

/// Whether `bound` proves that a subtree holds no tour better than the incumbent `best`: with
/// `integral` costs (each within `1e-9` of an integer) a bound above `best - 1`.
fn prunes(best: &Option<(f64, Vec<f64>)>, integral: bool, bound: f64) -> bool {
    match best {
        None => false,
        Some((ub, _)) if integral => bound > ub - 1.0 + 1e-6,
        Some((ub, _)) => bound >= ub - 1e-9 * ub.abs().max(1.0),
    }
}

/// `sum c_j x_j`.
fn value(costs: &[f64], x: &[f64]) -> f64 {
    costs.iter().zip(x).map(|(c, v)| c * v).sum()
}

#[cfg(test)]
#[path = "branch_cut_tests.rs"]
mod tests;
