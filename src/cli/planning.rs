//! Planning commands: `solve`, `export-lp`, `pareto`, `replan`.

use super::args::{ConnectivityArg, MissionArgs, PlanArgs, PreferenceArgs, ProbeArg, WalkOutputs};
use agvplan::io::files::{check_writable, is_stdio, write_bytes};
use agvplan::io::read_graph_document;
use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::front::MarkedFront;
use agvplan::planning::model::export::{export_mission, ModelFormat};
use agvplan::planning::settings::DEFAULT_EPS;
use agvplan::planning::{pareto_front_within, Changes, FrontMethod, ReplanRequest, Replanner};
use agvplan::plot::front::write_front_chart;
use anyhow::bail;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `agvplan solve`.
#[derive(Args)]
pub struct SolveArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    preferences: PreferenceArgs,
    #[command(flatten)]
    outputs: WalkOutputs,
    /// Also write the interactive HTML report of the mission (its exact front, with the lex
    /// point at --eps and the probe point by --probe marked) on the DEM the graph was built on.
    #[arg(long)]
    report: Option<PathBuf>,
}

/// The least time limit the solve is given when reading the input took the whole limit: it
/// then stops at its first check and says so.
const MIN_TIME_LEFT: f64 = 1e-3;

/// Plans a mission and prints the report.
pub fn solve(args: SolveArgs) -> anyhow::Result<ExitCode> {
    let started = std::time::Instant::now();
    args.outputs.check()?;
    if let Some(p) = &args.report {
        check_writable(p, args.outputs.force)?;
    }
    let (doc, mission) = args.mission.load_document()?;
    let terrain = match &args.report {
        Some(_) => Some(super::maps::terrain_of(&doc)?),
        None => None,
    };
    let mut graph = doc.graph.clone();
    args.preferences.apply(&mut graph)?;
    let settings = args
        .plan
        .settings(args.mission.max_passes, args.mission.connectivity);
    // --time-limit is the whole command's: reading the graph (seconds for a complete graph of
    // thousands of nodes) counts against it.
    let settings = match args.plan.time_limit {
        Some(t) if t > 0.0 => {
            let left = t - started.elapsed().as_secs_f64();
            settings.time_limit(Some(left.max(MIN_TIME_LEFT)))
        }
        _ => settings,
    };
    let report = agvplan::planning::solve(&graph, &mission, &settings)?;
    args.outputs.write(&doc, &graph, &mission, &report)?;
    if let (Some(path), Some(terrain)) = (&args.report, &terrain) {
        let name = super::maps::file_name(&args.mission.graph);
        super::maps::write_report(
            path,
            &name,
            terrain,
            &graph,
            &mission,
            args.plan.eps,
            args.plan.probe.into(),
        )?;
    }
    report_out(&report, &graph, args.plan.json)
}

/// `agvplan export-lp`.
#[derive(Args)]
pub struct ExportArgs {
    #[command(flatten)]
    mission: MissionArgs,
    /// Output file; .lp or .mps picks the format (`-`: standard output, with --model-format).
    #[arg(long)]
    out: PathBuf,
    /// The format when --out does not tell it: lp or mps.
    #[arg(long)]
    model_format: Option<String>,
    /// Write stage 2 instead: minimise preference subject to distance <= this cap.
    #[arg(long)]
    distance_cap: Option<f64>,
    /// Overwrite --out if it exists.
    #[arg(long)]
    force: bool,
}

/// Writes a stage's MILP as LP or MPS.
pub fn export(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let format = match args.model_format.as_deref() {
        Some("lp") => ModelFormat::Lp,
        Some("mps") => ModelFormat::Mps,
        Some(other) => bail!("--model-format must be lp or mps, got '{other}'"),
        None => match ModelFormat::from_extension(&args.out) {
            Some(f) => f,
            None => bail!(
                "--out must end in .lp or .mps (or give --model-format): {}",
                args.out.display()
            ),
        },
    };
    check_writable(&args.out, args.force)?;
    let (graph, mission) = args.mission.load()?;
    let text = export_mission(
        &graph,
        &mission,
        args.mission.max_passes,
        args.mission.connectivity.into(),
        args.distance_cap,
        format,
    )?;
    write_bytes(&args.out, text.as_bytes())?;
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// Parses `--memory-limit`.
pub fn parse_memory_arg(text: &str) -> Result<u64, String> {
    agvplan::planning::settings::parse_memory(text).map_err(|e| e.to_string())
}

/// `agvplan pareto`.
#[derive(Args)]
pub struct ParetoArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[command(flatten)]
    preferences: PreferenceArgs,
    /// The lex point to mark: within (1 + eps) of the shortest distance.
    #[arg(long, default_value_t = DEFAULT_EPS)]
    eps: f64,
    /// The probe of the marked PCMCO point.
    #[arg(long, value_enum, default_value_t = ProbeArg::Greedy)]
    probe: ProbeArg,
    /// Front as JSON (points with walks, and the marked points; `-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Front as CSV (distance, preference, steps).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Pictures of the front (.svg or .png); repeat for both.
    #[arg(long)]
    plot: Vec<PathBuf>,
    /// The front as GeoJSON: one walk feature per point, with its marks.
    #[arg(long)]
    geojson: Option<PathBuf>,
    /// Wall-clock budget in seconds for the front (reading aside). On reaching it the front
    /// holds the points proven so far, each exact, and says so (status `time-limit`).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// Computes the exact front and writes it.
pub fn pareto(args: ParetoArgs) -> anyhow::Result<ExitCode> {
    for p in std::iter::once(&args.out)
        .chain(&args.csv)
        .chain(&args.plot)
        .chain(&args.geojson)
    {
        check_writable(p, args.force)?;
    }
    if args.mission.max_passes.is_some() {
        bail!("the exact Pareto front is computed without a pass limit (drop --max-passes)");
    }
    let (doc, mission) = args.mission.load_document()?;
    let mut graph = doc.graph.clone();
    args.preferences.apply(&mut graph)?;
    let limit = agvplan::memory::limit();
    if let Some(t) = args.time_limit {
        if !(t.is_finite() && t > 0.0) {
            bail!("--time-limit must be a positive number of seconds, got {t}");
        }
    }
    let front = pareto_front_within(
        &graph,
        &mission,
        FrontMethod::Auto,
        limit,
        args.time_limit,
        None,
    )?;
    let marked = MarkedFront::new(&graph, &mission, front, args.eps, args.probe.into())?;
    let json = serde_json::to_string_pretty(&marked.to_json(&graph))? + "\n";
    write_bytes(&args.out, json.as_bytes())?;
    if let Some(csv) = &args.csv {
        write_bytes(csv, marked.to_csv().as_bytes())?;
    }
    for path in &args.plot {
        write_front_chart(path, &marked)?;
    }
    if let Some(path) = &args.geojson {
        let text = agvplan::plot::geojson::front_geojson(&doc, &graph, &mission, &marked)?;
        write_bytes(path, text.as_bytes())?;
    }
    let to_stdout = std::iter::once(&args.out)
        .chain(&args.csv)
        .chain(&args.plot)
        .chain(&args.geojson)
        .any(|p| is_stdio(p));
    if to_stdout {
        eprintln!("{}", marked.summary());
    } else {
        println!("{}", marked.summary());
    }
    Ok(ExitCode::SUCCESS)
}

/// `agvplan replan`.
#[derive(Args)]
pub struct ReplanArgs {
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
    #[command(flatten)]
    outputs: WalkOutputs,
}

/// Plans again after changes, from the current node.
pub fn replan(args: ReplanArgs) -> anyhow::Result<ExitCode> {
    args.outputs.check()?;
    let doc = read_graph_document(&args.graph, None)?;
    let mut graph = doc.graph.clone();
    args.preferences.apply(&mut graph)?;
    let labels = |text: &str| MandatorySpec::parse(text).labels(&graph);
    let changes = Changes {
        blocked: args
            .block
            .iter()
            .map(|b| Changes::parse_edge(b))
            .collect::<Result<_, _>>()?,
        recost: args
            .recost
            .iter()
            .map(|r| Changes::parse_recost(r))
            .collect::<Result<_, _>>()?,
        new_mandatory: labels(&args.add_mandatory),
    };
    let request = ReplanRequest {
        current: args.current.clone(),
        end: args.end.clone(),
        mandatory: labels(&args.mandatory),
        visited: labels(&args.visited),
        changes,
    };
    let settings = args.plan.settings(None, ConnectivityArg::Auto);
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
    let (mission, report) = planner.replan(&request)?;
    args.outputs
        .write(&doc, planner.graph(), &mission, &report)?;
    report_out(&report, planner.graph(), args.plan.json)
}

/// Prints a report (JSON or the summary) and turns its status into the exit code: 130 when it
/// was interrupted (Ctrl-C), else 1 when it is infeasible or has no plan.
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
        (agvplan::planning::SolveStatus::Interrupted, _) => ExitCode::from(130),
        (agvplan::planning::SolveStatus::Infeasible, _) | (_, None) => ExitCode::from(1),
        _ => ExitCode::SUCCESS,
    })
}
