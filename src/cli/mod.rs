//! The command line: one file a subject (planning, data and learning, experiments,
//! benchmarks), the argument groups they share, and how errors become messages and exit codes.
//! Every pipeline it runs lives in the library.

mod args;
mod bench;
mod data;
mod decisions;
mod errors;
mod experiments;
mod maps;
mod planning;
mod progress;
mod serve;

pub use errors::{exit_code, message};

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// `agvplan`: exact multi-criteria mission planning for AGVs.
#[derive(Parser)]
#[command(
    name = "agvplan",
    version = agvplan::VERSION,
    about = "Exact multi-criteria mission planning for AGVs",
    after_help = "Exit codes: 0 solved (including a time limit with an incumbent), 1 infeasible or no incumbent, 2 bad input or usage, 3 internal error (a bug), 4 solver failure."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Memory budget of the run (e.g. 512M, 4G; default: half the physical memory). A file
    /// whose header claims more, or a DEM whose terrain build would need more, is refused
    /// before anything is allocated. It also bounds the Pareto searches, the DP and the branch
    /// and cut: `auto` switches from the DP to the reduced MILP, and to the full MILP when the
    /// searches do not fit; a branch and cut that reaches it stops with its best walk (status
    /// memory-limit); a front stops with the points proven.
    #[arg(long, global = true, value_parser = planning::parse_memory_arg)]
    memory_limit: Option<u64>,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a mission: a walk from --start to --end visiting every --mandatory node.
    Solve(planning::SolveArgs),
    /// The exact Pareto front of a mission (JSON, CSV, plots), with the lex, probe and
    /// distance-only points marked.
    Pareto(planning::ParetoArgs),
    /// Plan again from the current node after edges were blocked or re-costed, or new
    /// mandatory nodes appeared.
    Replan(planning::ReplanArgs),
    /// Write the MILP of a mission (stage 1, or stage 2 with --distance-cap) as LP or MPS.
    ExportLp(planning::ExportArgs),
    /// Build a waypoint graph on a DEM (default: the shipped one) or a procedural terrain.
    Terrain(data::TerrainArgs),
    /// Build a track graph from an OpenStreetMap extract (.osm.pbf), optionally on a DEM.
    Osm(maps::OsmArgs),
    /// Write the interactive HTML report of a mission: map, exact Pareto front, the selected
    /// point's walk and numbers (one self-contained file).
    Report(maps::ReportArgs),
    /// Simulate random missions on a terrain graph and write one CSV row per traversed edge.
    Simulate(data::SimulateArgs),
    /// Simulate decision instances (missions with a full observed cost vector each) for
    /// decision-focused learning; writes a .npz archive.
    Decisions(decisions::DecisionsArgs),
    /// Train a learner of autonomous feasibility on a dataset (with --loss spo+ or pfyl, for
    /// the decision).
    Train(data::TrainArgs),
    /// Score a trained model on a dataset (every row).
    Evaluate(data::EvaluateArgs),
    /// Write every edge's features under a weather (CSV), for an outside learner; read its
    /// predictions back with --preferences.
    Features(data::FeaturesArgs),
    /// Draw the seeded benchmark instances (missions with a weather each).
    BenchmarkInstances(experiments::BenchmarkInstancesArgs),
    /// Run every method on the benchmark instances; write runs, tables and pictures.
    Experiment(experiments::ExperimentArgs),
    /// Join the runs of `experiment --shard` and write the tables.
    Merge(experiments::MergeArgs),
    /// Measure the simulated world against its design targets (PCO interventions, headroom,
    /// learnability); writes results/calibration.md.
    Calibrate(experiments::CalibrateArgs),
    /// Benchmarks: engines, pareto, tsplib, predict (each writes Markdown to results/).
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// The mission planner in a browser, and its JSON API (`GET /`, `/api/...`).
    Serve(serve::ServeArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    if let Some(bytes) = cli.memory_limit {
        agvplan::memory::set_limit(bytes);
    }
    if !matches!(cli.command, Command::Serve(_)) {
        stop_on_ctrl_c();
    }
    match cli.command {
        Command::Solve(a) => planning::solve(a),
        Command::Pareto(a) => planning::pareto(a),
        Command::Replan(a) => planning::replan(a),
        Command::ExportLp(a) => planning::export(a),
        Command::Terrain(a) => data::terrain(a),
        Command::Osm(a) => maps::osm(a),
        Command::Report(a) => maps::report(a),
        Command::Simulate(a) => data::simulate(a),
        Command::Decisions(a) => decisions::decisions(a),
        Command::Train(a) => data::train(a),
        Command::Evaluate(a) => data::evaluate(a),
        Command::Features(a) => data::features(a),
        Command::BenchmarkInstances(a) => experiments::benchmark_instances(a),
        Command::Experiment(a) => experiments::experiment(a),
        Command::Merge(a) => experiments::merge(a),
        Command::Calibrate(a) => experiments::calibrate(a),
        Command::Bench(c) => bench::bench(c),
        Command::Serve(a) => serve::serve(a),
    }
}

/// Ctrl-C asks the running solves to stop ([`agvplan::interrupt::request`]): `solve` then
/// prints its best walk with the status `interrupted` and exits 130. With nothing running, or
/// at a second Ctrl-C, the program ends at once with 130.
fn stop_on_ctrl_c() {
    static PRESSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    // An error means a handler is already set (never here): Ctrl-C then just ends the program.
    let _ = ctrlc::set_handler(|| {
        let again = PRESSED.swap(true, std::sync::atomic::Ordering::SeqCst);
        if again || !agvplan::interrupt::request() {
            std::process::exit(130);
        }
        eprintln!("interrupted: stopping the solve (Ctrl-C again to quit now)");
    });
}

/// Restores the default action of SIGPIPE, so that writing into a closed pipe (`agvplan ... |
/// head`) ends the program quietly with the usual status, as other Unix tools do. Rust ignores
/// SIGPIPE by default, which turns the write into a panic.
pub fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called once at the start of `main`, before any thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
