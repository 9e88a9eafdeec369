//! Tests of the safe bound and the certificate ([`super`], [`super::super::safe_bound`]): the
//! bound lies below the optimum that Held and Karp's DP computes (a second exact method) for
//! the LP's duals and for any perturbation of them, a perturbed dual makes a certificate fail
//! rather than lie, and the branch and cut certifies the optima it proves.

use super::super::branch_cut::{branch_and_cut, SearchLimits};
use super::super::highs::MilpStatus;
use super::super::safe_bound::certifies;
use super::super::test_tours::{lp_with, random_tour};
use super::super::tour_lp::{Lp, LpResult};
use crate::algo::held_karp::held_karp;
use crate::planning::cuts::Cut;
use crate::planning::model::formulation::StageObjective;
use crate::planning::model::tour::compile;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use rand::{Rng, SeedableRng};

/// The optimal tour (or path) through every terminal of `tg` by Held-Karp's DP on the pieces'
/// distances (one piece a pair in these instances).
fn dp_optimum(tg: &TerminalGraph) -> f64 {
    let n = tg.nodes.len();
    let mut cost = vec![f64::INFINITY; n * n];
    for p in &tg.pieces {
        let d = p.distance;
        cost[p.a * n + p.b] = cost[p.a * n + p.b].min(d);
        cost[p.b * n + p.a] = cost[p.b * n + p.a].min(d);
    }
    let c = |a: usize, b: usize| Some(cost[a * n + b]);
    let end = tg.end;
    let targets: Vec<usize> = (1..n).filter(|&v| v != end).collect();
    let (best, _) = held_karp(
        targets.len(),
        |i| c(0, targets[i]),
        |i, j| c(targets[i], targets[j]),
        |i| c(targets[i], end),
        (end != 0).then(|| c(0, end)).flatten(),
    )
    .expect("a complete graph has tours");
    best
}

/// The LP of `tg`'s distance stage with `cuts`, solved: its value and duals.
fn solved_lp(tg: &TerminalGraph, cuts: &[Cut]) -> (Lp, f64, Vec<f64>) {
    let tour = compile(tg, StageObjective::Distance, &[], &[]);
    let mut lp = lp_with(tg, &tour, cuts, &vec![true; cuts.len()], None);
    let LpResult::Optimal {
        objective, duals, ..
    } = lp.solve().unwrap()
    else {
        panic!("the LP of a complete graph is feasible")
    };
    (lp, objective, duals)
}

#[test]
fn safe_bounds_lie_below_the_optimum_for_the_duals_and_any_perturbation() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for seed in 0..200 {
        let n = 6 + (seed as usize % 6);
        let tg = random_tour(seed, n, seed % 2 == 0);
        let optimum = dp_optimum(&tg);
        // The LP with the cuts a search finds: tight, so a wrong bound would show.
        let tour = compile(&tg, StageObjective::Distance, &[], &[]);
        let mut cuts = Vec::new();
        let run = branch_and_cut(&tg, &tour, &mut cuts, None, &SearchLimits::default()).unwrap();
        assert_eq!(run.objective, Some(optimum), "seed {seed}");
        let (lp, objective, duals) = solved_lp(&tg, &cuts);
        let safe = lp.safe_bound(&duals, &[]).expect("finite bounds").value;
        assert!(safe <= optimum, "seed {seed}: {safe} above {optimum}");
        assert!(
            safe <= objective + 1e-9 * objective.abs().max(1.0),
            "seed {seed}"
        );
        assert!(
            objective - safe <= 1e-6 * objective.abs().max(1.0),
            "seed {seed}: {safe} far below {objective}"
        );
        for _ in 0..5 {
            let noisy: Vec<f64> = duals
                .iter()
                .map(|y| y + rng.random_range(-3.0..3.0))
                .collect();
            let bound = lp.safe_bound(&noisy, &[]).expect("finite bounds").value;
            assert!(
                bound <= optimum,
                "seed {seed}: perturbed {bound} above {optimum}"
            );
        }
    }
}

#[test]
fn a_perturbed_dual_makes_the_certificate_fail() {
    let mut checked = 0;
    for seed in 0..40 {
        let tg = random_tour(seed, 12, true);
        let optimum = dp_optimum(&tg);
        let tour = compile(&tg, StageObjective::Distance, &[], &[]);
        let mut cuts = Vec::new();
        branch_and_cut(&tg, &tour, &mut cuts, None, &SearchLimits::default()).unwrap();
        let (lp, _, duals) = solved_lp(&tg, &cuts);
        let safe = lp.safe_bound(&duals, &[]).unwrap().value;
        if !certifies(safe, optimum, true) {
            continue; // the LP with these cuts does not close the gap: nothing to perturb
        }
        // The dual of the first degree row, moved: still a valid bound, too weak to certify.
        let mut wrong = duals.clone();
        let degree = lp
            .rows
            .iter()
            .position(|r| r.1 == r.2)
            .expect("degree rows");
        wrong[degree] += 25.0;
        let weaker = lp.safe_bound(&wrong, &[]).unwrap().value;
        assert!(weaker <= optimum, "seed {seed}");
        assert!(
            !certifies(weaker, optimum, true),
            "seed {seed}: {weaker} still certifies {optimum}"
        );
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} instances closed at the LP");
}

#[test]
fn the_branch_and_cut_certifies_the_optima_it_proves() {
    let mut certified = 0;
    let total = 30;
    for seed in 0..total {
        let n = 10 + (seed as usize % 8);
        let tg = random_tour(seed, n, seed % 3 != 0);
        let optimum = dp_optimum(&tg);
        let tour = compile(&tg, StageObjective::Distance, &[], &[]);
        let run =
            branch_and_cut(&tg, &tour, &mut Vec::new(), None, &SearchLimits::default()).unwrap();
        assert_eq!(run.status, MilpStatus::Optimal, "seed {seed}");
        assert_eq!(run.objective, Some(optimum), "seed {seed}");
        let c = run
            .certification
            .expect("an optimal search says whether it is certified");
        if let Some(b) = c.bound {
            assert!(
                b <= optimum,
                "seed {seed}: certified bound {b} above {optimum}"
            );
        }
        if c.certified {
            assert!(
                c.bound.is_some_and(|b| b > optimum - 1.0),
                "seed {seed}: {c:?}"
            );
            certified += 1;
        } else {
            assert!(
                c.note.is_some(),
                "seed {seed}: uncertified without a reason"
            );
        }
    }
    assert!(
        certified * 10 >= total * 9,
        "{certified} of {total} certified"
    );
}

#[test]
fn a_bounded_solve_stops_at_its_limit_and_its_duals_bound_the_child_below_its_optimum() {
    let mut stopped = 0;
    for seed in 0..40 {
        let n = 10 + (seed as usize % 4);
        let tg = random_tour(seed, n, seed % 2 == 0);
        let tour = compile(&tg, StageObjective::Distance, &[], &[]);
        let mut cuts = Vec::new();
        let root = SearchLimits {
            node_limit: Some(1),
            ..SearchLimits::default()
        };
        branch_and_cut(&tg, &tour, &mut cuts, None, &root).unwrap();
        let (mut lp, _, _) = solved_lp(&tg, &cuts);
        let Ok(LpResult::Optimal { x, reduced, .. }) = lp.solve() else {
            panic!("seed {seed}: solved once, solved again")
        };
        // A child far from the parent: the unused column of least reduced cost forced in.
        let j = (0..x.len())
            .filter(|&j| x[j] < 1e-9)
            .min_by(|&a, &b| reduced[a].total_cmp(&reduced[b]))
            .expect("a tour leaves columns unused");
        let child = [(j, 1.0, 1.0)];
        lp.set_bounds(&child);
        let bounded = lp.solve_bounded(1).unwrap();
        let iterations = super::super::highs_rows::iterations(lp.model()).unwrap();
        assert!(iterations <= 1, "seed {seed}: {iterations} iterations");
        let optimum = match lp.solve().unwrap() {
            LpResult::Optimal { objective, .. } => objective,
            LpResult::Infeasible { .. } => f64::INFINITY,
            _ => panic!("seed {seed}: the child's LP ends optimal or infeasible"),
        };
        if let LpResult::Stopped(Some(partial)) = bounded {
            stopped += 1;
            let safe = lp
                .safe_bound(&partial.duals, &child)
                .expect("finite bounds")
                .value;
            let slack = 1e-9 * optimum.abs().max(1.0);
            assert!(
                safe <= optimum + slack,
                "seed {seed}: {safe} above {optimum}"
            );
            assert!(
                partial.estimate <= optimum + 1e-6 * optimum.abs().max(1.0),
                "seed {seed}"
            );
        }
    }
    assert!(
        stopped >= 20,
        "only {stopped} of 40 bounded solves stopped at one iteration"
    );
}
