//! `agvplan bench <engines|pareto|tsplib|predict>`: the benchmarks, each writing Markdown.

use super::args::ConnectivityArg;
use agvplan::bench::engines::{run, run_with_targets, BenchConfig};
use agvplan::bench::pareto::{run_pareto, ParetoBenchConfig};
use agvplan::bench::predict::{bench_prediction, DEFAULT_EDGES, DEFAULT_REPEATS};
use agvplan::bench::tsplib::{replace_section, run_tsplib, TsplibBench};
use agvplan::io::files::{is_stdio, write_bytes};
use agvplan::io::read_graph;
use agvplan::learn::model_file::ModelFile;
use agvplan::planning::SolveSettings;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// The benchmarks.
#[derive(Subcommand)]
pub enum BenchCommand {
    /// Time the engines side by side on seeded random geometric graphs.
    Engines(EnginesArgs),
    /// Time the Pareto engine on terrain graphs (lex, the exact front, 10,000 waypoints,
    /// replanning).
    Pareto(ParetoArgs),
    /// Solve every TSPLIB instance of a folder as a closed walk through all nodes.
    Tsplib(TsplibArgs),
    /// Time filling the preferences of a 10,000-edge graph from a model.
    Predict(PredictArgs),
    /// Exact fronts for growing mandatory sets and lex with slack at |M| = 30 on the Helsinki
    /// street graph, each case a child process (time and peak memory).
    Scale(ScaleArgs),
}

/// `agvplan bench scale`.
#[derive(Args)]
pub struct ScaleArgs {
    /// Seed of the preferences and missions.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Missions per lex case (|M| = 30 on the street graph, 50 on the terrain graph).
    #[arg(long, default_value_t = 10)]
    lex_missions: usize,
    /// Missions per exact-front size.
    #[arg(long, default_value_t = 3)]
    front_missions: usize,
    /// Markdown to write.
    #[arg(long, default_value = "results/bench-scale.md")]
    out: PathBuf,
}

/// Runs one benchmark.
pub fn bench(command: BenchCommand) -> anyhow::Result<ExitCode> {
    let progress = &mut |line: String| eprintln!("{line}");
    let (table, out) = match command {
        BenchCommand::Engines(a) => {
            let d = BenchConfig::default();
            let config = BenchConfig {
                sizes: a.sizes.unwrap_or(d.sizes),
                mandatory: a.mandatory.unwrap_or(d.mandatory),
                repeats: a.repeats,
                time_limit: a.time_limit,
                seed: a.seed,
            };
            let table = if a.with_targets {
                let graph = read_graph(&a.graph, None)?;
                run_with_targets(&config, &graph, &a.tsplib_dir, progress)?
            } else {
                run(&config, progress)?
            };
            (table, a.out)
        }
        #[cfg(unix)]
        BenchCommand::Scale(a) => {
            let program = std::env::current_exe()?;
            let table = agvplan::bench::scale::run_scale(
                &program,
                std::path::Path::new("target/bench-scale"),
                a.seed,
                (a.lex_missions, a.front_missions),
                progress,
            )?;
            (table, a.out)
        }
        #[cfg(not(unix))]
        BenchCommand::Scale(_) => {
            anyhow::bail!("bench scale measures child processes with wait4: Unix only")
        }
        BenchCommand::Pareto(a) => {
            let graph = read_graph(&a.graph, None)?;
            let config = ParetoBenchConfig {
                instances: a.instances,
                large_instances: a.large_instances,
                large_waypoints: a.large_waypoints,
                seed: a.seed,
            };
            (run_pareto(&config, &graph, progress)?, a.out)
        }
        BenchCommand::Tsplib(a) => {
            let settings = SolveSettings::default()
                .lp_bound(false)
                .connectivity(a.connectivity.into());
            let bench = TsplibBench {
                max_nodes: a.max_nodes,
                small_nodes: a.small_nodes,
                small_time_limit: a.time_limit,
                large_time_limit: a.large_time_limit,
            };
            let section = run_tsplib(&a.dir, &settings, &bench, progress)?;
            // Into its section of an existing report (bench-solve.md), or a file of its own.
            let table = match std::fs::read_to_string(&a.out) {
                Ok(old) if !is_stdio(&a.out) && old.contains("\n## ") => {
                    replace_section(&old, "## TSPLIB closed walks", &section)
                }
                _ => format!(
                    "# TSPLIB closed walks\n\n{}",
                    section.trim_start_matches("## TSPLIB closed walks\n\n")
                ),
            };
            (table, a.out)
        }
        BenchCommand::Predict(a) => {
            let files = a
                .models
                .iter()
                .map(|p| ModelFile::load(p))
                .collect::<agvplan::Result<Vec<_>>>()?;
            let names: Vec<String> = files
                .iter()
                .map(|f| format!("{} ({} features)", f.model.kind(), f.feature_set().name()))
                .collect();
            let models: Vec<_> = files
                .iter()
                .zip(&names)
                .map(|(f, n)| {
                    (
                        n.as_str(),
                        &f.model as &dyn agvplan::learn::Predict,
                        f.feature_set(),
                    )
                })
                .collect();
            (bench_prediction(&models, a.edges, a.repeats)?, a.out)
        }
    };
    write_bytes(&out, table.as_bytes())?;
    if !is_stdio(&out) {
        eprintln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `agvplan bench engines`.
#[derive(Args)]
pub struct EnginesArgs {
    /// Markdown file to write (`-`: standard output).
    #[arg(long, default_value = "results/bench-solve.md")]
    out: PathBuf,
    /// Graph sizes (nodes); default 100,300,1000.
    #[arg(long, value_delimiter = ',')]
    sizes: Option<Vec<usize>>,
    /// Mandatory set sizes; default 5,10.
    #[arg(long, value_delimiter = ',')]
    mandatory: Option<Vec<usize>>,
    /// Seeded instances per configuration (the median is reported).
    #[arg(long, default_value_t = BenchConfig::default().repeats)]
    repeats: usize,
    /// Time limit per solve, seconds.
    #[arg(long, default_value_t = BenchConfig::default().time_limit)]
    time_limit: f64,
    #[arg(long, default_value_t = BenchConfig::default().seed)]
    seed: u64,
    /// Also measure the targets of the fast-engine issue and append them: `bench pareto` on
    /// `--graph` and `bench tsplib` on `--tsplib-dir` (20 s each up to 200 nodes, 300 s above).
    #[arg(long)]
    with_targets: bool,
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
    #[arg(long, default_value = "instances/tsplib")]
    tsplib_dir: PathBuf,
}

/// `agvplan bench pareto`.
#[derive(Args)]
pub struct ParetoArgs {
    /// The 300-node terrain graph.
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
    #[arg(long, default_value_t = ParetoBenchConfig::default().instances)]
    instances: usize,
    #[arg(long, default_value_t = ParetoBenchConfig::default().large_instances)]
    large_instances: usize,
    #[arg(long, default_value_t = ParetoBenchConfig::default().large_waypoints)]
    large_waypoints: usize,
    #[arg(long, default_value_t = ParetoBenchConfig::default().seed)]
    seed: u64,
    /// Markdown file to write (`-`: standard output).
    #[arg(long, default_value = "results/bench-pareto.md")]
    out: PathBuf,
}

/// `agvplan bench tsplib`.
#[derive(Args)]
pub struct TsplibArgs {
    #[arg(long, default_value = "instances/tsplib")]
    dir: PathBuf,
    /// Seconds per instance of at most --small-nodes nodes.
    #[arg(long, default_value_t = TsplibBench::default().small_time_limit)]
    time_limit: f64,
    /// Seconds per larger instance.
    #[arg(long, default_value_t = TsplibBench::default().large_time_limit)]
    large_time_limit: f64,
    #[arg(long, default_value_t = TsplibBench::default().small_nodes)]
    small_nodes: usize,
    /// Instances with more nodes are skipped.
    #[arg(long, default_value_t = TsplibBench::default().max_nodes)]
    max_nodes: usize,
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Auto)]
    connectivity: ConnectivityArg,
    /// Markdown file to write (`-`: standard output); a report with sections (such as
    /// results/bench-solve.md) gets its "## TSPLIB closed walks" section replaced.
    #[arg(long, default_value = "results/bench-solve.md")]
    out: PathBuf,
}

/// `agvplan bench predict`.
#[derive(Args)]
pub struct PredictArgs {
    /// Model file; repeat for more (a row each).
    #[arg(long = "model", required = true)]
    models: Vec<PathBuf>,
    #[arg(long, default_value_t = DEFAULT_EDGES)]
    edges: usize,
    #[arg(long, default_value_t = DEFAULT_REPEATS)]
    repeats: usize,
    /// Markdown file to write (`-`: standard output).
    #[arg(long, default_value = "results/bench-predict.md")]
    out: PathBuf,
}
