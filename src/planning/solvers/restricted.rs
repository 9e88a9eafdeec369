//! Branch and cut on a restriction first. The root LP's reduced costs bound every tour: one
//! using column `j` (at zero in the root LP) costs at least `z + rc_j`, with `z` the root
//! bound. So the columns with `rc_j <= tau` hold every tour cheaper than `z + tau`, and the
//! optimum over them is the optimum over all columns as soon as it costs at most `z + tau`.
//! With few columns the search is fast and finds a near-optimal tour early; if its value
//! exceeds `z + tau`, it is the incumbent of the search over all columns, whose
//! reduced-cost fixing then keeps only columns with `rc_j <= value - z`.
//!
//! This is the column elimination of exact TSP codes (Held and Karp's bound, Padberg and
//! Rinaldi's "fixing and setting"), here applied before the search so that the first
//! incumbent is good: with many Pareto pieces per pair, a search started from a poor tour
//! solves most of its LPs over columns that a good tour would have fixed at zero.

use super::branch_cut::{
    branch_and_cut, branch_and_cut_from, BranchCutOutcome, RootLp, SearchLimits,
};
use super::certificate::Certification;
use super::directed::add_down;
use super::highs::MilpStatus;
use super::safe_bound::exactly_integral;
use crate::error::Result;
use crate::planning::cuts::Cut;
use crate::planning::model::tour::TourModel;
use crate::planning::reduction::terminal_graph::TerminalGraph;

/// A heuristic given the root LP: a feasible tour's column values, if it finds one.
pub type Polish<'a> = &'a dyn Fn(&RootLp) -> Option<Vec<f64>>;

/// Columns per terminal in the first restriction the reduced engine asks for.
pub(crate) const COLUMNS_PER_TERMINAL: usize = 8;
/// The restriction grows by this factor (in columns) while it holds no tour.
const GROWTH: usize = 4;

/// [`branch_and_cut`] over the columns of small root reduced cost first (see the module
/// documentation), the `first` of least reduced cost to begin with (none with at most twice
/// that many columns); the outcome is that of the whole model, with its root LP. `tour` is the
/// model without cuts; the root's search starts with every cut in `cuts`, the searches after
/// it with the root's binding cuts (the others in their pool), and each adds the ones it finds.
/// `polish`, given the root LP, may return a feasible tour (column values): the better of it
/// and the root's incumbent goes on.
#[allow(clippy::too_many_arguments)]
pub fn branch_and_cut_restricted(
    tg: &TerminalGraph,
    tour: &TourModel,
    cuts: &mut Vec<Cut>,
    incumbent: Option<Vec<f64>>,
    polish: Option<Polish>,
    limits: &SearchLimits,
    first: usize,
) -> Result<BranchCutOutcome> {
    let open: Vec<usize> = (0..tour.model.columns.len())
        .filter(|&j| tour.model.columns[j].upper > 0.0)
        .collect();
    if open.len() <= 2 * first {
        return branch_and_cut(tg, tour, cuts, incumbent, limits);
    }
    let root_limits = SearchLimits {
        node_limit: Some(1),
        ..*limits
    };
    let at_root = branch_and_cut(tg, tour, cuts, incumbent, &root_limits)?;
    let (true, Some(root)) = (at_root.node_limited, at_root.root.clone()) else {
        // Decided at the root (or out of time): nothing to restrict.
        return Ok(at_root);
    };
    if limits.deadline.passed() {
        // The root ended at the deadline: a restricted search would build its LP, every cut a
        // row (seconds on 1,000 cities), only to stop before its first node.
        let nodes = at_root.nodes;
        return Ok(whole(at_root, nodes, root));
    }
    let mut nodes = at_root.nodes;
    let costs = tour.model.dense_objective();
    let value = |x: &[f64]| -> f64 { costs.iter().zip(x).map(|(c, v)| c * v).sum() };
    let mut best = at_root.values.clone();
    if let Some(polished) = polish.and_then(|p| p(&root)) {
        if best.as_ref().is_none_or(|b| value(&polished) < value(b)) {
            best = Some(polished);
        }
    }
    let reduced = |j: usize| {
        if root.x[j] <= 1e-9 {
            root.reduced[j].max(0.0)
        } else {
            0.0
        }
    };
    let mut sorted: Vec<f64> = open.iter().map(|&j| reduced(j)).collect();
    sorted.sort_by(f64::total_cmp);
    let largest = *sorted
        .last()
        .expect("more columns than the first restriction");
    let mut kept = first;
    let mut tau = sorted[kept.min(sorted.len() - 1)];
    loop {
        let mut restricted = tour.clone();
        for &j in &open {
            if reduced(j) > tau {
                restricted.model.columns[j].upper = 0.0;
            }
        }
        let start = best.clone().filter(|x| {
            x.iter()
                .zip(&restricted.model.columns)
                .all(|(v, c)| *v <= c.upper)
        });
        let mut run = branch_and_cut_from(tg, &restricted, cuts, &root.binding, start, limits)?;
        nodes += run.nodes;
        match (run.status, run.objective) {
            (MilpStatus::Optimal, Some(v)) => {
                // Every tour outside costs more than z + tau.
                let margin = 1e-6 * v.abs().max(1.0);
                if v <= root.objective + tau - margin || tau >= largest {
                    let excluded = open.iter().copied().filter(|&j| reduced(j) > tau);
                    run.certification = extend_certificate(&run, &root, excluded, &costs);
                    return Ok(whole(run, nodes, root));
                }
                if limits.deadline.passed() {
                    // No time for the search over all columns: tours outside the restriction
                    // cost more than z + tau, those inside at least v.
                    run.status = MilpStatus::TimeLimit;
                    run.certification = None;
                    run.dual_bound = Some(v.min(root.objective + tau));
                    return Ok(whole(run, nodes, root));
                }
                best = run.values.take();
                break;
            }
            (MilpStatus::Infeasible, _) if tau < largest => {
                kept = (kept.max(1) * GROWTH).min(sorted.len() - 1);
                tau = sorted[kept];
            }
            (MilpStatus::TimeLimit | MilpStatus::MemoryLimit, _) => {
                // Tours outside cost more than z + tau; those inside at least the run's bound.
                let outside = root.objective + tau;
                run.dual_bound = Some(run.dual_bound.map_or(root.objective, |b| b.min(outside)));
                // The run may have stopped before finding a tour as good as the one it was not
                // given (it uses a column outside the restriction): keep the better.
                keep_better(&mut run, best, &costs);
                return Ok(whole(run, nodes, root));
            }
            // Infeasible over all columns.
            _ => return Ok(whole(run, nodes, root)),
        }
    }
    let full = branch_and_cut_from(tg, tour, cuts, &root.binding, best, limits)?;
    let root = full.root.clone().unwrap_or(root);
    let nodes = nodes + full.nodes;
    Ok(whole(full, nodes, root))
}

/// The certificate of `run`, an optimum over a restriction, for the whole model: a tour using
/// an `excluded` column (at zero in the root LP) costs at least the root's safe bound plus
/// that column's safe reduced cost ([`super::safe_bound::SafeBound`]).
fn extend_certificate(
    run: &BranchCutOutcome,
    root: &RootLp,
    mut excluded: impl Iterator<Item = usize>,
    costs: &[f64],
) -> Option<Certification> {
    let inside = run.certification.clone()?;
    let Some(first) = excluded.next() else {
        return Some(inside);
    };
    let (true, Some(bound), Some(x)) = (inside.certified, inside.bound, run.values.as_ref()) else {
        return Some(inside);
    };
    let Some(safe) = &root.safe else {
        return Some(Certification::not(
            "columns left out by the root's reduced costs, without a safe root bound",
        ));
    };
    let least = std::iter::once(first)
        .chain(excluded)
        .map(|j| add_down(safe.value, safe.reduced_low[j].max(0.0)))
        .fold(f64::INFINITY, f64::min);
    let floor = bound.min(least);
    Some(Certification::judged(
        floor,
        costs,
        x,
        exactly_integral(costs),
        "the least safe bound, with the columns the root's reduced costs left out,",
    ))
}

/// Makes `tour` (column values) the outcome's incumbent if it has none or a worse one.
fn keep_better(run: &mut BranchCutOutcome, tour: Option<Vec<f64>>, costs: &[f64]) {
    let Some(x) = tour else { return };
    let value: f64 = costs.iter().zip(&x).map(|(c, v)| c * v).sum();
    if run.objective.is_none_or(|v| value < v) {
        run.objective = Some(value);
        run.values = Some(x);
        run.dual_bound = run.dual_bound.map(|b| b.min(value));
    }
}

/// An outcome as one of the whole model: all nodes counted, the whole model's root LP.
fn whole(run: BranchCutOutcome, nodes: usize, root: RootLp) -> BranchCutOutcome {
    BranchCutOutcome {
        nodes,
        root: Some(root),
        node_limited: false,
        ..run
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::model::formulation::StageObjective;
    use crate::planning::model::tour::compile;
    use crate::planning::solvers::test_tours::{index_order_tour, random_tour};

    #[test]
    fn a_search_stopped_early_keeps_the_tour_it_was_given() {
        for seed in 0..12 {
            let tg = random_tour(seed, 40, true);
            let model = &compile(&tg, StageObjective::Distance, &[], &[]);
            let given = index_order_tour(&tg);
            let value: f64 = model
                .model
                .dense_objective()
                .iter()
                .zip(&given)
                .map(|(c, v)| c * v)
                .sum();
            let limits = SearchLimits {
                node_limit: Some(1),
                ..SearchLimits::default()
            };
            let mut cuts = Vec::new();
            let run =
                branch_and_cut_restricted(&tg, model, &mut cuts, Some(given), None, &limits, 60)
                    .unwrap();
            let found = run.objective.expect("the given tour at least");
            assert!(
                found <= value + 1e-9,
                "seed {seed}: {found} above the given {value}"
            );
            assert!(run.values.is_some());
            if let Some(b) = run.dual_bound {
                assert!(b <= found + 1e-9);
            }
        }
    }

    #[test]
    fn a_polished_tour_goes_on_as_the_incumbent() {
        let mut needed = 0;
        for seed in 0..8 {
            let tg = random_tour(seed, 40, true);
            let model = &compile(&tg, StageObjective::Distance, &[], &[]);
            let limits = SearchLimits::default();
            let whole = branch_and_cut(&tg, model, &mut Vec::new(), None, &limits).unwrap();
            let optimum = whole.values.clone().unwrap();
            // One node a search: the restricted search cannot find the optimum itself.
            let limits = SearchLimits {
                node_limit: Some(1),
                ..SearchLimits::default()
            };
            let given = index_order_tour(&tg);
            let run = |polish: Option<Polish>| {
                branch_and_cut_restricted(
                    &tg,
                    model,
                    &mut Vec::new(),
                    Some(given.clone()),
                    polish,
                    &limits,
                    60,
                )
                .unwrap()
            };
            let without = run(None);
            let with = run(Some(&|_: &RootLp| Some(optimum.clone())));
            assert_eq!(with.objective, whole.objective, "seed {seed}");
            if without.objective != whole.objective {
                needed += 1;
            }
        }
        assert!(
            needed > 0,
            "every search found the optimum without the polish"
        );
    }

    #[test]
    fn every_first_restriction_gives_the_optimum_of_the_whole_model() {
        for seed in 0..12 {
            let tg = random_tour(seed, 40, seed % 2 == 0);
            let model = &compile(&tg, StageObjective::Distance, &[], &[]);
            let limits = SearchLimits::default();
            let whole = branch_and_cut(&tg, model, &mut Vec::new(), None, &limits).unwrap();
            assert_eq!(whole.status, MilpStatus::Optimal);
            // From a restriction too small to hold a tour, through one that holds a tour
            // above z + tau, to one that holds the optimum.
            for first in [0, 60, 150, 300] {
                let mut cuts = Vec::new();
                let run =
                    branch_and_cut_restricted(&tg, model, &mut cuts, None, None, &limits, first)
                        .unwrap();
                assert_eq!(run.status, MilpStatus::Optimal, "seed {seed} first {first}");
                assert_eq!(run.objective, whole.objective, "seed {seed} first {first}");
                assert!(run.root.is_some());
                let x = run.values.unwrap();
                crate::planning::solvers::highs::check_point(
                    &compile(&tg, StageObjective::Distance, &[], &cuts).model,
                    &x,
                    run.objective.unwrap(),
                )
                .unwrap();
            }
        }
    }
}
