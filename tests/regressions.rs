//! Cases that once went wrong, kept as plain tests.

use agvplan::graph::{Edge, Graph, GraphBuilder, NodeId};
use agvplan::mission::Mission;
use agvplan::planning::model::formulation::Connectivity;
use agvplan::planning::{solve, ConnectivityChoice, Engine, Objective, SolveSettings};

/// Nodes `n0..n{n-1}` in that order (the order matters: it fixes the model HiGHS sees).
fn graph(n: usize, edges: &[(usize, usize, f64, f64)]) -> (Graph, Vec<NodeId>) {
    let mut b = GraphBuilder::new();
    let ids: Vec<_> = (0..n)
        .map(|i| b.add_node(&format!("n{i}"), None).unwrap())
        .collect();
    for &(u, v, d, p) in edges {
        let edge = Edge {
            geometry: Vec::new(),
            distance: d,
            preference: Some(p),
            ..Edge::default()
        };
        b.add_edge(ids[u], ids[v], edge).unwrap();
    }
    (b.build(), ids)
}

/// `(distance, preference)` of the lexicographic optimum by MCF, cut rounds and DP.
fn lex_everywhere(g: &Graph, m: &Mission) -> Vec<(f64, f64)> {
    let lex = SolveSettings::default().objective(Objective::Lex { eps: 0.0 });
    [
        lex.connectivity(ConnectivityChoice::Fixed(Connectivity::MultiCommodity)),
        lex.connectivity(ConnectivityChoice::Fixed(Connectivity::CutRounds)),
        lex.engine(Engine::ScalarDp),
    ]
    .iter()
    .map(|s| {
        let p = solve(g, m, s).unwrap().plan.unwrap();
        (p.distance, p.preference)
    })
    .collect()
}

/// Found by the property tests: with stage 1's solution passed to HiGHS as a warm start, stage 2
/// reported the optimum's objective (preference 0) but returned the warm start's point
/// (preference 1). Warm starts are gone and every returned point is checked.
#[test]
fn lex_stage_two_returns_its_own_optimum() {
    let (g, ids) = graph(
        7,
        &[
            (0, 1, 3.0, 0.0),
            (0, 3, 1.0, 0.0),
            (0, 4, 1.0, 0.0),
            (0, 5, 6.0, 0.0),
            (0, 6, 3.0, 0.0),
            (1, 2, 1.0, 0.0),
            (1, 5, 2.0, 0.0),
            (2, 5, 4.0, 0.0),
            (2, 6, 4.0, 0.0),
            (5, 6, 1.0, 1.0),
        ],
    );
    let m = Mission::new(ids[1], ids[1], vec![ids[2], ids[3], ids[6]]);
    assert_eq!(lex_everywhere(&g, &m), vec![(13.0, 0.0); 3]);
}

/// Found by the property tests: with every preference zero, stage 2 (cut rounds) is a pure
/// feasibility problem, which HiGHS 1.16's presolve reduced to empty and then failed on in
/// postsolve. Such a solve is now repeated without presolve.
#[test]
fn zero_objective_stage_survives_highs_presolve() {
    let edges = [
        (0, 1, 6.0),
        (0, 3, 1.0),
        (0, 4, 3.0),
        (1, 2, 2.0),
        (1, 5, 1.0),
        (2, 3, 3.0),
        (3, 4, 1.0),
    ];
    let (g, ids) = graph(6, &edges.map(|(u, v, d)| (u, v, d, 0.0)));
    let m = Mission::new(ids[5], ids[1], vec![ids[0], ids[4]]);
    assert_eq!(lex_everywhere(&g, &m), vec![(15.0, 0.0); 3]);
}

/// Found by the property tests: HiGHS 1.16's presolve declared stage 2 (cut rounds, every
/// preference zero) infeasible although stage 1's walk satisfies it. Infeasibility is now
/// confirmed without presolve.
#[test]
fn false_infeasibility_from_highs_presolve_is_rechecked() {
    let edges = [
        (0, 1, 6.0),
        (0, 2, 7.0),
        (1, 3, 5.0),
        (2, 4, 3.0),
        (2, 5, 5.0),
        (3, 4, 1.0),
        (3, 5, 4.0),
        (4, 5, 4.0),
    ];
    let (g, ids) = graph(6, &edges.map(|(u, v, d)| (u, v, d, 0.0)));
    let m = Mission::new(ids[4], ids[4], vec![ids[0], ids[5]]);
    assert_eq!(lex_everywhere(&g, &m), vec![(26.0, 0.0); 3]);
    let lex = SolveSettings::default()
        .objective(Objective::Lex { eps: 0.0 })
        .connectivity(ConnectivityChoice::Fixed(Connectivity::CutRounds));
    assert_eq!(
        solve(&g, &m, &lex).unwrap().status,
        agvplan::planning::SolveStatus::Optimal
    );
}

/// Every engine's answer for each objective on a mission (checks they agree, returns MILP's).
fn all_engines(g: &Graph, m: &Mission, objective: Objective) -> (f64, f64) {
    let answers: Vec<(f64, f64)> = [Engine::Full, Engine::Dp, Engine::Reduced]
        .iter()
        .map(|&e| {
            let s = SolveSettings::default().objective(objective).engine(e);
            let p = solve(g, m, &s).unwrap().plan.unwrap();
            (p.distance, p.preference)
        })
        .collect();
    assert_eq!(answers[0], answers[1], "{objective:?} dp");
    assert_eq!(answers[0], answers[2], "{objective:?} reduced");
    answers[0]
}

/// The best piece from the start to the far target passes through the near one, and the best
/// walk does not pass through the near one first: pieces through terminals are kept.
#[test]
fn pareto_piece_through_another_terminal() {
    // s - a - b - d in a line (cheap in distance, costly in preference on a-b), and a detour
    // s - c - b of no preference.
    let (g, ids) = graph(
        5,
        &[
            (0, 1, 1.0, 0.0),
            (1, 2, 1.0, 5.0),
            (2, 3, 1.0, 0.0),
            (0, 4, 2.0, 0.0),
            (4, 2, 2.0, 0.0),
        ],
    );
    let m = Mission::new(ids[0], ids[3], vec![ids[1], ids[2]]);
    // Shortest: s a b d (3, 5). Least preference: s a s c b d (1+1+2+2+1 = 7, 0).
    assert_eq!(all_engines(&g, &m, Objective::Lex { eps: 0.0 }), (3.0, 5.0));
    assert_eq!(all_engines(&g, &m, Objective::Lex { eps: 2.0 }), (7.0, 0.0));
    let front =
        agvplan::planning::pareto_front_by(&g, &m, agvplan::planning::FrontMethod::Dp).unwrap();
    let points: Vec<_> = front
        .points
        .iter()
        .map(|p| (p.distance, p.preference))
        .collect();
    assert_eq!(points, vec![(3.0, 5.0), (7.0, 0.0)]);
}

/// The distance-optimal closed walk through the leaves of a star must revisit the centre.
#[test]
fn distance_optimal_walk_revisits_a_node() {
    let (g, ids) = graph(4, &[(0, 1, 1.0, 1.0), (0, 2, 2.0, 0.0), (0, 3, 3.0, 2.0)]);
    let m = Mission::new(ids[1], ids[1], vec![ids[2], ids[3]]);
    assert_eq!(all_engines(&g, &m, Objective::Distance).0, 12.0);
    for engine in [Engine::Dp, Engine::Reduced] {
        let walk = solve(&g, &m, &SolveSettings::default().engine(engine))
            .unwrap()
            .plan
            .unwrap()
            .walk;
        assert_eq!(
            walk.iter().filter(|&&v| v == ids[0]).count(),
            3,
            "the centre is passed 3 times ({engine:?})"
        );
    }
}

/// The epsilon-constraint front's last step caps the distance just below the shortest walk
/// (a piece used twice, there and back). HiGHS, checking feasibility on its scaled LP, called
/// that LP optimal at the point that breaks the cap by 2e-6; the branch and cut stopped with an
/// error. It now solves such a node without scaling at HiGHS's tightest tolerance.
#[test]
fn a_cap_just_below_a_doubled_piece_is_infeasible_not_an_error() {
    let (g, ids) = graph(
        8,
        &[
            (0, 1, 4.0, 0.0),
            (0, 2, 9.0, 0.0),
            (0, 3, 1.0, 0.0),
            (1, 3, 1.0, 1.0),
            (1, 4, 1.0, 0.0),
            (1, 7, 1.0, 3.0),
            (2, 5, 1.0, 0.0),
            (2, 6, 1.0, 0.0),
            (2, 7, 9.0, 0.0),
        ],
    );
    let m = Mission::new(ids[7], ids[7], vec![ids[1]]);
    let points = |method| {
        agvplan::planning::pareto_front_by(&g, &m, method)
            .unwrap()
            .points
            .iter()
            .map(|p| (p.distance, p.preference))
            .collect::<Vec<_>>()
    };
    let eps = points(agvplan::planning::FrontMethod::EpsilonConstraint);
    assert_eq!(eps, points(agvplan::planning::FrontMethod::Dp));
    assert_eq!(eps.first(), Some(&(2.0, 6.0)));
}
