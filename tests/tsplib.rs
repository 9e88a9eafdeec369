//! TSPLIB95: distance functions checked against published optimal tours, and closed-walk optima
//! (s = d = 1, every node mandatory) solved exactly.

use agvplan::io::read_graph;
use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::{solve, Engine, SolveSettings, SolveStatus};
use std::path::PathBuf;

fn instance(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("instances/tsplib")
        .join(name)
}

fn tour(name: &str) -> Vec<String> {
    let text = std::fs::read_to_string(instance(name)).unwrap();
    let mut in_section = false;
    let mut out = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        if t == "TOUR_SECTION" {
            in_section = true;
            continue;
        }
        if in_section {
            for tok in t.split_whitespace() {
                if tok == "-1" || tok == "EOF" {
                    return out;
                }
                out.push(tok.to_string());
            }
        }
    }
    out
}

/// Published optimal tour lengths (TSPLIB95 documentation).
const OPTIMA: &[(&str, f64)] = &[
    ("att48", 10628.0),
    ("bayg29", 1610.0),
    ("bays29", 2020.0),
    ("berlin52", 7542.0),
    ("eil51", 426.0),
    ("eil76", 538.0),
    ("fri26", 937.0),
    ("gr24", 1272.0),
    ("gr48", 5046.0),
    ("pr76", 108159.0),
    ("st70", 675.0),
    ("ulysses16", 6859.0),
    ("a280", 2579.0),
];

#[test]
fn optimal_tours_have_published_lengths() {
    for &(name, expected) in OPTIMA {
        let g = read_graph(&instance(&format!("{name}.tsp")), None).unwrap();
        let t = tour(&format!("{name}.opt.tour"));
        assert_eq!(t.len(), g.node_count(), "{name}: tour visits every node");
        let mut length = 0.0;
        for i in 0..t.len() {
            let (a, b) = (
                g.find(&t[i]).unwrap(),
                g.find(&t[(i + 1) % t.len()]).unwrap(),
            );
            length += g.distance(g.find_edge(a, b).unwrap());
        }
        assert_eq!(length, expected, "{name}");
    }
}

#[test]
fn every_shipped_instance_parses_as_a_complete_graph() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("instances/tsplib");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "tsp") {
            let g = read_graph(&path, None).unwrap_or_else(|e| panic!("{e}"));
            let n = g.node_count();
            assert_eq!(g.edge_count(), n * (n - 1) / 2, "{}", path.display());
            count += 1;
        }
    }
    assert!(count >= 20);
}

fn closed_walk_optimum(name: &str, engine: Engine) -> (SolveStatus, f64) {
    let g = read_graph(&instance(&format!("{name}.tsp")), None).unwrap();
    let m = Mission::from_labels(&g, "1", "1", &MandatorySpec::All).unwrap();
    let r = solve(&g, &m, &SolveSettings::default().engine(engine)).unwrap();
    (r.status, r.plan.unwrap().distance)
}

#[test]
fn closed_walk_optima_match_tour_optima() {
    for (name, optimum) in [
        ("burma14", 3323.0),
        ("ulysses16", 6859.0),
        ("gr17", 2085.0),
        ("gr21", 2707.0),
        ("bays29", 2020.0),
        ("berlin52", 7542.0),
    ] {
        assert_eq!(
            closed_walk_optimum(name, Engine::Full),
            (SolveStatus::Optimal, optimum),
            "{name}"
        );
    }
}

#[test]
fn dp_engine_agrees_on_burma14() {
    // 13 targets: Held-Karp over 2^13 subsets.
    assert_eq!(
        closed_walk_optimum("burma14", Engine::ScalarDp),
        (SolveStatus::Optimal, 3323.0)
    );
}

/// The reduced engine (branch and cut on the terminal multigraph) on every shipped instance
/// with a published optimum, pr76 included; brazil58's closed walk is 9 below its tour.
#[test]
fn reduced_engine_proves_every_tsplib_closed_walk() {
    for (name, optimum) in agvplan::bench::tsplib::TSPLIB_OPTIMA {
        let expected = if name == "brazil58" { 25386.0 } else { optimum };
        assert_eq!(
            closed_walk_optimum(name, Engine::Reduced),
            (SolveStatus::Optimal, expected),
            "{name}"
        );
    }
}

#[test]
fn zero_length_edges_are_valid_data() {
    // a280's cities 171 and 172 share their coordinates.
    let g = read_graph(&instance("a280.tsp"), None).unwrap();
    let (a, b) = (g.find("171").unwrap(), g.find("172").unwrap());
    assert_eq!(g.distance(g.find_edge(a, b).unwrap()), 0.0);
    // A mission through both, solved by the Pareto DP, the scalar DP and the reduced MILP: the
    // same optimum.
    let mission =
        Mission::from_labels(&g, "1", "1", &MandatorySpec::parse("171,172,2,30,250")).unwrap();
    let dp = solve(&g, &mission, &SolveSettings::default().engine(Engine::Dp)).unwrap();
    let scalar = solve(
        &g,
        &mission,
        &SolveSettings::default().engine(Engine::ScalarDp),
    )
    .unwrap();
    let milp = solve(
        &g,
        &mission,
        &SolveSettings::default().engine(Engine::Reduced),
    )
    .unwrap();
    for r in [&dp, &scalar, &milp] {
        assert_eq!(r.status, SolveStatus::Optimal);
    }
    let d = |r: &agvplan::planning::SolveReport| r.plan.as_ref().unwrap().distance;
    assert_eq!(d(&dp), d(&scalar));
    assert_eq!(d(&dp), d(&milp));
}
