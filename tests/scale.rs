//! Scale without surprises: the memory budget (a tiny one here) and the bound-set DP's front
//! against the epsilon-constraint method on a street graph from the shipped extract.

use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::{
    pareto_front_by, pareto_front_with, solve, FrontMethod, FrontStatus, Objective, SolveSettings,
    SolveStatus,
};
use assert_cmd::Command;
use predicates::prelude::*;
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The Helsinki track graph with seeded integer preferences 0..9.
fn street_graph() -> agvplan::graph::Graph {
    street_graph_of(&Default::default())
}

/// The Helsinki graph of the given highways with seeded integer preferences 0..9.
fn street_graph_of(highways: &agvplan::io::osm::HighwayFilter) -> agvplan::graph::Graph {
    let extract =
        agvplan::io::osm::read(&repo("instances/osm/helsinki.osm.pbf"), highways).unwrap();
    let mut doc =
        agvplan::terrain::tracks::track_graph(&extract, None, &Default::default()).unwrap();
    // As `agvplan bench scale` does.
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    agvplan::graph::generate::integer_preferences(&mut doc.graph, 10, &mut rng);
    doc.graph
}

/// Whether `p` is the front point `q`: its preference, its distance to 1e-6 of `q`'s.
fn same_point(q: &agvplan::planning::FrontPoint, p: &agvplan::planning::FrontPoint) -> bool {
    (q.distance - p.distance).abs() < 1e-6 * q.distance && q.preference == p.preference
}

fn mission(g: &agvplan::graph::Graph, picks: &[usize]) -> Mission {
    let labels: Vec<String> = picks
        .iter()
        .map(|&i| g.label(agvplan::graph::NodeId::new(i)).to_string())
        .collect();
    Mission::from_labels(
        g,
        &labels[0],
        &labels[1],
        &MandatorySpec::Labels(labels[2..].to_vec()),
    )
    .unwrap()
}

#[test]
fn a_tiny_memory_budget_stops_the_front_with_exact_supported_points() {
    let g = street_graph();
    let m = mission(&g, &[0, 50, 10, 20, 30, 40, 60, 70, 80, 90]);
    let full = pareto_front_by(&g, &m, FrontMethod::Dp).unwrap();
    assert_eq!(full.status, FrontStatus::Complete);
    assert!(full.gaps().is_empty());
    let partial = pareto_front_with(&g, &m, FrontMethod::Dp, 1 << 16).unwrap();
    assert_eq!(partial.status, FrontStatus::MemoryLimit);
    assert!(!partial.points.is_empty() && partial.points.len() < full.points.len());
    // Every point proven under the budget is a point of the whole front.
    for p in &partial.points {
        assert!(
            full.points.iter().any(|q| same_point(q, p)),
            "{} {} is not on the front",
            p.distance,
            p.preference
        );
    }
    // And every missing point lies in a gap.
    let gaps = partial.gaps();
    for q in &full.points {
        let known = partial.points.iter().any(|p| same_point(q, p));
        let in_gap = gaps.iter().any(|g| {
            g[0] < q.distance && q.distance < g[1] && g[2] < q.preference && q.preference < g[3]
        });
        assert!(
            known || in_gap,
            "{} {} is neither proven nor in a gap",
            q.distance,
            q.preference
        );
    }
    // A solve under the same budget: neither the DP's Pareto searches nor the reduced MILP's
    // fit, so auto ends on the full MILP (no searches) and still proves the optimum.
    let settings = SolveSettings::default()
        .objective(Objective::Lex { eps: 0.05 })
        .memory_limit(1 << 16)
        .lp_bound(agvplan::planning::LpBound::Never);
    let r = solve(&g, &m, &settings).unwrap();
    assert_eq!(r.status, SolveStatus::Optimal);
    assert_eq!(r.engine, agvplan::planning::settings::Engine::Full);
    let exact = solve(&g, &m, &settings.memory_limit(1 << 32)).unwrap();
    assert_eq!(r.plan.unwrap().preference, exact.plan.unwrap().preference);
    // With a budget the DP does not fit in but the branch and cut does (a mission of 14
    // targets: the DP would hold 12 MB, the branch and cut under 1 MB), the reduced MILP
    // proves the optimum.
    let m = mission(
        &g,
        &[0, 50, 10, 20, 30, 40, 60, 70, 80, 90, 5, 15, 25, 35, 45, 55],
    );
    let exact = solve(&g, &m, &settings.memory_limit(1 << 32)).unwrap();
    assert_eq!(exact.status, SolveStatus::Optimal);
    let r = solve(&g, &m, &settings.memory_limit(4 << 20)).unwrap();
    assert_eq!(r.status, SolveStatus::Optimal);
    assert_eq!(r.engine, agvplan::planning::settings::Engine::Reduced);
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("the reduced MILP ran instead")),
        "{:?}",
        r.notes
    );
    assert_eq!(r.plan.unwrap().preference, exact.plan.unwrap().preference);
}

#[test]
fn pareto_searches_over_the_budget_switch_auto_to_the_full_milp() {
    // Under 16 KiB the DP's Pareto searches do not fit, nor do the reduced MILP's (bounded by
    // the shortest distance): the full MILP needs none and proves the same optimum.
    let g = street_graph();
    let m = mission(&g, &[0, 50, 10, 20, 30, 40, 60, 70]);
    let settings = SolveSettings::default()
        .objective(Objective::Lex { eps: 0.0 })
        .lp_bound(agvplan::planning::LpBound::Never);
    let free = solve(&g, &m, &settings).unwrap();
    assert_eq!(free.status, SolveStatus::Optimal);
    let tight = solve(&g, &m, &settings.memory_limit(1 << 14)).unwrap();
    assert_eq!(tight.status, SolveStatus::Optimal);
    assert_eq!(tight.engine, agvplan::planning::settings::Engine::Full);
    assert!(
        tight
            .notes
            .iter()
            .any(|n| n.contains("the full MILP ran instead")),
        "{:?}",
        tight.notes
    );
    let (a, b) = (free.plan.unwrap(), tight.plan.unwrap());
    assert!((a.distance - b.distance).abs() <= 1e-6 * a.distance);
    assert_eq!(a.preference, b.preference);
    // Asked for by name, the reduced engine reports the limit instead.
    let named = settings
        .engine(agvplan::planning::settings::Engine::Reduced)
        .memory_limit(1 << 14);
    let err = solve(&g, &m, &named).unwrap_err();
    assert!(
        err.to_string()
            .contains("Pareto searches between terminals"),
        "{err}"
    );
}

#[test]
fn the_bound_set_dp_front_equals_the_epsilon_constraint_front() {
    let g = street_graph();
    let m = mission(&g, &[3, 77, 12, 45, 66, 90]);
    let dp = pareto_front_by(&g, &m, FrontMethod::Dp).unwrap();
    let ec = pareto_front_by(&g, &m, FrontMethod::EpsilonConstraint).unwrap();
    let pts = |f: &agvplan::planning::Front| {
        f.points
            .iter()
            .map(|p| ((p.distance * 1e6).round(), p.preference))
            .collect::<Vec<_>>()
    };
    assert_eq!(pts(&dp), pts(&ec));
    assert!(dp.points.len() > 3);
}

#[test]
fn memory_limit_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("front.json");
    Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args([
            "pareto",
            "--graph",
            "instances/jacksboro.json",
            "--start",
            "w0",
            "--end",
            "w12",
            "--mandatory",
            "w3,w7,w30,w93,w120,w150,w200,w250,w280,w60",
        ])
        .args([
            "--oracle",
            "--weather",
            "7,3,5",
            // Above the file's 506 kB (held whole while read), below what the searches need.
            "--memory-limit",
            "600K",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("memory limit: the search stopped"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "memory-limit");
    assert!(!v["gaps"].as_array().unwrap().is_empty());
    Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args([
            "pareto",
            "--graph",
            "instances/jacksboro.json",
            "--start",
            "w0",
            "--end",
            "w12",
            "--memory-limit",
            "lots",
            "--out",
            "-",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not a memory size"));
}

#[test]
fn a_branch_and_cut_over_its_memory_limit_stops_with_its_walk_and_says_so() {
    let args = |limit: &'static str| {
        let mut a = closed_walk("instances/tsplib/berlin52.tsp");
        a.extend(["--no-lp-bound", "--memory-limit", limit]);
        a
    };
    // Above the 238 kB the complete graph takes to read, below what the search needs.
    let (v, _) = timed_json(&args("512K"));
    assert_eq!(v["status"], "memory-limit");
    assert_eq!(v["stages"][0]["status"], "memory-limit");
    // The first walk (validated as every plan is), not the optimum's claim.
    assert!(v["distance"].as_f64().unwrap() >= 7542.0);
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("the branch and cut reached the memory limit (524 kB)"),
        "{notes}"
    );
    let (v, _) = timed_json(&args("1G"));
    assert_eq!(v["status"], "optimal");
    assert_eq!(v["distance"], 7542.0);
}

/// The arguments of `agvplan solve` for a closed walk through every node of `graph` from 1.
fn closed_walk(graph: &str) -> Vec<&str> {
    vec![
        "solve",
        "--graph",
        graph,
        "--start",
        "1",
        "--end",
        "1",
        "--mandatory",
        "all",
    ]
}

/// Runs `agvplan ARGS` and returns its JSON report and wall time.
fn timed_json(args: &[&str]) -> (serde_json::Value, f64) {
    timed_json_exiting(args, &[0])
}

/// [`timed_json`], accepting any of the exit `codes`.
fn timed_json_exiting(args: &[&str], codes: &[i32]) -> (serde_json::Value, f64) {
    let started = std::time::Instant::now();
    let out = Command::cargo_bin("agvplan")
        .unwrap()
        .current_dir(repo(""))
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    let secs = started.elapsed().as_secs_f64();
    assert!(
        out.status.code().is_some_and(|c| codes.contains(&c)),
        "{out:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (serde_json::from_slice(&out.stdout).unwrap(), secs)
}

#[test]
fn time_limits_cover_the_whole_command_and_never_claim_optimal() {
    // The reduced engine on pcb442 (442 mandatory nodes; proving it takes minutes): pieces,
    // heuristic, branch and cut and LP bound all within the limit. The bound asked is 10 % or
    // 1 s; the test allows 2 s on a shared CI machine, `agvplan bench` measures it exactly.
    let mut args = closed_walk("instances/tsplib/pcb442.tsp");
    args.extend(["--time-limit", "2"]);
    let (v, secs) = timed_json(&args);
    assert_eq!(v["status"], "time-limit");
    let distance = v["distance"].as_f64().expect("the first tour is kept");
    if let Some(bound) = v["stages"][0]["dual_bound"].as_f64() {
        assert!(bound <= distance, "bound {bound} above the walk {distance}");
    }
    assert!(secs < 2.0 + 2.0, "{secs} s under a 2 s limit");
    // The Pareto DP stopped by its deadline: a feasible plan, not called optimal.
    let (v, secs) = timed_json(&[
        "solve",
        "--graph",
        "instances/jacksboro.json",
        "--start",
        "w0",
        "--end",
        "w12",
        "--mandatory",
        "w3,w7,w30,w93,w120,w150,w170,w200,w220,w240,w260,w280,w290,w10,w20",
        "--oracle",
        "--weather",
        "7,3,5",
        "--objective",
        "lex",
        "--eps",
        "0.2",
        "--time-limit",
        "0.05",
        "--no-lp-bound",
    ]);
    if v["status"] == "time-limit" {
        assert!(v["stages"][1]["dual_bound"].is_null());
        assert!(v["notes"].as_array().unwrap().iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("time limit ended the Pareto DP")));
    } else {
        assert_eq!(
            v["status"], "optimal",
            "finished within 0.05 s: then proven"
        );
    }
    assert!(secs < 0.05 + 2.0, "{secs} s");
}

/// A TSPLIB file of `n` cities at random integer points of a 10,000 square (a fixed LCG, so
/// the instance is the same on every run).
fn random_euclidean_tsp(n: usize) -> String {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) % 10_000
    };
    let mut text = format!("NAME : random{n}\nTYPE : TSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n");
    for i in 1..=n {
        text.push_str(&format!("{i} {} {}\n", next(), next()));
    }
    text + "EOF\n"
}

#[test]
fn a_time_limit_holds_on_fifteen_hundred_cities() {
    // 1,500 cities: reading the complete graph (a second), then the searches for the
    // terminal graph's pieces (7 s on 2 cores) stop at the limit, where before they ran to
    // the end and the first tour's local search after them. The bound asked is 1 % or 1 s;
    // the test allows 3 s on a shared CI machine (`agvplan bench tsplib` measures it).
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("random1500.tsp");
    std::fs::write(&file, random_euclidean_tsp(1500)).unwrap();
    let mut args = closed_walk(file.to_str().unwrap());
    args.extend(["--time-limit", "3"]);
    // Exit 1: stopped with no walk (or 0 with one on a fast machine); never proven.
    let (v, secs) = timed_json_exiting(&args, &[0, 1]);
    assert_eq!(v["status"], "time-limit");
    assert!(secs < 3.0 + 3.0, "{secs} s under a 3 s limit");
}

#[test]
fn the_reduced_engine_with_root_bound_restrictions_equals_the_dp_on_the_street_graph() {
    // Thousands of Pareto pieces between 14 terminals: the branch and cut runs on the
    // restriction by root reduced costs, and the later stages leave out pieces by the earlier
    // stages' root bounds. Each must still find the DP's optimum, at every objective.
    use agvplan::planning::Engine;
    let g = street_graph_of(&agvplan::io::osm::HighwayFilter::All);
    let missions: [&[usize]; 3] = [
        &[
            5, 600, 40, 80, 120, 160, 200, 240, 280, 320, 360, 400, 440, 480,
        ],
        &[
            1000, 1000, 1100, 1200, 1300, 1400, 1500, 1600, 1700, 1800, 1900, 2000, 2100,
        ],
        &[
            7, 3000, 2500, 2000, 1500, 1000, 500, 250, 750, 1250, 1750, 2250, 2750, 3250,
        ],
    ];
    let mut restricted_runs = 0;
    for picks in missions {
        let m = mission(&g, picks);
        for objective in [
            Objective::Lex { eps: 0.0 },
            Objective::Lex { eps: 0.1 },
            Objective::Lex { eps: 0.3 },
            Objective::Probe,
            Objective::Weighted { lambda: 20.0 },
        ] {
            let at = |engine| {
                let settings = SolveSettings::default()
                    .objective(objective)
                    .engine(engine)
                    .lp_bound(agvplan::planning::LpBound::Never);
                solve(&g, &m, &settings).unwrap()
            };
            let (reduced, dp) = (at(Engine::Reduced), at(Engine::Dp));
            assert_eq!(reduced.status, SolveStatus::Optimal);
            let (r, d) = (reduced.plan.unwrap(), dp.plan.unwrap());
            assert!(
                (r.distance - d.distance).abs() <= 1e-6 * d.distance
                    && r.preference == d.preference,
                "{objective:?} {picks:?}: reduced {} {}, dp {} {}",
                r.distance,
                r.preference,
                d.distance,
                d.preference
            );
            restricted_runs += reduced
                .stages
                .iter()
                .filter(|s| s.excluded_pieces.is_some_and(|n| n > 0))
                .count();
        }
    }
    assert!(restricted_runs > 0, "no stage left pieces out");
}

#[test]
fn a_front_under_a_time_limit_holds_only_exact_points_and_says_so() {
    use agvplan::planning::pareto_front_within;
    let g = street_graph_of(&agvplan::io::osm::HighwayFilter::All);
    let picks: Vec<usize> = (0..17).map(|i| 37 + 211 * i).collect();
    let m = mission(&g, &picks);
    let full = pareto_front_by(&g, &m, FrontMethod::Dp).unwrap();
    assert_eq!(full.status, FrontStatus::Complete);
    // The DP stops before its searches: the supported points, each on the whole front.
    let started = std::time::Instant::now();
    let part = pareto_front_within(&g, &m, FrontMethod::Dp, 1 << 32, Some(0.01), None).unwrap();
    assert!(started.elapsed().as_secs_f64() < 5.0);
    assert_eq!(part.status, FrontStatus::TimeLimit);
    assert!(!part.points.is_empty() && part.points.len() < full.points.len());
    for p in &part.points {
        assert!(
            full.points.iter().any(|q| same_point(q, p)),
            "{} {} is not on the front",
            p.distance,
            p.preference
        );
    }
    // The epsilon-constraint loop stops between points: those found are on the front too.
    let part = pareto_front_within(
        &g,
        &m,
        FrontMethod::EpsilonConstraint,
        1 << 32,
        Some(1.0),
        None,
    )
    .unwrap();
    assert_eq!(part.status, FrontStatus::TimeLimit);
    for p in &part.points {
        assert!(full.points.iter().any(|q| same_point(q, p)));
    }
}

#[test]
fn a_time_limit_ends_the_pareto_piece_searches_of_a_capped_stage() {
    // Lex at eps 0.3 on the street graph with 100 mandatory nodes: the preference stage's
    // Pareto searches (one a terminal, within the distance cap) take seconds; a limit that
    // passes during them ends the stage without a walk of its own, and the solve returns the
    // distance stage's walk as `time-limit`.
    use agvplan::planning::Engine;
    let g = street_graph_of(&agvplan::io::osm::HighwayFilter::All);
    let n = g.node_count();
    let picks: Vec<usize> = (0..102).map(|i| (i * 7919 + 11) % n).collect();
    let m = mission(&g, &picks);
    let at = |limit: Option<f64>| {
        let settings = SolveSettings::default()
            .objective(Objective::Lex { eps: 0.3 })
            .engine(Engine::Reduced)
            .lp_bound(agvplan::planning::LpBound::Never)
            .time_limit(limit);
        let started = std::time::Instant::now();
        let r = solve(&g, &m, &settings).unwrap();
        (r, started.elapsed().as_secs_f64())
    };
    // Unlimited, the solve takes 6 s on 2 cores (distance 1.1 s, preference 3.1 s, of which
    // most is the Pareto searches). Under 1 s it took 2.95 s before the searches had a
    // deadline; the bound is T + 1 % + 1 s, and the test allows 1.5 s on a shared CI machine
    // (the tests of this file run side by side).
    let (limited, secs) = at(Some(1.0));
    assert_eq!(limited.status, SolveStatus::TimeLimit);
    assert!(secs < 2.5, "{secs} s under a 1 s limit");
    let preference = limited.stages.iter().find(|s| s.name == "preference");
    if let Some(p) = preference {
        assert_ne!(p.status, agvplan::planning::StageStatus::Optimal);
    }
}
