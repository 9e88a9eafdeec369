//! Tests of the branch and cut ([`super`]).

use super::*;
use crate::planning::model::formulation::{Cap, Criterion, StageObjective};
use crate::planning::model::tour::compile;
use crate::planning::solvers::test_tours::{index_order_tour, lp_with, random_tour};
use crate::planning::solvers::tour_lp::LpResult;

/// The search over every column from the start, without a limit or a first tour.
fn without_limits(tg: &TerminalGraph, tour: &TourModel) -> BranchCutOutcome {
    search(
        tg,
        tour,
        &mut Vec::new(),
        None,
        &SearchLimits::default(),
        None,
    )
    .unwrap()
}

#[test]
fn pricing_reduced_costs_are_highs_reduced_costs() {
    let tg = random_tour(3, 25, true);
    let tour = compile(&tg, StageObjective::Distance, &[], &[]);
    let mut lp = lp_with(&tg, &tour, &[], &[], None);
    let LpResult::Optimal {
        objective,
        reduced,
        duals,
        ..
    } = lp.solve().unwrap()
    else {
        panic!("the degree LP of a complete graph is feasible")
    };
    let priced = lp.price(objective, &reduced, &duals).unwrap();
    assert_eq!(priced.entered, 0);
    for (j, r) in reduced.iter().enumerate() {
        let mine = lp.costs[j]
            - lp.rows
                .iter()
                .zip(&duals)
                .flat_map(|((t, _, _), y)| t.iter().filter(|e| e.0 == j).map(move |e| e.1 * y))
                .sum::<f64>();
        assert!(
            (mine - r).abs() < 1e-6,
            "column {j}: {mine} against HiGHS's {r}"
        );
    }
}

#[test]
fn a_small_core_with_pricing_gives_the_optimum_of_every_column() {
    for seed in 0..10 {
        let tg = random_tour(seed, 22, seed % 2 == 0);
        let limits = SearchLimits::default();
        let mut distance_optimum = None;
        // A poor first tour (terminals in index order) puts its columns in the core, so the
        // core LP is feasible and only pricing can find the better columns.
        let mut incumbent = Some(index_order_tour(&tg));
        // Distance, then preference under a distance cap (ties, and a dense row).
        for objective in [StageObjective::Distance, StageObjective::Preference] {
            let caps: Vec<Cap> = distance_optimum
                .map(|d: f64| Cap {
                    criterion: Criterion::Distance,
                    value: 1.05 * d,
                })
                .into_iter()
                .collect();
            let model = || compile(&tg, objective, &caps, &[]);
            let all = without_limits(&tg, &model());
            let mut cuts = Vec::new();
            let start = incumbent.take();
            let core = search(&tg, &model(), &mut cuts, start, &limits, Some(2)).unwrap();
            assert_eq!(all.status, MilpStatus::Optimal, "seed {seed} {objective:?}");
            assert_eq!(core.status, all.status, "seed {seed} {objective:?}");
            let (Some(x), Some(v)) = (core.values, core.objective) else {
                panic!("an optimal search has a tour");
            };
            assert!(
                (v - all.objective.unwrap()).abs() < 1e-9,
                "seed {seed} {objective:?}"
            );
            crate::planning::solvers::highs::check_point(
                &compile(&tg, objective, &caps, &cuts).model,
                &x,
                v,
            )
            .unwrap();
            // The root LP bounds the optimum and prices every column.
            let root = core.root.unwrap();
            assert!(root.objective <= v + 1e-6);
            assert_eq!(root.reduced.len(), x.len());
            distance_optimum.get_or_insert(v);
            incumbent = Some(x); // within the cap of the next stage
        }
    }
}

#[test]
fn a_root_stopped_before_its_cuts_are_done_keeps_the_bound_its_lp_proved() {
    for seed in 0..6 {
        let tg = random_tour(seed, 40, true);
        let tour = compile(&tg, StageObjective::Distance, &[], &[]);
        let optimum = without_limits(&tg, &tour).objective.unwrap();
        // Room for the first LP of a small core and the root node, not for its first cuts:
        // the root stops after one solve, with columns outside the core unpriced.
        let coefs = tour.model.dense_objective();
        let core = core_columns(&tg, &tour, &coefs, None, Some(2));
        let lp = lp_with(&tg, &tour, &[], &[], core);
        let room = lp.bytes() + 4 * std::mem::size_of::<Node>() as u64;
        let limits = SearchLimits {
            memory_limit: Some(room),
            ..SearchLimits::default()
        };
        let run = search(&tg, &tour, &mut Vec::new(), None, &limits, Some(2)).unwrap();
        assert_eq!(run.status, MilpStatus::MemoryLimit, "seed {seed}");
        assert_eq!(run.nodes, 1, "seed {seed}");
        let bound = run.dual_bound.expect("the first LP's Lagrangian bound");
        assert!(bound > 0.0, "seed {seed}: {bound}");
        assert!(
            bound <= optimum + 1e-6,
            "seed {seed}: {bound} above {optimum}"
        );
    }
}

#[test]
fn a_memory_limit_stops_the_search_with_its_tour_and_bound() {
    let tg = random_tour(5, 40, true);
    let tour = compile(&tg, StageObjective::Distance, &[], &[]);
    let given = index_order_tour(&tg);
    let free = without_limits(&tg, &tour);
    assert_eq!(free.status, MilpStatus::Optimal);
    // Too small for the first LP: the given tour, no bound.
    let tiny = SearchLimits {
        memory_limit: Some(1),
        ..SearchLimits::default()
    };
    let run = search(
        &tg,
        &tour,
        &mut Vec::new(),
        Some(given.clone()),
        &tiny,
        None,
    )
    .unwrap();
    assert_eq!(run.status, MilpStatus::MemoryLimit);
    assert_eq!(run.values, Some(given));
    assert_eq!(run.nodes, 0);
    // Room for the LP and every node: the optimum, as without a limit.
    let ample = SearchLimits {
        memory_limit: Some(1 << 40),
        ..SearchLimits::default()
    };
    let run = search(&tg, &tour, &mut Vec::new(), None, &ample, None).unwrap();
    assert_eq!(run.status, MilpStatus::Optimal);
    assert_eq!(run.objective, free.objective);
}

#[test]
fn the_root_binding_cuts_alone_give_the_root_bound() {
    let (mut dropped, mut needed) = (0, 0);
    for seed in 0..10 {
        let tg = random_tour(seed, 30, seed % 2 == 0);
        let tour = compile(&tg, StageObjective::Distance, &[], &[]);
        let root_only = SearchLimits {
            node_limit: Some(1),
            ..SearchLimits::default()
        };
        let mut cuts = Vec::new();
        let run = search(&tg, &tour, &mut cuts, None, &root_only, None).unwrap();
        let root = run.root.expect("a root LP");
        let lp_value = |flags: &[bool]| {
            let mut lp = lp_with(&tg, &tour, &cuts, flags, None);
            match lp.solve().unwrap() {
                LpResult::Optimal { objective, .. } => objective,
                _ => panic!("seed {seed}: the LP of a complete graph is feasible"),
            }
        };
        let mut binding = vec![false; cuts.len()];
        for &c in &root.binding {
            binding[c] = true;
        }
        let all = lp_value(&vec![true; cuts.len()]);
        let tolerance = 1e-6 * all.abs().max(1.0);
        assert!((all - root.objective).abs() <= tolerance, "seed {seed}");
        assert!((lp_value(&binding) - all).abs() <= tolerance, "seed {seed}");
        dropped += cuts.len() - root.binding.len();
        if lp_value(&vec![false; cuts.len()]) < all - tolerance {
            needed += 1;
        }
    }
    assert!(dropped > 0, "every cut was binding");
    assert!(needed > 0, "no root needed its cuts");
}
