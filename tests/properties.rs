//! Property tests: the MILP against the independent DP engine and an exhaustive search.

mod common;

use agvplan::planning::front::Front;
use agvplan::planning::model::formulation::Connectivity;
use agvplan::planning::validation::{validate, Requirements};
use agvplan::planning::{
    pareto_front_by, solve, ConnectivityChoice, Engine, FrontMethod, Objective, SolveSettings,
    SolveStatus,
};
use common::{at_least_500_cases, least_preference_by_distance, small_case, Case};
use proptest::prelude::*;

fn run(
    case: &Case,
    objective: Objective,
    engine: Engine,
    conn: Connectivity,
) -> agvplan::planning::SolveReport {
    let settings = SolveSettings::default()
        .objective(objective)
        .engine(engine)
        .connectivity(ConnectivityChoice::Fixed(conn))
        .lp_bound(if matches!(engine, Engine::Full | Engine::Reduced) {
            agvplan::planning::LpBound::Always
        } else {
            agvplan::planning::LpBound::Never
        });
    let r = solve(&case.graph, &case.mission, &settings).expect("solve succeeds");
    if let Some(p) = &r.plan {
        // The library validated it; check again from outside.
        validate(
            &case.graph,
            &case.mission,
            &p.walk,
            Some((p.distance, p.preference)),
            &Requirements::default(),
        )
        .expect("returned walk is valid");
    }
    r
}

fn costs(r: &agvplan::planning::SolveReport) -> (f64, f64) {
    let p = r.plan.as_ref().expect("connected cases have a plan");
    (p.distance, p.preference)
}

fn lp_bound_holds(r: &agvplan::planning::SolveReport) -> bool {
    r.stages.iter().all(|s| match (s.lp_bound, s.objective) {
        (Some(lb), Some(obj)) => lb <= obj + 1e-6 * obj.abs().max(1.0),
        _ => true,
    })
}

proptest! {
    #![proptest_config(at_least_500_cases())]

    #[test]
    fn distance_milp_equals_dp(case in small_case(8, 5)) {
        let dp = run(&case, Objective::Distance, Engine::ScalarDp, Connectivity::MultiCommodity);
        for conn in [Connectivity::MultiCommodity, Connectivity::CutRounds, Connectivity::LpCutRounds] {
            let milp = run(&case, Objective::Distance, Engine::Full, conn);
            prop_assert_eq!(milp.status, SolveStatus::Optimal);
            prop_assert_eq!(costs(&milp).0, costs(&dp).0);
            prop_assert!(lp_bound_holds(&milp));
        }
    }

    #[test]
    fn lex_eps0_milp_equals_dp(case in small_case(8, 5)) {
        let dp = run(&case, Objective::Lex { eps: 0.0 }, Engine::ScalarDp, Connectivity::MultiCommodity);
        for conn in [Connectivity::MultiCommodity, Connectivity::CutRounds] {
            let milp = run(&case, Objective::Lex { eps: 0.0 }, Engine::Full, conn);
            prop_assert_eq!(milp.status, SolveStatus::Optimal);
            prop_assert_eq!(costs(&milp), costs(&dp));
            prop_assert!(lp_bound_holds(&milp));
        }
    }

    #[test]
    fn weighted_milp_equals_dp(case in small_case(8, 4), lambda in 0u32..=4) {
        let objective = Objective::Weighted { lambda: f64::from(lambda) };
        let dp = run(&case, objective, Engine::ScalarDp, Connectivity::MultiCommodity);
        let milp = run(&case, objective, Engine::Full, Connectivity::MultiCommodity);
        let value = |r: &agvplan::planning::SolveReport| { let (d, p) = costs(r); d + f64::from(lambda) * p };
        prop_assert_eq!(value(&milp), value(&dp));
        prop_assert!(lp_bound_holds(&milp));
    }

    #[test]
    fn lex_eps_positive_matches_exhaustive_search(case in small_case(6, 3), eps_tenths in 1u32..=6) {
        let eps = f64::from(eps_tenths) / 10.0;
        let milp = run(&case, Objective::Lex { eps }, Engine::Full, Connectivity::MultiCommodity);
        prop_assert_eq!(milp.status, SolveStatus::Optimal);
        let (d, p) = costs(&milp);
        let shortest = milp.stages[0].objective.unwrap();
        let cap = ((1.0 + eps) * shortest + 1e-9).floor() as u32;
        let table = least_preference_by_distance(&case, cap);
        prop_assert_eq!(table.iter().position(Option::is_some).map(|t| t as f64), Some(shortest));
        let best_p = table.iter().flatten().cloned().fold(f64::INFINITY, f64::min);
        let best_d = table.iter().position(|x| *x == Some(best_p)).unwrap() as f64;
        // No walk within the cap has less preference, and none with that preference is shorter.
        prop_assert_eq!((d, p), (best_d, best_p));
        prop_assert!(d <= (1.0 + eps) * shortest + 1e-9);
        prop_assert!(lp_bound_holds(&milp));
    }

    #[test]
    fn pareto_front_equals_exhaustive_search(case in small_case(6, 3)) {
        let front = pareto_front_by(&case.graph, &case.mission, FrontMethod::Dp).unwrap();
        for p in &front.points {
            validate(&case.graph, &case.mission, &p.walk, Some((p.distance, p.preference)), &Requirements::default())
                .expect("front walks are valid");
        }
        // Every walk worth having uses each edge at most once per direction.
        let bound: f64 = case.graph.edge_ids().map(|e| 2.0 * case.graph.distance(e)).sum();
        let table = least_preference_by_distance(&case, bound as u32);
        let mut expected = Vec::new();
        for (t, p) in table.iter().enumerate() {
            if let Some(p) = *p {
                if expected.last().is_none_or(|&(_, q): &(f64, f64)| p < q) {
                    expected.push((t as f64, p));
                }
            }
        }
        let got: Vec<(f64, f64)> = front.points.iter().map(|p| (p.distance, p.preference)).collect();
        prop_assert_eq!(got, expected);
    }

    #[test]
    fn reduced_milp_equals_full_milp_equals_dp_for_every_objective(case in small_case(7, 4), lambda in 0u32..=4) {
        for objective in [
            Objective::Distance,
            Objective::Lex { eps: 0.0 },
            Objective::Lex { eps: 0.1 },
            Objective::Lex { eps: 0.3 },
            Objective::Probe,
            Objective::Weighted { lambda: f64::from(lambda) },
        ] {
            let dp = run(&case, objective, Engine::Dp, Connectivity::MultiCommodity);
            let reduced = run(&case, objective, Engine::Reduced, Connectivity::MultiCommodity);
            let full = run(&case, objective, Engine::Full, Connectivity::MultiCommodity);
            for r in [&dp, &reduced, &full] {
                prop_assert_eq!(r.status, SolveStatus::Optimal);
            }
            prop_assert!(lp_bound_holds(&reduced));
            for other in [&reduced, &full] {
                if objective == Objective::Distance {
                    prop_assert_eq!(costs(other).0, costs(&dp).0);
                } else if let Objective::Weighted { lambda } = objective {
                    let value = |r: &agvplan::planning::SolveReport| { let (d, p) = costs(r); d + lambda * p };
                    prop_assert_eq!(value(other), value(&dp));
                } else {
                    prop_assert_eq!(costs(other), costs(&dp), "{:?} {:?}", objective, other.engine);
                }
            }
        }
    }

    /// More terminals than the full MILP solves quickly: the reduced MILP's branch and cut
    /// (subtours, combs, branching) against the Pareto DP.
    #[test]
    fn reduced_milp_equals_dp_with_many_terminals(case in small_case(14, 12), eps_tenths in 0u32..=3) {
        for objective in [Objective::Distance, Objective::Lex { eps: f64::from(eps_tenths) / 10.0 }, Objective::Probe] {
            let dp = run(&case, objective, Engine::Dp, Connectivity::MultiCommodity);
            let reduced = run(&case, objective, Engine::Reduced, Connectivity::MultiCommodity);
            prop_assert_eq!(reduced.status, SolveStatus::Optimal);
            if objective == Objective::Distance {
                prop_assert_eq!(costs(&reduced).0, costs(&dp).0);
            } else {
                prop_assert_eq!(costs(&reduced), costs(&dp), "{:?}", objective);
            }
            prop_assert!(lp_bound_holds(&reduced));
        }
    }

    #[test]
    fn epsilon_constraint_front_on_the_reduced_model_equals_the_dp_front(case in small_case(8, 5)) {
        let dp = pareto_front_by(&case.graph, &case.mission, FrontMethod::Dp).unwrap();
        let eps = pareto_front_by(&case.graph, &case.mission, FrontMethod::EpsilonConstraint).unwrap();
        for p in &eps.points {
            validate(&case.graph, &case.mission, &p.walk, Some((p.distance, p.preference)), &Requirements::default())
                .expect("front walks are valid");
        }
        let costs = |f: &Front| f.points.iter().map(|p| (p.distance, p.preference)).collect::<Vec<_>>();
        prop_assert_eq!(costs(&eps), costs(&dp));
    }

    #[test]
    fn probe_is_feasible_and_no_worse_than_its_probe(case in small_case(7, 4)) {
        let milp = run(&case, Objective::Probe, Engine::Full, Connectivity::MultiCommodity);
        prop_assert_eq!(milp.status, SolveStatus::Optimal);
        let (d, p) = costs(&milp);
        let probe_p = milp.stages[0].objective.unwrap();
        prop_assert!(p <= probe_p + 1e-9);
        // Distance is the least among walks with preference <= P0: check exhaustively.
        let table = least_preference_by_distance(&case, d as u32);
        let shorter = table[..d as usize].iter().flatten().any(|&q| q <= probe_p + 1e-9);
        prop_assert!(!shorter);
    }
}

proptest! {
    #![proptest_config(at_least_500_cases())]

    /// Replanning with the searches kept from the first plan gives the same answer as
    /// replanning from scratch, after an edge is blocked, another re-costed (up or down) and a
    /// mandatory node added.
    #[test]
    fn replanning_with_kept_searches_equals_replanning_from_scratch(
        case in small_case(9, 4),
        blocked in any::<prop::sample::Index>(),
        recosted in any::<prop::sample::Index>(),
        new_preference in 0u32..=6,
        added in any::<prop::sample::Index>(),
        current in any::<prop::sample::Index>(),
    ) {
        use agvplan::planning::replan::{replan, Changes, ReplanRequest, Replanner};
        let g = &case.graph;
        let label = |v| g.label(v).to_string();
        let edges: Vec<_> = g.edge_ids().collect();
        let pair = |e| { let (u, v) = g.endpoints(e); (label(u), label(v)) };
        let nodes: Vec<_> = g.node_ids().collect();
        let request = ReplanRequest {
            current: label(*current.get(&nodes)),
            end: label(case.mission.end),
            mandatory: case.mission.mandatory.iter().map(|&v| label(v)).collect(),
            visited: vec![],
            changes: Changes {
                blocked: vec![pair(*blocked.get(&edges))],
                recost: vec![(pair(*recosted.get(&edges)), f64::from(new_preference))],
                new_mandatory: vec![label(*added.get(&nodes))],
            },
        };
        for engine in [Engine::Dp, Engine::Reduced] {
            let settings = SolveSettings::default().objective(Objective::Lex { eps: 0.2 }).engine(engine);
            let mut planner = Replanner::new(g.clone(), &settings).unwrap();
            planner.plan(&case.mission).unwrap();
            let (_, kept) = planner.replan(&request).unwrap();
            let fresh = replan(g, &request, &settings).unwrap().report;
            prop_assert_eq!(kept.status, fresh.status);
            let costs = |r: &agvplan::planning::SolveReport| r.plan.as_ref().map(|p| (p.distance, p.preference));
            prop_assert_eq!(costs(&kept), costs(&fresh), "{:?}", engine);
        }
    }
}
