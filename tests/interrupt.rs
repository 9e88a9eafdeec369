//! A request to stop (`agvplan::interrupt`, Ctrl-C) ends a long solve within a second with
//! its best walk, said to be interrupted, and the next solve is not affected. Its own test
//! binary: the request reaches every solve of the process.

use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::{solve, Objective, SolveSettings, SolveStatus};
use std::path::Path;
use std::time::{Duration, Instant};

fn closed_walk(file: &str) -> (agvplan::graph::Graph, Mission) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("instances/tsplib")
        .join(file);
    let graph = agvplan::io::read_graph(&path, None).unwrap();
    let mission = Mission::from_labels(&graph, "1", "1", &MandatorySpec::All).unwrap();
    (graph, mission)
}

#[test]
fn a_request_stops_a_long_solve_and_the_next_runs_clean() {
    // pcb442's closed walk: about 20 s of branch and cut on this machine.
    let (graph, mission) = closed_walk("pcb442.tsp");
    let settings = SolveSettings::default().objective(Objective::Distance);
    let (stopped, outcome) = std::thread::scope(|scope| {
        let solving = scope.spawn(|| solve(&graph, &mission, &settings));
        std::thread::sleep(Duration::from_millis(1500));
        assert!(
            !solving.is_finished(),
            "the solve must still run when the stop is asked"
        );
        assert!(agvplan::interrupt::request(), "a solve was running");
        let asked = Instant::now();
        let outcome = solving.join().unwrap();
        (asked.elapsed(), outcome)
    });
    let report = outcome.unwrap();
    assert_eq!(report.status, SolveStatus::Interrupted);
    assert!(
        report.plan.unwrap().distance >= 50778.0,
        "at least pcb442's optimum"
    );
    assert!(
        stopped < Duration::from_secs(1),
        "stopped {stopped:?} after the request"
    );
    assert!(!agvplan::interrupt::requested(), "cleared with the solve");
    let (graph, mission) = closed_walk("berlin52.tsp");
    let report = solve(&graph, &mission, &settings).unwrap();
    assert_eq!(report.status, SolveStatus::Optimal);
    assert_eq!(report.objective, Some(7542.0));
}
