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
    /// Build a waypoint graph on a DEM (default: the shipped one) or a procedural terrain.
    Terrain(TerrainArgs),
    /// Simulate random missions on a terrain graph and write one CSV row per traversed edge.
    Simulate(SimulateArgs),
    /// Train a learner of autonomous feasibility on a dataset.
    Train(TrainArgs),
    /// Time filling the preferences of a 10,000-edge graph from a model; writes Markdown.
    BenchPredict(BenchPredictArgs),
    /// Time the Pareto engine on terrain graphs; writes Markdown.
    BenchPareto(BenchParetoArgs),
    /// Solve every TSPLIB instance as a closed walk through all nodes; writes Markdown.
    BenchTsplib(BenchTsplibArgs),
    /// The exact Pareto front of a mission (JSON, CSV, plots), with the lex, probe and
    /// distance-only points marked.
    Pareto(ParetoArgs),
    /// Plan again from the current node after edges were blocked or re-costed, or new
    /// mandatory nodes appeared.
    Replan(ReplanArgs),
    /// Draw the seeded benchmark instances (missions with a weather each).
    BenchmarkInstances(BenchmarkInstancesArgs),
    /// Run every method on the benchmark instances; write runs, tables and pictures.
    Experiment(ExperimentArgs),
    /// Join the runs of `experiment --shard` and write the tables.
    Merge(MergeArgs),
    /// Score a trained model on a dataset (every row).
    Evaluate(EvaluateArgs),
}

#[derive(Clone, Copy, ValueEnum)]
enum LearnerArg {
    Mlp,
    Logistic,
}

#[derive(Args)]
struct TrainArgs {
    #[arg(long, value_enum)]
    model: LearnerArg,
    /// Dataset CSV (from `agvplan simulate` or another simulator with the same columns).
    #[arg(long)]
    data: PathBuf,
    /// Model file to write.
    #[arg(long)]
    out: PathBuf,
    /// Metrics JSON to write.
    #[arg(long)]
    metrics: Option<PathBuf>,
    /// Seed of the split and of the network's initialisation and shuffling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// MLP hidden layer widths.
    #[arg(long, value_delimiter = ',', default_value = "32,32,32")]
    hidden: Vec<usize>,
    #[arg(long, default_value_t = 0.05)]
    learning_rate: f64,
    #[arg(long, default_value_t = 0.9)]
    momentum: f64,
    #[arg(long, default_value_t = 64)]
    batch_size: usize,
    #[arg(long, default_value_t = 200)]
    max_epochs: usize,
    #[arg(long, default_value_t = 10)]
    patience: usize,
    /// Logistic regression: L2 weight.
    #[arg(long, default_value_t = 1e-4)]
    alpha: f64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct BenchPredictArgs {
    /// Model file.
    #[arg(long)]
    model: PathBuf,
    #[arg(long, default_value_t = 10_000)]
    edges: usize,
    #[arg(long, default_value_t = 50)]
    repeats: usize,
    /// Markdown file to write (rewritten).
    #[arg(long, default_value = "results/bench-predict.md")]
    out: PathBuf,
}

#[derive(Args)]
struct BenchParetoArgs {
    /// The 300-node terrain graph.
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
    #[arg(long, default_value_t = 50)]
    instances: usize,
    #[arg(long, default_value_t = 10)]
    large_instances: usize,
    #[arg(long, default_value_t = 10_000)]
    large_waypoints: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, default_value = "results/bench-pareto.md")]
    out: PathBuf,
}

#[derive(Args)]
struct BenchmarkInstancesArgs {
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
    /// Instances per group (fine, moderate, difficult, mixed).
    #[arg(long, default_value_t = 50)]
    per_group: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, default_value = "instances/benchmarks/instances.json")]
    out: PathBuf,
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct ExperimentArgs {
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
    #[arg(long, default_value = "instances/benchmarks/instances.json")]
    instances: PathBuf,
    /// The network's model file.
    #[arg(long, default_value = "results/model-mlp.json")]
    nn: PathBuf,
    /// Logistic regression's model file.
    #[arg(long, default_value = "results/model-logistic.json")]
    lr: PathBuf,
    /// Learners' metrics (for the calibration plot); skipped when absent.
    #[arg(long, default_value = "results/metrics-mlp.json")]
    nn_metrics: PathBuf,
    #[arg(long, default_value = "results/metrics-logistic.json")]
    lr_metrics: PathBuf,
    /// Where the outputs go.
    #[arg(long, default_value = "results")]
    out_dir: PathBuf,
    /// Run only shard I of N (1-based): writes runs-shard-I-of-N.csv for `merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Overwrite existing outputs.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct MergeArgs {
    /// Shard run files (runs-shard-*.csv).
    shards: Vec<PathBuf>,
    #[arg(long, default_value = "results")]
    out_dir: PathBuf,
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct BenchTsplibArgs {
    #[arg(long, default_value = "instances/tsplib")]
    dir: PathBuf,
    #[arg(long, default_value_t = 60.0)]
    time_limit: f64,
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Auto)]
    connectivity: ConnectivityArg,
    #[arg(long, default_value = "results/bench-tsplib.md")]
    out: PathBuf,
}

#[derive(Args)]
struct EvaluateArgs {
    #[arg(long)]
    model: PathBuf,
    #[arg(long)]
    data: PathBuf,
}

#[derive(Args)]
struct SimulateArgs {
    /// Terrain graph JSON (from `agvplan terrain`).
    #[arg(long)]
    graph: PathBuf,
    #[arg(long, default_value_t = 6000)]
    missions: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Dataset CSV to write.
    #[arg(long)]
    out: PathBuf,
    /// Random missions per weather class for the intervention calibration summary.
    #[arg(long, default_value_t = 50)]
    calibration: usize,
    /// Overwrite --out if it exists.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct TerrainArgs {
    /// DEM file (.npz); default instances/dem/jacksboro_fault_dem.npz.
    #[arg(long, conflicts_with = "procedural")]
    dem: Option<PathBuf>,
    /// Use a seeded procedural terrain of SIZE x SIZE cells (30 m) instead of a DEM.
    #[arg(long)]
    procedural: Option<usize>,
    /// DEM window ROW0,COL0,ROWS,COLS; default for the shipped DEM: 120,140,100,120; `full` for all.
    #[arg(long)]
    window: Option<String>,
    #[arg(long, default_value_t = 300)]
    waypoints: usize,
    /// Steepest passable edge, degrees.
    #[arg(long, default_value_t = 25.0)]
    max_slope: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Graph JSON to write.
    #[arg(long)]
    out: PathBuf,
    /// Map to write (.png or .svg).
    #[arg(long)]
    map: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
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
    /// Cut rounds that start from the cuts the LP relaxation violates (max-flow separation).
    CutsLp,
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
    /// The fastest exact engine for the case: dp up to 16 mandatory nodes, reduced above, full
    /// when a pass limit is set.
    Auto,
    /// The flow MILP on the whole graph (HiGHS); the only engine exact with a pass limit.
    #[value(alias = "milp")]
    Full,
    /// Terminal reduction to Pareto pieces, then the tour MILP on the terminal multigraph.
    Reduced,
    /// Terminal reduction to Pareto pieces, then a bi-objective Held-Karp DP (<= 16 targets).
    #[value(alias = "pareto")]
    Dp,
    /// The cross-check: lexicographic shortest paths and Held-Karp (distance, lex with eps 0,
    /// weighted).
    ScalarDp,
}

#[derive(Args)]
struct SolveArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    preferences: PreferenceArgs,
}

/// How to plan, shared by `solve` and `replan`.
#[derive(Args)]
struct PlanArgs {
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Distance)]
    objective: ObjectiveArg,
    /// lex: allowed relative excess over the shortest distance.
    #[arg(long, default_value_t = 0.0)]
    eps: f64,
    /// weighted: weight of preference against distance.
    #[arg(long, default_value_t = 1.0)]
    lambda: f64,
    #[arg(long, value_enum, default_value_t = EngineArg::Auto)]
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
struct ReplanArgs {
    /// Graph file (.json, .tsp, .tsv/.txt edge list).
    #[arg(long)]
    graph: PathBuf,
    /// Where the mission started: its plan is made first, and the replan reuses its Pareto
    /// searches where the changes leave them valid (without it, the replan starts from scratch).
    #[arg(long)]
    start: Option<String>,
    /// Where the vehicle is now.
    #[arg(long)]
    current: String,
    #[arg(long)]
    end: String,
    /// The mission's mandatory nodes, comma-separated.
    #[arg(long, default_value = "")]
    mandatory: String,
    /// Mandatory nodes already visited, comma-separated.
    #[arg(long, default_value = "")]
    visited: String,
    /// An edge that became impassable, `U:V`; repeat for more.
    #[arg(long)]
    block: Vec<String>,
    /// A new preference for an edge, `U:V=COST`; repeat for more.
    #[arg(long)]
    recost: Vec<String>,
    /// New mandatory nodes, comma-separated.
    #[arg(long, default_value = "")]
    add_mandatory: String,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    preferences: PreferenceArgs,
}

#[derive(Args)]
struct PreferenceArgs {
    /// Fill edge preferences from this model file's predictions (needs --weather).
    #[arg(long, conflicts_with = "oracle")]
    model: Option<PathBuf>,
    /// Fill edge preferences from the simulator's true failure probabilities (needs --weather).
    #[arg(long)]
    oracle: bool,
    /// Weather RAIN,FOG,WIND (integers 0..10) for --model or --oracle.
    #[arg(long)]
    weather: Option<String>,
    /// How predictions become preferences.
    #[arg(long, value_enum, default_value_t = CostArg::Expected)]
    cost: CostArg,
}

#[derive(Args)]
struct ParetoArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[command(flatten)]
    preferences: PreferenceArgs,
    /// The lex point to mark: within (1 + eps) of the shortest distance.
    #[arg(long, default_value_t = 0.0)]
    eps: f64,
    /// Front as JSON (points with walks, and the marked points).
    #[arg(long)]
    out: PathBuf,
    /// Front as CSV (distance, preference, steps).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Pictures of the front (.svg or .png); repeat for both.
    #[arg(long)]
    plot: Vec<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum CostArg {
    /// 1 - p: expected interventions.
    Expected,
    /// 1 if p < 0.5: the rounded prediction.
    Binary,
    /// -ln p: maximise the probability of no intervention.
    Neglog,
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
    /// Also measure the targets of the fast-engine issue and append them: `bench-pareto` on
    /// `--graph` (50 instances, 10 on a 10,000-waypoint graph) and `bench-tsplib` on
    /// `--tsplib-dir` (time limit 60 s each).
    #[arg(long)]
    with_targets: bool,
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
    #[arg(long, default_value = "instances/tsplib")]
    tsplib_dir: PathBuf,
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
        ConnectivityArg::CutsLp => ConnectivityChoice::Fixed(Connectivity::LpCutRounds),
    }
}

/// Fills the graph's preferences from a model or the oracle, if asked.
fn fill_preferences(
    graph: &mut agvplan::graph::Graph,
    args: &PreferenceArgs,
) -> anyhow::Result<()> {
    use agvplan::learn::costs::{apply_model, apply_oracle, CostKind};
    let kind = match args.cost {
        CostArg::Expected => CostKind::Expected,
        CostArg::Binary => CostKind::Binary,
        CostArg::Neglog => CostKind::Neglog,
    };
    if args.model.is_some() || args.oracle {
        let Some(text) = &args.weather else {
            bail!("--model and --oracle need --weather RAIN,FOG,WIND");
        };
        let weather = agvplan::sim::Weather::parse(text)?;
        match &args.model {
            Some(path) => {
                let file = agvplan::learn::model_file::ModelFile::load(path)?;
                apply_model(graph, &file.model, weather, kind)?;
            }
            None => apply_oracle(graph, &agvplan::sim::FailureModel::default(), weather, kind)?,
        }
    } else if args.weather.is_some() {
        bail!("--weather is used with --model or --oracle");
    }
    Ok(())
}

fn pareto(args: ParetoArgs) -> anyhow::Result<ExitCode> {
    use agvplan::planning::front::FrontPoint;
    use agvplan::planning::probe::probe_walk;
    use agvplan::plot::chart::{write_chart, Chart, Series};
    use plotters::style::RGBColor;
    for p in std::iter::once(&args.out)
        .chain(&args.csv)
        .chain(&args.plot)
    {
        refuse_overwrite(p, args.force)?;
    }
    if args.mission.max_passes.is_some() {
        bail!("the exact Pareto front is computed without a pass limit");
    }
    if !(args.eps.is_finite() && args.eps >= 0.0) {
        bail!("--eps must be finite and >= 0");
    }
    let (mut graph, mission) = load(&args.mission)?;
    fill_preferences(&mut graph, &args.preferences)?;
    let front = agvplan::planning::pareto_front(&graph, &mission)?;
    let labels = |w: &[agvplan::graph::NodeId]| {
        w.iter()
            .map(|&v| graph.label(v).to_string())
            .collect::<Vec<_>>()
    };
    let point = |p: &FrontPoint| serde_json::json!({ "distance": p.distance, "preference": p.preference, "walk": labels(&p.walk) });
    let shortest = front.shortest().expect("a reachable mission has a walk");
    let lex = front
        .lex(args.eps)
        .expect("the shortest point is within the cap");
    let probe_walk = probe_walk(&graph, &mission).expect("reachable");
    let probe_p: f64 = probe_walk
        .windows(2)
        .map(|s| graph.preference(graph.find_edge(s[0], s[1]).expect("walk edge")))
        .sum();
    let probe = front
        .within_preference(probe_p)
        .expect("the probe walk is a walk");
    let doc = serde_json::json!({
        "points": front.points.iter().map(point).collect::<Vec<_>>(),
        "distance_only": point(shortest),
        "lex": { "eps": args.eps, "point": point(lex) },
        "probe": { "probe_preference": probe_p, "point": point(probe) },
        "pieces": front.pieces,
        "reduction_seconds": front.reduction_seconds,
        "dp_seconds": front.dp_seconds,
    });
    std::fs::write(&args.out, serde_json::to_string_pretty(&doc)? + "\n")
        .with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(csv) = &args.csv {
        let mut text = String::from("distance,preference,steps\n");
        for p in &front.points {
            text.push_str(&format!(
                "{},{},{}\n",
                p.distance,
                p.preference,
                p.walk.len() - 1
            ));
        }
        std::fs::write(csv, text).with_context(|| format!("writing {}", csv.display()))?;
    }
    let km = |p: &FrontPoint| (p.distance / 1000.0, p.preference);
    let lex_name = format!("lex, eps = {}", args.eps);
    for path in &args.plot {
        let chart = Chart {
            title: "Pareto front: distance vs preference",
            x_label: "distance / 1000 (km on terrain graphs)",
            y_label: "preference",
            series: vec![
                Series {
                    name: "Pareto front",
                    points: front.points.iter().map(km).collect(),
                    color: RGBColor(60, 60, 60),
                    line: true,
                },
                Series {
                    name: "distance only (PCO)",
                    points: vec![km(shortest)],
                    color: RGBColor(200, 40, 40),
                    line: false,
                },
                Series {
                    name: &lex_name,
                    points: vec![km(lex)],
                    color: RGBColor(40, 100, 200),
                    line: false,
                },
                Series {
                    name: "probe (PCMCO)",
                    points: vec![km(probe)],
                    color: RGBColor(30, 150, 60),
                    line: false,
                },
            ],
            diagonal: false,
        };
        write_chart(path, &chart)?;
    }
    let last = front.points.last().expect("non-empty");
    println!(
        "{} non-dominated points (distance {} .. {}, preference {} .. {}); {} Pareto pieces; reduction {:.3} s, DP {:.3} s",
        front.points.len(),
        shortest.distance,
        last.distance,
        shortest.preference,
        last.preference,
        front.pieces,
        front.reduction_seconds,
        front.dp_seconds
    );
    Ok(ExitCode::SUCCESS)
}

fn plan_settings(plan: &PlanArgs, max_passes: Option<u32>, conn: ConnectivityArg) -> SolveSettings {
    let objective = match plan.objective {
        ObjectiveArg::Distance => Objective::Distance,
        ObjectiveArg::Lex => Objective::Lex { eps: plan.eps },
        ObjectiveArg::Probe => Objective::Probe,
        ObjectiveArg::Weighted => Objective::Weighted {
            lambda: plan.lambda,
        },
    };
    SolveSettings::default()
        .objective(objective)
        .engine(match plan.engine {
            EngineArg::Auto => Engine::Auto,
            EngineArg::Full => Engine::Full,
            EngineArg::Reduced => Engine::Reduced,
            EngineArg::Dp => Engine::Dp,
            EngineArg::ScalarDp => Engine::ScalarDp,
        })
        .max_passes(max_passes)
        .time_limit(plan.time_limit)
        .threads(plan.threads)
        .lp_bound(!plan.no_lp_bound)
        .connectivity(connectivity(conn))
}

/// Prints a report and turns its status into the exit code.
fn report_out(
    report: &agvplan::planning::SolveReport,
    graph: &agvplan::graph::Graph,
    json: bool,
) -> anyhow::Result<ExitCode> {
    if json {
        println!("{}", serde_json::to_string_pretty(&report.to_json(graph))?);
    } else {
        print!("{}", report.summary(graph));
    }
    Ok(match (report.status, &report.plan) {
        (SolveStatus::Infeasible, _) | (_, None) => ExitCode::from(1),
        _ => ExitCode::SUCCESS,
    })
}

fn solve(args: SolveArgs) -> anyhow::Result<ExitCode> {
    let (mut graph, mission) = load(&args.mission)?;
    fill_preferences(&mut graph, &args.preferences)?;
    let settings = plan_settings(
        &args.plan,
        args.mission.max_passes,
        args.mission.connectivity,
    );
    let report = agvplan::planning::solve(&graph, &mission, &settings)?;
    report_out(&report, &graph, args.plan.json)
}

fn replan(args: ReplanArgs) -> anyhow::Result<ExitCode> {
    use agvplan::planning::replan::{Changes, ReplanRequest, Replanner};
    let mut graph = read_graph(&args.graph, None)?;
    fill_preferences(&mut graph, &args.preferences)?;
    let labels = |text: &str| match MandatorySpec::parse(text) {
        MandatorySpec::Labels(l) => l,
        MandatorySpec::All => graph
            .node_ids()
            .map(|v| graph.label(v).to_string())
            .collect(),
    };
    let pair = |text: &str| -> anyhow::Result<(String, String)> {
        match text.split_once(':') {
            Some((u, v)) if !u.is_empty() && !v.is_empty() => Ok((u.to_string(), v.to_string())),
            _ => bail!("edge '{text}' must be written U:V"),
        }
    };
    let mut changes = Changes {
        new_mandatory: labels(&args.add_mandatory),
        ..Changes::default()
    };
    for b in &args.block {
        changes.blocked.push(pair(b)?);
    }
    for r in &args.recost {
        let Some((edge, cost)) = r.split_once('=') else {
            bail!("--recost '{r}' must be written U:V=COST");
        };
        let cost: f64 = cost
            .trim()
            .parse()
            .with_context(|| format!("--recost '{r}': COST is not a number"))?;
        changes.recost.push((pair(edge)?, cost));
    }
    let request = ReplanRequest {
        current: args.current.clone(),
        end: args.end.clone(),
        mandatory: labels(&args.mandatory),
        visited: labels(&args.visited),
        changes,
    };
    let settings = plan_settings(&args.plan, None, ConnectivityArg::Auto);
    let mut planner = Replanner::new(graph, &settings)?;
    if let Some(start) = &args.start {
        let mandatory = MandatorySpec::Labels(request.mandatory.clone());
        let mission = Mission::from_labels(planner.graph(), start, &request.end, &mandatory)?;
        let first = planner.plan(&mission)?;
        eprintln!(
            "first plan from '{start}': {:?} in {:.4} s",
            first.status, first.solve_seconds
        );
    }
    let (_, report) = planner.replan(&request)?;
    report_out(&report, planner.graph(), args.plan.json)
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
    let mut table = agvplan::bench::run(&config, &mut |line| eprintln!("{line}"))?;
    if args.with_targets {
        let graph = read_graph(&args.graph, None)?;
        let pareto = agvplan::bench::ParetoBenchConfig {
            instances: 50,
            large_instances: 10,
            large_waypoints: 10_000,
            seed: args.seed,
        };
        let terrain = agvplan::bench::run_pareto(&pareto, &graph, &mut |l| eprintln!("{l}"))?;
        let tsplib_settings = SolveSettings::default()
            .time_limit(Some(60.0))
            .lp_bound(false);
        let tsplib = agvplan::bench::run_tsplib(&args.tsplib_dir, &tsplib_settings, &mut |l| {
            eprintln!("{l}")
        })?;
        for section in [terrain, tsplib] {
            table.push('\n');
            table.push_str(&section.replacen("# ", "## Targets: ", 1));
        }
    }
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(&args.out, table).with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

fn refuse_overwrite(path: &std::path::Path, force: bool) -> anyhow::Result<()> {
    if path.exists() && !force {
        bail!("{} exists; pass --force to overwrite it", path.display());
    }
    Ok(())
}

fn terrain(args: TerrainArgs) -> anyhow::Result<ExitCode> {
    use agvplan::terrain::{TerrainSource, DEFAULT_WINDOW};
    refuse_overwrite(&args.out, args.force)?;
    if let Some(m) = &args.map {
        refuse_overwrite(m, args.force)?;
    }
    let window = match args.window.as_deref() {
        Some("full") => None,
        Some(text) => {
            let v: Vec<usize> = text
                .split(',')
                .map(|x| x.trim().parse::<usize>())
                .collect::<Result<_, _>>()
                .with_context(|| format!("--window '{text}' must be ROW0,COL0,ROWS,COLS"))?;
            let [a, b, c, d] = v[..] else {
                bail!("--window '{text}' must be ROW0,COL0,ROWS,COLS");
            };
            Some([a, b, c, d])
        }
        None if args.dem.is_none() => Some(DEFAULT_WINDOW),
        None => None,
    };
    let source = match args.procedural {
        Some(size) => TerrainSource::Procedural { size },
        None => TerrainSource::Dem {
            path: args
                .dem
                .clone()
                .unwrap_or_else(agvplan::terrain::default_dem_path),
            window,
        },
    };
    let params = agvplan::terrain::waypoints::WaypointParams {
        waypoints: args.waypoints,
        max_slope: args.max_slope,
        seed: args.seed,
        ..Default::default()
    };
    let (terrain, doc) = agvplan::terrain::build(&source, &params)?;
    std::fs::write(&args.out, agvplan::io::json::write(&doc))
        .with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!(
        "wrote {}: {} waypoints, {} edges ({})",
        args.out.display(),
        doc.graph.node_count(),
        doc.graph.edge_count(),
        terrain.source
    );
    if let Some(m) = &args.map {
        agvplan::plot::map::write_map(m, &terrain, &doc.graph, &[])?;
        eprintln!("wrote {}", m.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn simulate(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    use agvplan::sim::dataset::{intervention_calibration, simulate, write_csv, DatasetParams};
    refuse_overwrite(&args.out, args.force)?;
    let graph = read_graph(&args.graph, None)?;
    let teacher = agvplan::sim::FailureModel::default();
    let params = DatasetParams {
        missions: args.missions,
        seed: args.seed,
        ..DatasetParams::default()
    };
    let started = std::time::Instant::now();
    let rows = simulate(&graph, &teacher, &params)?;
    write_csv(&args.out, &rows)?;
    let feasible = rows.iter().filter(|r| r.label == 1).count();
    println!(
        "wrote {}: {} rows from {} missions in {:.2} s; feasible rate {:.4}",
        args.out.display(),
        rows.len(),
        args.missions,
        started.elapsed().as_secs_f64(),
        feasible as f64 / rows.len().max(1) as f64
    );
    for class in agvplan::sim::WeatherClass::ALL {
        let of: Vec<_> = rows.iter().filter(|r| r.weather_class == class).collect();
        let ok = of.iter().filter(|r| r.label == 1).count();
        println!(
            "  {:<9} rows {:>6}, feasible rate {:.4}",
            class.name(),
            of.len(),
            ok as f64 / of.len().max(1) as f64
        );
    }
    if args.calibration > 0 {
        println!("interventions of distance-optimal walks ({} random missions per class, 1-10 mandatory nodes):", args.calibration);
        for c in intervention_calibration(&graph, &teacher, args.calibration, 10, args.seed)? {
            println!(
                "  {:<9} sampled mean {:.2}, expected mean {:.2}, mean walk {:.0} m in {:.1} steps",
                c.class.name(),
                c.mean_sampled,
                c.mean_expected,
                c.mean_distance_m,
                c.mean_steps
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_scores(name: &str, s: &agvplan::learn::metrics::Scores) {
    println!(
        "  {name:<10} rows {:>6}  accuracy {:.4}  majority {:.4}  log loss {:.4}  Brier {:.4}  AUC {:.4}",
        s.rows, s.accuracy, s.majority_rate, s.log_loss, s.brier, s.auc
    );
}

fn train(args: TrainArgs) -> anyhow::Result<ExitCode> {
    use agvplan::learn::train::{train, LearnerKind};
    refuse_overwrite(&args.out, args.force)?;
    if let Some(m) = &args.metrics {
        refuse_overwrite(m, args.force)?;
    }
    let rows = agvplan::sim::dataset::read_csv(&args.data)?;
    let kind = match args.model {
        LearnerArg::Mlp => LearnerKind::Mlp,
        LearnerArg::Logistic => LearnerKind::Logistic,
    };
    let mlp = agvplan::learn::mlp::MlpParams {
        hidden: args.hidden.clone(),
        learning_rate: args.learning_rate,
        momentum: args.momentum,
        batch_size: args.batch_size,
        max_epochs: args.max_epochs,
        patience: args.patience,
        seed: args.seed,
    };
    let logistic = agvplan::learn::logistic::LogisticParams {
        alpha: args.alpha,
        ..Default::default()
    };
    let bar = if args.quiet || kind == LearnerKind::Logistic {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(args.max_epochs as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} epoch {pos}/{len} {msg}")
            .expect("valid template"),
    );
    let mut progress = |epoch: usize, tl: f64, vl: f64| {
        bar.set_position(epoch as u64);
        bar.set_message(format!("train loss {tl:.4} validation loss {vl:.4}"));
    };
    let (file, metrics) = train(&rows, kind, args.seed, &mlp, &logistic, &mut progress)?;
    bar.finish_and_clear();
    std::fs::write(&args.out, file.to_json())
        .with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(m) = &args.metrics {
        std::fs::write(m, serde_json::to_string_pretty(&metrics)? + "\n")
            .with_context(|| format!("writing {}", m.display()))?;
    }
    println!(
        "trained {} on {} rows in {:.2} s{}",
        file.model.kind(),
        metrics.train.rows,
        metrics.train_seconds,
        match (metrics.epochs, metrics.best_epoch, metrics.rows_per_second) {
            (Some(e), Some(b), Some(r)) =>
                format!(" ({e} epochs, best {b}, {:.2} M rows/s)", r / 1e6),
            _ => String::new(),
        }
    );
    print_scores("train", &metrics.train);
    print_scores("validation", &metrics.validation);
    print_scores("test", &metrics.test);
    Ok(ExitCode::SUCCESS)
}

fn bench_predict(args: BenchPredictArgs) -> anyhow::Result<ExitCode> {
    let file = agvplan::learn::model_file::ModelFile::load(&args.model)?;
    let table =
        agvplan::bench::bench_prediction(&file.model, file.model.kind(), args.edges, args.repeats)?;
    print!("{table}");
    std::fs::write(&args.out, table).with_context(|| format!("writing {}", args.out.display()))?;
    Ok(ExitCode::SUCCESS)
}

fn bench_pareto(args: BenchParetoArgs) -> anyhow::Result<ExitCode> {
    let graph = read_graph(&args.graph, None)?;
    let config = agvplan::bench::ParetoBenchConfig {
        instances: args.instances,
        large_instances: args.large_instances,
        large_waypoints: args.large_waypoints,
        seed: args.seed,
    };
    let table = agvplan::bench::run_pareto(&config, &graph, &mut |line| eprintln!("{line}"))?;
    print!("{table}");
    std::fs::write(&args.out, table).with_context(|| format!("writing {}", args.out.display()))?;
    Ok(ExitCode::SUCCESS)
}

fn benchmark_instances(args: BenchmarkInstancesArgs) -> anyhow::Result<ExitCode> {
    refuse_overwrite(&args.out, args.force)?;
    let graph = read_graph(&args.graph, None)?;
    let b = agvplan::experiments::benchmark::generate(
        &graph,
        &args.graph.to_string_lossy(),
        args.per_group,
        args.seed,
    );
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(&args.out, b.to_json())
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {}: {} instances",
        args.out.display(),
        b.instances.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// Writes the tables of a set of runs into `dir`; returns the paths written.
fn write_tables(
    dir: &std::path::Path,
    rows: &[agvplan::experiments::runs::RunRow],
    force: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    use agvplan::experiments::tables;
    let (t2md, t2csv) = tables::table2(rows);
    let files = [
        ("table1.md", tables::table1_md(rows)),
        ("table1.csv", tables::table1_csv(rows)),
        ("table2.md", t2md),
        ("table2.csv", t2csv),
    ];
    let mut out = Vec::new();
    for (name, text) in files {
        let p = dir.join(name);
        refuse_overwrite(&p, force)?;
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
        out.push(p);
    }
    Ok(out)
}

fn experiment(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    use agvplan::experiments::{benchmark::Benchmark, figures, runs};
    use agvplan::learn::model_file::ModelFile;
    if let Some(t) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .context("setting up threads")?;
    }
    let graph = read_graph(&args.graph, None)?;
    let bench = Benchmark::load(&args.instances)?;
    let (nn, lr) = (ModelFile::load(&args.nn)?, ModelFile::load(&args.lr)?);
    let learners = runs::Learners {
        network: &nn.model,
        logistic: &lr.model,
    };
    let shard = match &args.shard {
        Some(s) => runs::Shard::parse(s)?,
        None => runs::Shard::ALL,
    };
    std::fs::create_dir_all(&args.out_dir)
        .with_context(|| format!("creating {}", args.out_dir.display()))?;
    let (runs_path, times_path) = if args.shard.is_some() {
        let tag = format!("{}-of-{}", shard.index + 1, shard.count);
        (
            args.out_dir.join(format!("runs-shard-{tag}.csv")),
            args.out_dir.join(format!("times-shard-{tag}.csv")),
        )
    } else {
        (
            args.out_dir.join("experiment-runs.csv"),
            args.out_dir.join("experiment-times.csv"),
        )
    };
    refuse_overwrite(&runs_path, args.force)?;
    let count = bench
        .instances
        .iter()
        .enumerate()
        .filter(|(k, _)| k % shard.count == shard.index)
        .count();
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(count as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} instances {elapsed}")
            .expect("valid template"),
    );
    let started = std::time::Instant::now();
    let (rows, times) = runs::run(&graph, &bench, &learners, shard, &|| bar.inc(1))?;
    bar.finish_and_clear();
    runs::write_rows(&runs_path, &rows)?;
    runs::write_rows(&times_path, &times)?;
    println!(
        "{} runs of {} instances in {:.1} s -> {}",
        rows.len(),
        count,
        started.elapsed().as_secs_f64(),
        runs_path.display()
    );
    if args.shard.is_some() {
        return Ok(ExitCode::SUCCESS);
    }
    for p in write_tables(&args.out_dir, &rows, args.force)? {
        println!("wrote {}", p.display());
    }
    let times_md = args.out_dir.join("solve-times.md");
    std::fs::write(
        &times_md,
        agvplan::experiments::tables::solve_times_md(&rows, &times),
    )?;
    // Pictures: the first instance of each weather class, and the learners' calibration.
    let terrain = agvplan::terrain::Terrain::from_npz(&agvplan::terrain::default_dem_path())?;
    let [r, c, h, w] = agvplan::terrain::DEFAULT_WINDOW;
    let terrain = terrain.window(r, c, h, w)?;
    for group in ["fine", "moderate", "difficult"] {
        if let Some(inst) = bench.instances.iter().find(|i| i.group == group) {
            for p in figures::pareto_fronts(&args.out_dir, &graph, inst, &learners)?
                .into_iter()
                .chain(figures::walk_map(
                    &args.out_dir,
                    &terrain,
                    &graph,
                    inst,
                    &learners,
                )?)
            {
                println!("wrote {}", p.display());
            }
        }
    }
    if args.nn_metrics.exists() && args.lr_metrics.exists() {
        let bins =
            |p: &std::path::Path| -> anyhow::Result<Vec<agvplan::learn::metrics::ReliabilityBin>> {
                let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p)?)?;
                serde_json::from_value(v["test"]["reliability"].clone())
                    .with_context(|| format!("reading the reliability bins of {}", p.display()))
            };
        for p in figures::calibration(
            &args.out_dir,
            &bins(&args.nn_metrics)?,
            &bins(&args.lr_metrics)?,
        )? {
            println!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    use agvplan::experiments::runs;
    if args.shards.is_empty() {
        bail!("name the shard run files to merge");
    }
    let parts = args
        .shards
        .iter()
        .map(|p| runs::read_rows(p))
        .collect::<Result<Vec<_>, _>>()?;
    let rows = runs::merge(parts)?;
    let out = args.out_dir.join("experiment-runs.csv");
    refuse_overwrite(&out, args.force)?;
    runs::write_rows(&out, &rows)?;
    println!("merged {} runs -> {}", rows.len(), out.display());
    for p in write_tables(&args.out_dir, &rows, args.force)? {
        println!("wrote {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn bench_tsplib(args: BenchTsplibArgs) -> anyhow::Result<ExitCode> {
    let settings = SolveSettings::default()
        .time_limit(Some(args.time_limit))
        .lp_bound(false)
        .connectivity(connectivity(args.connectivity));
    let table = agvplan::bench::run_tsplib(&args.dir, &settings, &mut |l| eprintln!("{l}"))?;
    print!("{table}");
    std::fs::write(&args.out, table).with_context(|| format!("writing {}", args.out.display()))?;
    Ok(ExitCode::SUCCESS)
}

fn evaluate(args: EvaluateArgs) -> anyhow::Result<ExitCode> {
    use agvplan::learn::Predict;
    let file = agvplan::learn::model_file::ModelFile::load(&args.model)?;
    let rows = agvplan::sim::dataset::read_csv(&args.data)?;
    let all: Vec<usize> = (0..rows.len()).collect();
    let samples = agvplan::learn::Samples::from_rows(&rows, &all);
    let s =
        agvplan::learn::metrics::score(&file.model.predict_feasible(&samples.x), &samples.y, 10);
    println!("{}", serde_json::to_string_pretty(&s)?);
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Solve(a) => solve(a),
        Command::ExportLp(a) => export(a),
        Command::Bench(a) => bench(a),
        Command::Terrain(a) => terrain(a),
        Command::Simulate(a) => simulate(a),
        Command::Train(a) => train(a),
        Command::Evaluate(a) => evaluate(a),
        Command::BenchPredict(a) => bench_predict(a),
        Command::BenchPareto(a) => bench_pareto(a),
        Command::BenchTsplib(a) => bench_tsplib(a),
        Command::Pareto(a) => pareto(a),
        Command::Replan(a) => replan(a),
        Command::BenchmarkInstances(a) => benchmark_instances(a),
        Command::Experiment(a) => experiment(a),
        Command::Merge(a) => merge(a),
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
