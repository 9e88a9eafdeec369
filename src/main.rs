//! The `agvplan` command line: parses arguments, calls the library, prints.

use agvplan::io::{read_graph, GraphFormat};
use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::formulation::Connectivity;
use agvplan::planning::{ConnectivityChoice, Engine, Objective, SolveSettings, SolveStatus};
use anyhow::{bail, Context};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "agvplan",
    version,
    about = "Exact multi-criteria mission planning for AGVs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a mission: a walk from --start to --end visiting every --mandatory node.
    Solve(SolveArgs),
    /// Write the MILP of a mission (stage 1, or stage 2 with --distance-cap) as LP or MPS.
    ExportLp(ExportArgs),
    /// Time the engines on seeded random geometric graphs and write a Markdown table.
    Bench(BenchArgs),
}

#[derive(Args)]
struct MissionArgs {
    /// Graph file (.json, .tsp, .tsv/.txt edge list).
    #[arg(long)]
    graph: PathBuf,
    /// Override the format implied by the extension: json, tsplib, edgelist.
    #[arg(long)]
    format: Option<String>,
    /// Start node label.
    #[arg(long)]
    start: String,
    /// End node label (equal to --start for a closed walk).
    #[arg(long)]
    end: String,
    /// Mandatory node labels, comma-separated, or `all`.
    #[arg(long, default_value = "")]
    mandatory: String,
    /// At most this many passes through any node.
    #[arg(long)]
    max_passes: Option<u32>,
    /// How the MILP keeps the walk connected.
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Auto)]
    connectivity: ConnectivityArg,
}

#[derive(Clone, Copy, ValueEnum)]
enum ConnectivityArg {
    Auto,
    /// Multi-commodity flow.
    Mcf,
    /// Cut constraints added in rounds.
    Cuts,
}

#[derive(Clone, Copy, ValueEnum)]
enum ObjectiveArg {
    Distance,
    Lex,
    Probe,
    Weighted,
}

#[derive(Clone, Copy, ValueEnum)]
enum EngineArg {
    Milp,
    Dp,
}

#[derive(Args)]
struct SolveArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Distance)]
    objective: ObjectiveArg,
    /// lex: allowed relative excess over the shortest distance.
    #[arg(long, default_value_t = 0.0)]
    eps: f64,
    /// weighted: weight of preference against distance.
    #[arg(long, default_value_t = 1.0)]
    lambda: f64,
    #[arg(long, value_enum, default_value_t = EngineArg::Milp)]
    engine: EngineArg,
    /// Wall-clock budget in seconds for all stages.
    #[arg(long)]
    time_limit: Option<f64>,
    /// HiGHS threads.
    #[arg(long)]
    threads: Option<u32>,
    /// Skip the LP relaxation bound (clarabel).
    #[arg(long)]
    no_lp_bound: bool,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct ExportArgs {
    #[command(flatten)]
    mission: MissionArgs,
    /// Output file; .lp or .mps picks the format.
    #[arg(long)]
    out: PathBuf,
    /// Write stage 2 instead: minimise preference subject to distance <= this cap.
    #[arg(long)]
    distance_cap: Option<f64>,
    /// Overwrite --out if it exists.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct BenchArgs {
    /// Markdown file to write.
    #[arg(long, default_value = "results/bench-solve.md")]
    out: PathBuf,
    /// Graph sizes (nodes).
    #[arg(long, value_delimiter = ',', default_value = "100,300,1000")]
    sizes: Vec<usize>,
    /// Mandatory set sizes.
    #[arg(long, value_delimiter = ',', default_value = "5,10")]
    mandatory: Vec<usize>,
    /// Seeded instances per configuration (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Time limit per solve, seconds.
    #[arg(long, default_value_t = 60.0)]
    time_limit: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn load(args: &MissionArgs) -> anyhow::Result<(agvplan::graph::Graph, Mission)> {
    let format = match &args.format {
        None => None,
        Some(name) => match GraphFormat::from_name(name) {
            Some(f) => Some(f),
            None => bail!("unknown --format '{name}' (json, tsplib, edgelist)"),
        },
    };
    let graph = read_graph(&args.graph, format)?;
    let mission = Mission::from_labels(
        &graph,
        &args.start,
        &args.end,
        &MandatorySpec::parse(&args.mandatory),
    )?;
    Ok((graph, mission))
}

fn connectivity(arg: ConnectivityArg) -> ConnectivityChoice {
    match arg {
        ConnectivityArg::Auto => ConnectivityChoice::Auto,
        ConnectivityArg::Mcf => ConnectivityChoice::Fixed(Connectivity::MultiCommodity),
        ConnectivityArg::Cuts => ConnectivityChoice::Fixed(Connectivity::CutRounds),
    }
}

fn solve(args: SolveArgs) -> anyhow::Result<ExitCode> {
    let (graph, mission) = load(&args.mission)?;
    let objective = match args.objective {
        ObjectiveArg::Distance => Objective::Distance,
        ObjectiveArg::Lex => Objective::Lex { eps: args.eps },
        ObjectiveArg::Probe => Objective::Probe,
        ObjectiveArg::Weighted => Objective::Weighted {
            lambda: args.lambda,
        },
    };
    let settings = SolveSettings::default()
        .objective(objective)
        .engine(match args.engine {
            EngineArg::Milp => Engine::Milp,
            EngineArg::Dp => Engine::Dp,
        })
        .max_passes(args.mission.max_passes)
        .time_limit(args.time_limit)
        .threads(args.threads)
        .lp_bound(!args.no_lp_bound)
        .connectivity(connectivity(args.mission.connectivity));
    let report = agvplan::planning::solve(&graph, &mission, &settings)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report.to_json(&graph))?);
    } else {
        print!("{}", report.summary(&graph));
    }
    Ok(match (report.status, &report.plan) {
        (SolveStatus::Infeasible, _) | (_, None) => ExitCode::from(1),
        _ => ExitCode::SUCCESS,
    })
}

fn export(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let (graph, mission) = load(&args.mission)?;
    let Some(format) = agvplan::planning::export::ModelFormat::from_extension(&args.out) else {
        bail!("--out must end in .lp or .mps: {}", args.out.display());
    };
    if args.out.exists() && !args.force {
        bail!(
            "{} exists; pass --force to overwrite it",
            args.out.display()
        );
    }
    let text = agvplan::planning::export::export_mission(
        &graph,
        &mission,
        args.mission.max_passes,
        connectivity(args.mission.connectivity),
        args.distance_cap,
        format,
    )?;
    std::fs::write(&args.out, text).with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

fn bench(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let config = agvplan::bench::BenchConfig {
        sizes: args.sizes,
        mandatory: args.mandatory,
        repeats: args.repeats,
        time_limit: args.time_limit,
        seed: args.seed,
    };
    let table = agvplan::bench::run(&config, &mut |line| eprintln!("{line}"))?;
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(&args.out, table).with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Solve(a) => solve(a),
        Command::ExportLp(a) => export(a),
        Command::Bench(a) => bench(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            let internal = matches!(
                e.downcast_ref::<agvplan::Error>(),
                Some(agvplan::Error::Solver(_) | agvplan::Error::Validation(_))
            );
            ExitCode::from(if internal { 3 } else { 2 })
        }
    }
}
