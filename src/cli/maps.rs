//! Map commands: `osm` (a track graph from OpenStreetMap) and `report` (the interactive HTML
//! report of a mission).

use super::args::{MissionArgs, PreferenceArgs, ProbeArg};
use agvplan::io::files::{check_writable, write_bytes};
use agvplan::io::osm::HighwayFilter;
use agvplan::planning::front::MarkedFront;
use agvplan::planning::pareto_front;
use agvplan::planning::settings::DEFAULT_EPS;
use agvplan::terrain::tracks::{track_graph, TrackParams};
use agvplan::terrain::Terrain;
use anyhow::bail;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `agvplan osm`.
#[derive(Args)]
pub struct OsmArgs {
    /// OpenStreetMap extract (.osm.pbf).
    #[arg(long)]
    pbf: PathBuf,
    /// Graph JSON to write (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// A DEM under the extract (.tif, .asc with .prj, or .npz): 3-D lengths, slopes and the
    /// hidden terrain attributes sampled along each way.
    #[arg(long)]
    dem: Option<PathBuf>,
    /// Highway types to keep, comma-separated, or `all`.
    #[arg(long, default_value = "track,path,service,unclassified")]
    highways: String,
    /// Keep every connected component (default: the largest).
    #[arg(long)]
    all_components: bool,
    /// Seed of the hidden fields computed on the DEM.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The graph as GeoJSON too.
    #[arg(long)]
    geojson: Option<PathBuf>,
    /// The graph as a ROS 2 Nav2 route-graph file too.
    #[arg(long)]
    nav2: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// Builds a track graph from an OpenStreetMap extract.
pub fn osm(args: OsmArgs) -> anyhow::Result<ExitCode> {
    check_writable(&args.out, args.force)?;
    for p in [&args.geojson, &args.nav2].into_iter().flatten() {
        check_writable(p, args.force)?;
    }
    let filter = HighwayFilter::parse(&args.highways)?;
    let extract = agvplan::io::osm::read(&args.pbf, &filter)?;
    let dem = args.dem.as_deref().map(Terrain::from_file).transpose()?;
    let params = TrackParams {
        all_components: args.all_components,
        seed: args.seed,
    };
    let doc = track_graph(&extract, dem.as_ref(), &params)?;
    write_bytes(&args.out, agvplan::io::json::write(&doc).as_bytes())?;
    let m = &doc.metadata;
    eprintln!(
        "wrote {}: {} nodes, {} edges from {} ways; dropped {} nodes in {} smaller components, {} duplicate stretches; {} references outside the extract",
        args.out.display(),
        doc.graph.node_count(),
        doc.graph.edge_count(),
        m["ways"],
        m["nodes_dropped_other_components"],
        m["components"].as_u64().unwrap_or(1).saturating_sub(1),
        m["duplicate_stretches_dropped"],
        m["references_outside_extract"],
    );
    graph_outputs(&doc, args.geojson.as_deref(), args.nav2.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// Writes a graph as GeoJSON and as a Nav2 route graph, where asked.
pub fn graph_outputs(
    doc: &agvplan::io::json::GraphDocument,
    geojson: Option<&std::path::Path>,
    nav2: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    if let Some(p) = geojson {
        write_bytes(p, agvplan::plot::geojson::graph_geojson(doc)?.as_bytes())?;
    }
    if let Some(p) = nav2 {
        write_bytes(p, agvplan::io::nav2::write(doc, &doc.graph).as_bytes())?;
    }
    Ok(())
}

/// `agvplan report`.
#[derive(Args)]
pub struct ReportArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[command(flatten)]
    preferences: PreferenceArgs,
    /// The lex point to mark: within (1 + eps) of the shortest distance.
    #[arg(long, default_value_t = DEFAULT_EPS)]
    eps: f64,
    /// The probe of the marked PCMCO point.
    #[arg(long, value_enum, default_value_t = ProbeArg::Ordered)]
    probe: ProbeArg,
    /// The DEM to draw (default: the one the graph was built on, from its metadata).
    #[arg(long)]
    dem: Option<PathBuf>,
    /// DEM window ROW0,COL0,ROWS,COLS with --dem (`full` for all).
    #[arg(long)]
    window: Option<String>,
    /// The report to write (.html; `-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Overwrite --out if it exists.
    #[arg(long)]
    force: bool,
}

/// Writes the interactive HTML report of a mission's exact front.
pub fn report(args: ReportArgs) -> anyhow::Result<ExitCode> {
    check_writable(&args.out, args.force)?;
    if args.mission.max_passes.is_some() {
        bail!(
            "the report's exact Pareto front is computed without a pass limit (drop --max-passes)"
        );
    }
    let (doc, mission) = args.mission.load_document()?;
    let terrain = match &args.dem {
        Some(path) => {
            let t = Terrain::from_file(path)?;
            match agvplan::terrain::parse_window(args.window.as_deref().unwrap_or("full"))? {
                Some([r, c, h, w]) => t.window(r, c, h, w)?,
                None => t,
            }
        }
        None => terrain_of(&doc)?,
    };
    let mut graph = doc.graph.clone();
    args.preferences.apply(&mut graph)?;
    let name = file_name(&args.mission.graph);
    write_report(
        &args.out,
        &name,
        &terrain,
        &graph,
        &mission,
        args.eps,
        args.probe.into(),
    )?;
    Ok(ExitCode::SUCCESS)
}

/// The last component of a path, for titles.
pub fn file_name(path: &std::path::Path) -> String {
    path.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

/// The terrain a graph was built on, or an error asking for `--dem`.
pub fn terrain_of(doc: &agvplan::io::json::GraphDocument) -> anyhow::Result<Terrain> {
    match agvplan::terrain::terrain_of(doc)? {
        Some(t) => Ok(t),
        None => {
            bail!("the graph does not say which DEM it was built on: give --dem (and --window)")
        }
    }
}

/// Computes the mission's exact front and writes the HTML report of it.
pub fn write_report(
    out: &std::path::Path,
    name: &str,
    terrain: &Terrain,
    graph: &agvplan::graph::Graph,
    mission: &agvplan::mission::Mission,
    eps: f64,
    probe: agvplan::planning::Probe,
) -> anyhow::Result<()> {
    let front = pareto_front(graph, mission)?;
    let marked = MarkedFront::new(graph, mission, front, eps, probe)?;
    let title = format!("agvplan mission report: {name}");
    let html = agvplan::plot::report::report_html(&title, terrain, graph, mission, &marked)?;
    write_bytes(out, html.as_bytes())?;
    eprintln!(
        "wrote {}: {}",
        out.display(),
        marked.summary().lines().next().unwrap_or("")
    );
    Ok(())
}
