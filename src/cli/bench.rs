//! `agvplan bench <engines|pareto|tsplib|predict>`: the benchmarks, each writing Markdown.

use super::args::ConnectivityArg;
use agvplan::bench::engines::{run, run_with_targets, BenchConfig};
use agvplan::bench::pareto::{run_pareto, ParetoBenchConfig};
use agvplan::bench::predict::{bench_prediction, DEFAULT_EDGES, DEFAULT_REPEATS};
#[cfg(unix)]
use agvplan::bench::tsplib::{run_tsplib, TsplibBench};
use agvplan::io::files::{is_stdio, write_bytes};
use agvplan::io::read_graph;
use agvplan::learn::model_file::AnyModel;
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
    /// The root LP bound of TSPLIB instances with each cut family: what each one closes.
    Cuts(CutsArgs),
    /// Time filling the preferences of the default graph and a 10,000-edge graph from a model,
    /// and scoring a dataset; another runtime's times beside (one thread).
    Predict(PredictArgs),
    /// Exact fronts for growing mandatory sets and lex with slack at |M| = 30 on the Helsinki
    /// street graph, each case a child process (time and peak memory).
    Scale(ScaleArgs),
    /// `agvplan serve` under load on loopback: plans and fronts of the benchmark missions at
    /// 1, 4 and 16 concurrent clients (throughput, p50 and p99 latency).
    Serve(ServeBenchArgs),
    /// The decision-focused learners' oracle: budget decisions solved a second on the
    /// same-map and new-map decision instances, one thread and every core.
    Decisions(super::decisions::DecisionBenchArgs),
}

/// `agvplan bench serve`.
#[derive(Args)]
pub struct ServeBenchArgs {
    /// Concurrent clients of each level, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,4,16")]
    clients: Vec<usize>,
    /// Plan requests a level.
    #[arg(long, default_value_t = 2000)]
    plans: usize,
    /// Front requests a level.
    #[arg(long, default_value_t = 200)]
    fronts: usize,
    /// The folder of graphs the server plans on (it must hold `jacksboro.json`).
    #[arg(long, default_value = "instances")]
    graphs: PathBuf,
    /// The folder of learners (it must hold `model-mlp.json`).
    #[arg(long, default_value = "results")]
    models: PathBuf,
    /// The benchmark missions.
    #[arg(long, default_value = "instances/benchmarks/instances.json")]
    benchmark: PathBuf,
    /// Markdown to write.
    #[arg(long, default_value = "results/bench-serve.md")]
    out: PathBuf,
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
    let name = match &command {
        BenchCommand::Engines(_) => "engines",
        BenchCommand::Pareto(_) => "pareto",
        BenchCommand::Tsplib(_) => "tsplib",
        BenchCommand::Cuts(_) => "cuts",
        BenchCommand::Predict(_) => "predict",
        BenchCommand::Scale(_) => "scale",
        BenchCommand::Serve(_) => "serve",
        BenchCommand::Decisions(_) => "decisions",
    };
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
                run_with_targets(&config, &graph, progress)?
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
        #[cfg(feature = "serve")]
        BenchCommand::Serve(a) => {
            if a.clients.is_empty() || a.clients.iter().any(|&c| c == 0 || c > 256) {
                anyhow::bail!("--clients must list counts of 1..256 clients");
            }
            let config = agvplan::bench::serve::ServeBenchConfig {
                clients: a.clients,
                plans: a.plans,
                fronts: a.fronts,
                benchmark: a.benchmark,
            };
            let table = agvplan::bench::serve::run_serve(&config, &a.graphs, &a.models, progress)?;
            (table, a.out)
        }
        #[cfg(not(feature = "serve"))]
        BenchCommand::Serve(_) => anyhow::bail!("this build has no server (feature `serve`)"),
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
        #[cfg(unix)]
        BenchCommand::Tsplib(a) => (tsplib_report(&a, progress)?, a.out),
        #[cfg(not(unix))]
        BenchCommand::Tsplib(_) => {
            anyhow::bail!("bench tsplib measures child processes with wait4: Unix only")
        }
        #[cfg(unix)]
        BenchCommand::Cuts(a) => (cuts_report(&a, progress)?, a.out),
        #[cfg(not(unix))]
        BenchCommand::Cuts(_) => {
            anyhow::bail!("bench cuts reads the optima of bench tsplib: Unix only")
        }
        BenchCommand::Decisions(a) => (super::decisions::bench_table(&a)?, a.out.clone()),
        BenchCommand::Predict(a) => {
            use agvplan::bench::predict::{BenchModel, PeerTime, PredictCases};
            let files = a
                .models
                .iter()
                .map(|p| AnyModel::load(p, a.model_output.into()))
                .collect::<agvplan::Result<Vec<_>>>()?;
            let models: Vec<BenchModel> = files
                .iter()
                .zip(&a.models)
                .map(|(f, path)| {
                    let file = path
                        .file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                    let name = match f {
                        AnyModel::Onnx(_) => {
                            format!("{file} ({} features)", f.feature_set().name())
                        }
                        _ => format!("{} ({} features)", f.kind(), f.feature_set().name()),
                    };
                    BenchModel {
                        name,
                        file,
                        model: f as &(dyn agvplan::learn::Predict + Sync),
                        features: f.feature_set(),
                    }
                })
                .collect();
            let graph = match &a.graph {
                Some(p) => Some(agvplan::io::read_graph(p, None)?),
                None => None,
            };
            let rows = match &a.data {
                Some(p) => Some(agvplan::sim::dataset::read_csv(p)?),
                None => None,
            };
            let peers: Vec<PeerTime> = match &a.peer_times {
                Some(p) => agvplan::io::read_csv_records(p, "peer times")?,
                None => Vec::new(),
            };
            let cases = PredictCases {
                default_graph: graph.as_ref(),
                dataset: rows.as_deref().map(|r| (r, a.dataset_repeats)),
                peer: a
                    .peer_times
                    .as_ref()
                    .map(|_| (a.peer_name.as_str(), peers.as_slice())),
            };
            (
                bench_prediction(&models, a.edges, a.repeats, &cases)?,
                a.out,
            )
        }
    };
    // One stamp a file, the library's own (bench tsplib) replaced by the command line's.
    let table = agvplan::provenance::markdown_stamp(&format!("agvplan bench {name}"))
        + agvplan::provenance::strip_stamp(&table);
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
    /// `--graph` (TSPLIB has `bench tsplib` and its own file).
    #[arg(long)]
    with_targets: bool,
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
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

/// Runs `bench cuts` as `a` asks.
#[cfg(unix)]
fn cuts_report(a: &CutsArgs, progress: &mut dyn FnMut(String)) -> anyhow::Result<String> {
    use agvplan::bench::cuts::{run_cuts, CutsBench};
    if !(a.time_limit.is_finite() && a.time_limit > 0.0) {
        anyhow::bail!("--time-limit must be a positive number of seconds");
    }
    let mut bench = CutsBench::new(&a.dir, a.time_limit);
    if !a.instances.is_empty() {
        bench.instances = a
            .instances
            .iter()
            .map(|n| a.dir.join(format!("{n}.tsp")))
            .collect();
    }
    let optima = agvplan::bench::tsplib::published_optima(&a.dir)?;
    Ok(run_cuts(&bench, &optima, progress)?)
}

/// `agvplan bench cuts`.
#[derive(Args)]
pub struct CutsArgs {
    /// The folder of the TSPLIB files (and `optima.txt`).
    #[arg(long, default_value = "../shared/data/tsplib")]
    dir: PathBuf,
    /// Instance names, comma-separated (default: ts225, pr439, pr1002, pr2392).
    #[arg(long, value_delimiter = ',')]
    instances: Vec<String>,
    /// Seconds one root LP may take.
    #[arg(long, default_value_t = 150.0)]
    time_limit: f64,
    /// Markdown file to write (`-`: standard output).
    #[arg(long, default_value = "results/bench-cuts.md")]
    out: PathBuf,
}

/// `agvplan bench tsplib`.
#[derive(Args)]
pub struct TsplibArgs {
    #[arg(long, default_value = "instances/tsplib")]
    dir: PathBuf,
    /// Seconds per instance of at most --small-nodes nodes.
    #[arg(long, default_value_t = 60.0)]
    time_limit: f64,
    /// Seconds per larger instance.
    #[arg(long, default_value_t = 600.0)]
    large_time_limit: f64,
    #[arg(long, default_value_t = 442)]
    small_nodes: usize,
    /// Instances with more nodes are skipped.
    #[arg(long, default_value_t = 442)]
    max_nodes: usize,
    /// Instances with fewer nodes are skipped.
    #[arg(long, default_value_t = 0)]
    min_nodes: usize,
    /// Skip the second solve of each proven instance with `--lp-bound never` (the `engine
    /// only` column), which doubles a long run of large instances.
    #[arg(long)]
    no_engine_pass: bool,
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Auto)]
    connectivity: ConnectivityArg,
    /// Concorde's published times (`name,nodes,seconds`), shown beside; skipped when absent.
    #[arg(long, default_value = "instances/concorde/bench99.csv")]
    concorde: PathBuf,
    /// Earlier runs' reports (Markdown tables with instance, status and time columns), whose
    /// times are shown beside this run's (later files win); default: the --out file, if there.
    #[arg(long = "previous")]
    previous: Vec<PathBuf>,
    /// Markdown file to write (`-`: standard output).
    #[arg(long, default_value = "results/bench-tsplib.md")]
    out: PathBuf,
}

/// Runs `bench tsplib` as `a` asks: each solve a child of this binary, under this run's
/// memory limit.
#[cfg(unix)]
fn tsplib_report(a: &TsplibArgs, progress: &mut dyn FnMut(String)) -> anyhow::Result<String> {
    use agvplan::bench::tsplib_table::{read_concorde, read_previous};
    let mut bench = TsplibBench::new(std::env::current_exe()?);
    bench.max_nodes = a.max_nodes;
    bench.min_nodes = a.min_nodes;
    bench.small_nodes = a.small_nodes;
    bench.small_time_limit = a.time_limit;
    bench.large_time_limit = a.large_time_limit;
    bench.engine_pass = !a.no_engine_pass;
    bench.global_args = vec![
        "--memory-limit".into(),
        agvplan::memory::limit().to_string(),
    ];
    let connectivity = clap::ValueEnum::to_possible_value(&a.connectivity)
        .map_or("auto".to_string(), |v| v.get_name().to_string());
    bench.solve_args = vec!["--connectivity".into(), connectivity];
    if a.concorde.exists() {
        bench.concorde = read_concorde(&a.concorde)?;
    }
    let previous = if a.previous.is_empty() && !is_stdio(&a.out) && a.out.exists() {
        vec![a.out.clone()]
    } else {
        a.previous.clone()
    };
    for p in &previous {
        let text = agvplan::io::files::read_text(p)?;
        for r in read_previous(&text, &p.display().to_string()) {
            bench.previous.retain(|b| b.name != r.name);
            bench.previous.push(r);
        }
    }
    Ok(run_tsplib(&a.dir, &bench, progress)?)
}

/// `agvplan bench predict`.
#[derive(Args)]
pub struct PredictArgs {
    /// Model file (agvplan JSON or ONNX); repeat for more (rows each).
    #[arg(long = "model", required = true)]
    models: Vec<PathBuf>,
    /// How ONNX models' outputs read.
    #[arg(long, value_enum, default_value_t = super::args::ModelOutputArg::Auto)]
    model_output: super::args::ModelOutputArg,
    /// The default graph, whose edges are filled too.
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: Option<PathBuf>,
    /// A dataset CSV (as `simulate` writes) whose rows are scored too.
    #[arg(long)]
    data: Option<PathBuf>,
    /// Timed runs of the dataset case.
    #[arg(long, default_value_t = agvplan::bench::predict::DEFAULT_DATASET_REPEATS)]
    dataset_repeats: usize,
    /// Another runtime's times on the same models and rows (CSV: model,case,rows,seconds),
    /// shown beside agvplan's.
    #[arg(long)]
    peer_times: Option<PathBuf>,
    /// The other runtime's name.
    #[arg(long, default_value = "onnxruntime")]
    peer_name: String,
    #[arg(long, default_value_t = DEFAULT_EDGES)]
    edges: usize,
    #[arg(long, default_value_t = DEFAULT_REPEATS)]
    repeats: usize,
    /// Markdown file to write (`-`: standard output).
    #[arg(long, default_value = "results/bench-predict.md")]
    out: PathBuf,
}
