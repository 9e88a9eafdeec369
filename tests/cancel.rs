//! Per-solve cancellation: a cancel token stops its own solve and no other, the stopped solve
//! returns its best walk as `interrupted`, and Ctrl-C on the command line does the same for
//! `solve` (exit 130). pcb442 (every city mandatory) takes the reduced engine well over the
//! seconds these tests wait before they stop it.

use agvplan::cancel::CancelSource;
use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::{solve, SolveSettings, SolveStatus};
use assert_cmd::cargo::CommandCargoExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The optimum of pcb442's closed walk (TSPLIB's published tour optimum; the closure does not
/// lower it, results/bench-tsplib.md).
const PCB442: f64 = 50778.0;

fn pcb442() -> (agvplan::graph::Graph, Mission) {
    let text = std::fs::read_to_string("instances/tsplib/pcb442.tsp").unwrap();
    let g = agvplan::io::tsplib::parse(&text, None).unwrap();
    let m = Mission::from_labels(&g, "1", "1", &MandatorySpec::All).unwrap();
    (g, m)
}

fn small() -> (agvplan::graph::Graph, Mission) {
    let text = std::fs::read_to_string("instances/jacksboro.json").unwrap();
    let g = agvplan::io::json::parse(&text, None).unwrap();
    let spec = MandatorySpec::parse("w3,w30,w120,w200");
    let m = Mission::from_labels(&g, "w0", "w12", &spec).unwrap();
    (g, m)
}

#[test]
fn a_cancelled_solve_stops_with_its_best_walk_and_the_other_solve_goes_on() {
    let (big, big_mission) = pcb442();
    let (g, m) = small();
    let expected = solve(&g, &m, &SolveSettings::default()).unwrap();
    let cancelled = CancelSource::new();
    let other = CancelSource::new();
    let settings = SolveSettings::default().time_limit(Some(600.0));
    let (stopped, others, waited) = std::thread::scope(|scope| {
        let big_settings = settings.cancel(Some(cancelled.token()));
        let (big, big_mission) = (&big, &big_mission);
        let big_solve = scope.spawn(move || {
            let started = Instant::now();
            let r = solve(big, big_mission, &big_settings);
            (r, started.elapsed())
        });
        // Solves beside it, on their own token, while it runs and after it was cancelled.
        let small_settings = SolveSettings::default().cancel(Some(other.token()));
        let (g, m) = (&g, &m);
        let small_solves = scope.spawn(move || {
            (0..20)
                .map(|_| {
                    std::thread::sleep(Duration::from_millis(100));
                    solve(g, m, &small_settings).unwrap()
                })
                .collect::<Vec<_>>()
        });
        // Past the first tour on a machine several times slower than the one this was written
        // on (there pcb442 takes 17 s to prove).
        std::thread::sleep(Duration::from_secs(3));
        cancelled.cancel();
        let (r, elapsed) = big_solve.join().unwrap();
        (r, small_solves.join().unwrap(), elapsed)
    });
    assert!(
        !agvplan::interrupt::requested(),
        "nothing process-wide was asked"
    );
    let report = stopped.expect("the first tour is found within the first seconds");
    assert_eq!(report.status, SolveStatus::Interrupted);
    let plan = report.plan.expect("the best walk found is returned");
    assert!(
        plan.distance >= PCB442 - 1e-6,
        "{} below the optimum",
        plan.distance
    );
    // Far below the 600 s limit: it stopped when asked (a generous margin for a busy machine).
    assert!(waited < Duration::from_secs(60), "stopped after {waited:?}");
    for r in others {
        assert_eq!(r.status, SolveStatus::Optimal);
        assert_eq!(
            r.plan.unwrap().distance,
            expected.plan.as_ref().unwrap().distance
        );
    }
}

#[test]
fn a_solve_whose_source_is_gone_does_not_start() {
    let (g, m) = small();
    let source = CancelSource::new();
    let token = source.token();
    drop(source);
    let r = solve(&g, &m, &SolveSettings::default().cancel(Some(token)));
    assert!(matches!(r, Err(agvplan::Error::Interrupted)), "{r:?}");
}

#[test]
fn ctrl_c_prints_the_best_walk_as_interrupted_and_exits_130() {
    let child = Command::cargo_bin("agvplan")
        .unwrap()
        .args(["solve", "--graph", "instances/tsplib/pcb442.tsp"])
        .args(["--start", "1", "--end", "1", "--mandatory", "all"])
        .args(["--time-limit", "600", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Well inside the solve (reading pcb442 and building its graph take under a second here).
    std::thread::sleep(Duration::from_secs(5));
    let started = Instant::now();
    // SAFETY: kill(2) on the child's pid, which has not been waited for yet.
    let sent = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(sent, 0);
    let out = child.wait_with_output().unwrap();
    assert!(started.elapsed() < Duration::from_secs(60));
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "interrupted");
    assert!(v["distance"].as_f64().unwrap() >= PCB442 - 1e-6);
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
}
