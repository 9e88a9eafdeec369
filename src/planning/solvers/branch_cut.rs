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

use super::branching::{self, Branch, Pseudocosts};
use super::highs::MilpStatus;
use super::open_nodes::{Node, OpenNodes};
use super::tour_lp::{core_columns, Lp, LpResult, INTEGRALITY};
use crate::error::{Error, Result};
use crate::planning::model::tour::{component_cuts, fractional_cuts, Cut, TerminalSet, TourModel};
use crate::planning::reduction::terminal_graph::TerminalGraph;
use std::collections::HashMap;
use std::time::Instant;

/// Separation rounds per node at most (the root's are not limited but by `MAX_ROOT_ROUNDS`).
const MAX_NODE_ROUNDS: usize = 30;
const MAX_ROOT_ROUNDS: usize = 2000;
/// Columns of each terminal in the LP's first core (see [`super::tour_lp`]).
const CORE_PER_TERMINAL: usize = 10;
/// Optimal solves a cut's dual must stay zero for before it is purged from the LP.
const PURGE_AGE: u32 = 200;
/// Cuts purged at once at least (a rebuild costs the warm basis).
const PURGE_AT_LEAST: usize = 100;

/// What bounds one branch and cut.
#[derive(Debug, Clone, Copy, Default)]
pub struct SearchLimits {
    /// No LP solve starts after it.
    pub deadline: Option<Instant>,
    /// HiGHS threads.
    pub threads: Option<u32>,
    /// Nodes solved at most; a search stopped by it ends `TimeLimit` with `node_limited`.
    pub node_limit: Option<usize>,
    /// Bytes the search may hold at most ([`search_bytes`]), checked before each node and after
    /// each round of cuts; a search stopped by it ends `MemoryLimit`.
    pub memory_limit: Option<u64>,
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
}

/// An optimal LP point of the root and its reduced costs, by column: a tour using column `j`
/// (at zero in `x`) costs at least `objective + reduced[j]` (LP duality).
#[derive(Debug, Clone)]
pub struct RootLp {
    pub objective: f64,
    pub x: Vec<f64>,
    pub reduced: Vec<f64>,
}

/// Bytes a search holds, estimated: its LP ([`Lp::bytes`], with HiGHS's copy), its open nodes
/// (`open`) and its cuts (with their index by sets).
fn search_bytes(lp: &Lp, open: u64, cuts: &[Cut]) -> u64 {
    let cuts: usize = cuts
        .iter()
        .map(|c| {
            let sets: usize = c.sets.iter().map(|s| 24 + 8 * s.len()).sum();
            // The sets twice: in the list and as the key of the index by sets.
            std::mem::size_of::<Cut>() + 2 * sets + 48
        })
        .sum();
    lp.bytes() + open + cuts as u64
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
    let SearchLimits {
        deadline,
        threads,
        node_limit,
        memory_limit,
    } = *limits;
    let over_memory = |lp: &Lp, open: u64, cuts: &[Cut]| {
        memory_limit.is_some_and(|l| search_bytes(lp, open, cuts) > l)
    };
    let mut memory_limited = false;
    let objective_coefs = tour.model.dense_objective();
    // With integral costs every tour costs an integer, so a bound above `best - 1` prunes.
    let integral_costs = objective_coefs
        .iter()
        .all(|c| (c - c.round()).abs() <= 1e-9);
    let value = |x: &[f64]| -> f64 { objective_coefs.iter().zip(x).map(|(c, v)| c * v).sum() };
    let core = core_columns(
        tg,
        tour,
        &objective_coefs,
        incumbent.as_deref(),
        core_per_terminal,
    );
    let mut best: Option<(f64, Vec<f64>)> = incumbent.map(|x| (value(&x), x));
    let prunes = |bound: f64, best: &Option<(f64, Vec<f64>)>| match best {
        None => false,
        Some((ub, _)) if integral_costs => bound > ub - 1.0 + 1e-6,
        Some((ub, _)) => bound >= ub - 1e-9 * ub.abs().max(1.0),
    };
    let mut lp = Lp::new(tg, tour, cuts, threads, deadline, core)?;
    // Whether each cut is in the LP (purged ones are not, until violated again).
    let mut in_lp = vec![true; cuts.len()];
    // Each cut's index by its sets (they determine its right-hand side).
    let mut index_of: HashMap<Vec<TerminalSet>, usize> = cuts
        .iter()
        .enumerate()
        .map(|(i, c)| (c.sets.clone(), i))
        .collect();
    let mut add_cuts =
        |lp: &mut Lp, cuts: &mut Vec<Cut>, in_lp: &mut Vec<bool>, found: Vec<Cut>| -> usize {
            let mut added = 0;
            for cut in found {
                let index = match index_of.get(&cut.sets) {
                    Some(&i) if in_lp[i] => continue,
                    Some(&i) => i,
                    None => {
                        index_of.insert(cut.sets.clone(), cuts.len());
                        cuts.push(cut);
                        in_lp.push(false);
                        cuts.len() - 1
                    }
                };
                lp.add_cut(tg, &cuts[index], index);
                in_lp[index] = true;
                added += 1;
            }
            added
        };
    let mut heap = OpenNodes::default();
    heap.push(Node {
        bound: f64::NEG_INFINITY,
        depth: 0,
        id: 0,
        fixes: Vec::new(),
    });
    let mut next_id = 1;
    let mut nodes = 0;
    let mut root_lp: Option<(f64, Vec<f64>, Vec<f64>)> = None;
    let mut root: Option<RootLp> = None;
    // The incumbent value the last reduced-cost fixing used.
    let mut fixed_for: Option<f64> = None;
    let mut timed_out = false;
    let mut node_limited = false;
    let mut pseudocosts = Pseudocosts::new(objective_coefs.len());
    while let Some(node) = heap.pop() {
        if prunes(node.bound, &best) {
            continue;
        }
        if node_limit.is_some_and(|l| nodes >= l) {
            heap.push(node);
            timed_out = true;
            node_limited = true;
            break;
        }
        if crate::interrupt::should_stop(deadline) {
            heap.push(node);
            timed_out = true;
            break;
        }
        if over_memory(&lp, heap.bytes(), cuts) {
            heap.push(node);
            timed_out = true;
            memory_limited = true;
            break;
        }
        nodes += 1;
        // Cuts slack for long are purged once they are a quarter of the rows: each LP solve
        // costs HiGHS a pass over the whole matrix.
        if lp.aged_cuts(PURGE_AGE) >= (lp.rows.len() / 4).max(PURGE_AT_LEAST) {
            for c in lp.purge(PURGE_AGE)? {
                in_lp[c] = false;
            }
        }
        lp.set_strict(false)?;
        lp.set_bounds(&node.fixes);
        let max_rounds = if node.depth == 0 {
            MAX_ROOT_ROUNDS
        } else {
            MAX_NODE_ROUNDS
        };
        // Rounds of fractional separation are limited; an integral point is separated until it
        // is a tour that meets every row (each round adds a cut it violates, so this ends).
        let mut rounds = 0;
        // The best bound this node's LPs proved so far (Lagrangian, every column priced): what
        // it keeps if a limit stops it before its cuts are done.
        let mut proven = node.bound;
        let solved = loop {
            let (core_objective, x, core_reduced, duals) = match lp.solve()? {
                LpResult::Optimal {
                    objective,
                    mut x,
                    reduced,
                    duals,
                } => {
                    // Into the node's bounds: HiGHS may step outside them within its tolerance,
                    // and a branch from outside would repeat the node.
                    for (j, v) in x.iter_mut().enumerate() {
                        let (lo, hi) = lp.node_bounds(j);
                        *v = v.clamp(lo, hi);
                    }
                    (objective, x, reduced, duals)
                }
                // Infeasible on the core: the whole LP decides.
                LpResult::Infeasible if lp.enter_all()? => continue,
                LpResult::Infeasible => break None,
                // The deadline check below keeps the node open.
                LpResult::TimedOut => break None,
            };
            // The core's value bounds nothing until the columns outside are priced; before
            // that it only steers (a core value that prunes is priced first).
            let pieces = tour.piece_values(&x);
            let integral = x.iter().all(|v| (v - v.round()).abs() <= INTEGRALITY);
            let found = if prunes(core_objective, &best) {
                Vec::new()
            } else if integral {
                component_cuts(tg, &pieces)
            } else if rounds < max_rounds {
                fractional_cuts(tg, &pieces)
            } else {
                Vec::new() // enough rounds here: branch on this point
            };
            if add_cuts(&mut lp, cuts, &mut in_lp, found) > 0 {
                rounds += 1;
                let out_of_time = crate::interrupt::should_stop(deadline);
                memory_limited = !out_of_time && over_memory(&lp, heap.bytes(), cuts);
                if out_of_time || memory_limited {
                    // The new rows have no dual yet; the core is that of this solve.
                    proven = proven.max(lp.corrected_bound(core_objective, &duals));
                    break None;
                }
                continue;
            }
            let priced = lp.price(core_objective, &core_reduced, &duals)?;
            proven = proven.max(priced.bound);
            if priced.entered > 0 {
                continue;
            }
            let objective = priced.bound.min(core_objective);
            let reduced = priced.reduced;
            if node.depth == 0 {
                root = Some(RootLp {
                    objective,
                    x: x.clone(),
                    reduced: reduced.clone(),
                });
            }
            if prunes(objective, &best) {
                break None;
            }
            if !integral && prunes(core_objective, &best) {
                // Pruned on the core, not on the whole LP: separate this point after all.
                let found = if rounds < max_rounds {
                    fractional_cuts(tg, &pieces)
                } else {
                    Vec::new()
                };
                if add_cuts(&mut lp, cuts, &mut in_lp, found) > 0 {
                    rounds += 1;
                    continue;
                }
            }
            let rounded: Vec<f64> = x.iter().map(|v| v.round()).collect();
            if integral && !lp.meets_rows(&rounded) {
                // A tour HiGHS accepts within its tolerance but that breaks a row (a cap)
                // beyond rounding: exclude just that tour and solve the node again.
                if rounded.iter().any(|&v| v != 0.0 && v != 1.0) {
                    // No single row excludes just this point: solve the node strictly.
                    if lp.strict() {
                        return Err(Error::Solver(
                            "an integral LP point with a column at 2 breaks a row beyond HiGHS's strictest tolerance".into(),
                        ));
                    }
                    lp.set_strict(true)?;
                    continue;
                }
                let ones: Vec<(usize, f64)> = rounded
                    .iter()
                    .enumerate()
                    .filter(|(_, &v)| v == 1.0)
                    .map(|(j, _)| (j, 1.0))
                    .collect();
                let k = ones.len() as f64;
                lp.add_ranged_row(ones, f64::NEG_INFINITY, k - 1.0);
                continue;
            }
            let subtours = if integral {
                component_cuts(tg, &pieces)
            } else {
                Vec::new()
            };
            if !subtours.is_empty() {
                // Its subtours were not separated because the core value pruned: do it now.
                if add_cuts(&mut lp, cuts, &mut in_lp, subtours) == 0 {
                    return Err(Error::Solver(
                        "an integral LP point breaks a subtour cut that is in the LP".into(),
                    ));
                }
                continue;
            }
            break Some((objective, x, integral, reduced));
        };
        let Some((objective, x, integral, reduced)) = solved else {
            if memory_limited || crate::interrupt::should_stop(deadline) {
                // Not finished: keep the node open with the best bound its LPs proved.
                heap.push(Node {
                    bound: proven,
                    ..node
                });
                timed_out = true;
                break;
            }
            continue; // infeasible or pruned
        };
        if node.depth == 0 {
            root_lp = Some((objective, x.clone(), reduced));
        }
        if integral {
            let x: Vec<f64> = x.iter().map(|v| v.round()).collect();
            let v = value(&x);
            if best.as_ref().is_none_or(|(ub, _)| v < *ub) {
                best = Some((v, x));
            }
        }
        // Reduced-cost fixing: a tour with column j away from its root LP value costs at least
        // the root bound plus |reduced cost|, valid for the whole search (cuts only tighten).
        let ub = best.as_ref().map(|b| b.0);
        if let (Some((root, rx, rc)), true) = (&root_lp, ub.is_some() && ub != fixed_for) {
            fixed_for = ub;
            for j in 0..rx.len() {
                if lp.lower[j] == lp.upper[j] {
                    continue;
                }
                if rx[j] <= lp.lower[j] + INTEGRALITY && prunes(root + rc[j], &best) {
                    let v = lp.lower[j];
                    lp.fix(j, v);
                } else if rx[j] >= lp.upper[j] - INTEGRALITY && prunes(root - rc[j], &best) {
                    let v = lp.upper[j];
                    lp.fix(j, v);
                }
            }
            lp.compact()?;
        }
        if integral {
            continue;
        }
        let Branch {
            column: j,
            value: xj,
            child_bounds,
        } = branching::choose(&mut lp, &node.fixes, &x, objective, &mut pseudocosts)?;
        let (lo, hi) = lp.bounds_under(&node.fixes, j);
        for (side, (clo, chi)) in [(xj.ceil(), hi), (lo, xj.floor())].into_iter().enumerate() {
            if child_bounds[side] == f64::INFINITY || prunes(child_bounds[side], &best) {
                continue;
            }
            let mut fixes = node.fixes.clone();
            fixes.push((j, clo, chi));
            heap.push(Node {
                bound: child_bounds[side],
                depth: node.depth + 1,
                id: next_id,
                fixes,
            });
            next_id += 1;
        }
    }
    let open_bound = heap
        .iter()
        .map(|n| n.bound)
        .filter(|b| !prunes(*b, &best))
        .fold(f64::INFINITY, f64::min);
    // Stopped by a limit: which one.
    let stopped = if memory_limited {
        MilpStatus::MemoryLimit
    } else {
        MilpStatus::TimeLimit
    };
    let (status, dual_bound) = if timed_out && open_bound.is_finite() {
        let b = best
            .as_ref()
            .map_or(open_bound, |(ub, _)| open_bound.min(*ub));
        // A Lagrangian bound can fall below zero (the correction for the columns outside the
        // core outweighing it); with costs of one sign, 0 bounds every tour.
        let nonnegative = objective_coefs.iter().all(|c| *c >= 0.0);
        (stopped, Some(if nonnegative { b.max(0.0) } else { b }))
    } else if timed_out && open_bound == f64::NEG_INFINITY {
        (stopped, None)
    } else {
        match &best {
            Some((ub, _)) => (MilpStatus::Optimal, Some(*ub)),
            None => (MilpStatus::Infeasible, None),
        }
    };
    Ok(BranchCutOutcome {
        status,
        objective: best.as_ref().map(|b| b.0),
        values: best.map(|b| b.1),
        dual_bound,
        nodes,
        root,
        node_limited,
    })
}

#[cfg(test)]
#[path = "branch_cut_tests.rs"]
mod tests;
