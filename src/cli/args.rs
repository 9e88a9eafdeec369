//! Argument groups shared by several commands, and their conversion to library settings.
//! Defaults come from the library's own.

use agvplan::io::json::GraphDocument;
use agvplan::io::{read_graph_document, GraphFormat};
use agvplan::learn::costs::CostKind;
use agvplan::learn::onnx::OnnxOutput;
use agvplan::learn::source::PreferenceSource;
use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::cuts::CutFamilies;
use agvplan::planning::model::formulation::Connectivity;
use agvplan::planning::settings::{DEFAULT_EPS, DEFAULT_LAMBDA};
use agvplan::planning::{ConnectivityChoice, Engine, LpBound, Objective, Probe, SolveSettings};
use agvplan::sim::Weather;
use anyhow::bail;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// A graph file and a mission on it.
#[derive(Args)]
pub struct MissionArgs {
    /// Graph file (.json, .tsp, .tsv/.txt edge list, .geojson Nav2 route graph; `-`: standard
    /// input, with --format).
    #[arg(long)]
    pub graph: PathBuf,
    /// Override the format implied by the extension: json, tsplib, edgelist, nav2.
    #[arg(long)]
    pub format: Option<String>,
    /// Start node label.
    #[arg(long)]
    pub start: String,
    /// End node label (equal to --start for a closed walk).
    #[arg(long)]
    pub end: String,
    /// Mandatory node labels, comma-separated, or `all`.
    #[arg(long, default_value = "")]
    pub mandatory: String,
    /// At most this many passes through any node.
    #[arg(long)]
    pub max_passes: Option<u32>,
    /// How the full MILP keeps the walk connected.
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Auto)]
    pub connectivity: ConnectivityArg,
}

impl MissionArgs {
    /// Reads the graph and resolves the mission's labels on it.
    pub fn load(&self) -> anyhow::Result<(agvplan::graph::Graph, Mission)> {
        let (doc, mission) = self.load_document()?;
        Ok((doc.graph, mission))
    }

    /// Reads the graph with its metadata (geographic reference) and resolves the mission.
    pub fn load_document(&self) -> anyhow::Result<(GraphDocument, Mission)> {
        let doc = read_graph_document(&self.graph, graph_format(self.format.as_deref())?)?;
        if let Some(fixed) = doc.metadata.get("fixed_edges") {
            eprintln!(
                "note: {}: its FIXED_EDGES_SECTION {fixed} is not part of the mission and is ignored (a mission is --start, --end and --mandatory; a tour with one fixed edge (a, b) is the walk from a to b through every other node)",
                self.graph.display()
            );
        }
        let mission = Mission::from_labels(
            &doc.graph,
            &self.start,
            &self.end,
            &MandatorySpec::parse(&self.mandatory),
        )?;
        Ok((doc, mission))
    }
}

/// The graph format named by `--format`, if any.
pub fn graph_format(name: Option<&str>) -> anyhow::Result<Option<GraphFormat>> {
    match name {
        None => Ok(None),
        Some(name) => match GraphFormat::from_name(name) {
            Some(f) => Ok(Some(f)),
            None => bail!("unknown --format '{name}' (json, tsplib, edgelist, nav2)"),
        },
    }
}

/// `--connectivity`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ConnectivityArg {
    /// Multi-commodity flow up to 12 mandatory nodes, cut rounds above.
    Auto,
    /// Multi-commodity flow.
    Mcf,
    /// Cut constraints added in rounds.
    Cuts,
    /// Cut rounds that start from the cuts the LP relaxation violates (max-flow separation).
    CutsLp,
}

impl From<ConnectivityArg> for ConnectivityChoice {
    fn from(arg: ConnectivityArg) -> Self {
        match arg {
            ConnectivityArg::Auto => ConnectivityChoice::Auto,
            ConnectivityArg::Mcf => ConnectivityChoice::Fixed(Connectivity::MultiCommodity),
            ConnectivityArg::Cuts => ConnectivityChoice::Fixed(Connectivity::CutRounds),
            ConnectivityArg::CutsLp => ConnectivityChoice::Fixed(Connectivity::LpCutRounds),
        }
    }
}

/// `--objective`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ObjectiveArg {
    /// Shortest distance (the paper's PCO).
    Distance,
    /// Shortest distance, then least preference within (1 + eps) of it.
    Lex,
    /// The paper's PCMCO: distance under the probe walk's preference, then preference.
    Probe,
    /// Least distance + lambda * preference.
    Weighted,
}

/// `--engine`.
#[derive(Clone, Copy, ValueEnum)]
pub enum EngineArg {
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

impl From<EngineArg> for Engine {
    fn from(arg: EngineArg) -> Self {
        match arg {
            EngineArg::Auto => Engine::Auto,
            EngineArg::Full => Engine::Full,
            EngineArg::Reduced => Engine::Reduced,
            EngineArg::Dp => Engine::Dp,
            EngineArg::ScalarDp => Engine::ScalarDp,
        }
    }
}

/// `--lp-bound`.
#[derive(Clone, Copy, ValueEnum)]
pub enum LpBoundArg {
    /// Beside the search at the lowest priority; taken if done when the search proves its result.
    Auto,
    /// After the search, on the final model.
    Always,
    /// Not at all.
    Never,
}

impl From<LpBoundArg> for LpBound {
    fn from(arg: LpBoundArg) -> Self {
        match arg {
            LpBoundArg::Auto => LpBound::Auto,
            LpBoundArg::Always => LpBound::Always,
            LpBoundArg::Never => LpBound::Never,
        }
    }
}

/// `--probe`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ProbeArg {
    /// Repeatedly the unvisited mandatory node cheapest by preference.
    Greedy,
    /// The shortest walk's visiting order, each leg by least preference (never worse by
    /// preference than PCO).
    Ordered,
    /// The least-preference walk.
    Exact,
}

impl From<ProbeArg> for Probe {
    fn from(arg: ProbeArg) -> Self {
        match arg {
            ProbeArg::Greedy => Probe::Greedy,
            ProbeArg::Ordered => Probe::Ordered,
            ProbeArg::Exact => Probe::Exact,
        }
    }
}

/// How to plan, shared by `solve` and `replan`.
#[derive(Args)]
pub struct PlanArgs {
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Distance)]
    pub objective: ObjectiveArg,
    /// lex: allowed relative excess over the shortest distance.
    #[arg(long, default_value_t = DEFAULT_EPS)]
    pub eps: f64,
    /// weighted: weight of preference against distance.
    #[arg(long, default_value_t = DEFAULT_LAMBDA)]
    pub lambda: f64,
    /// probe: how the probe walk's preference cap P0 is found.
    #[arg(long, value_enum, default_value_t = ProbeArg::Greedy)]
    pub probe: ProbeArg,
    #[arg(long, value_enum, default_value_t = EngineArg::Auto)]
    pub engine: EngineArg,
    /// Wall-clock budget in seconds for all stages.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// HiGHS threads.
    #[arg(long)]
    pub threads: Option<u32>,
    /// When to solve the LP relaxation bound (clarabel): auto (beside the search; taken if
    /// done by the time the search proves its result, awaited when it ends unproven), always
    /// (after the search, every cut included) or never.
    #[arg(long, value_enum, default_value_t = LpBoundArg::Auto)]
    pub lp_bound: LpBoundArg,
    /// Same as --lp-bound never.
    #[arg(long, conflicts_with = "lp_bound")]
    pub no_lp_bound: bool,
    /// Cut families of the reduced engine's branch and cut, comma-separated: subtours (always
    /// separated), fast-blossoms, exact-blossoms, block-combs, tightening, local-cuts; default
    /// or all (both every family).
    #[arg(long, default_value = "default", value_parser = parse_cuts)]
    pub cuts: CutFamilies,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
}

impl PlanArgs {
    /// The solve settings these arguments ask for.
    pub fn settings(&self, max_passes: Option<u32>, conn: ConnectivityArg) -> SolveSettings {
        let objective = match self.objective {
            ObjectiveArg::Distance => Objective::Distance,
            ObjectiveArg::Lex => Objective::Lex { eps: self.eps },
            ObjectiveArg::Probe => Objective::Probe,
            ObjectiveArg::Weighted => Objective::Weighted {
                lambda: self.lambda,
            },
        };
        SolveSettings::default()
            .objective(objective)
            .engine(self.engine.into())
            .max_passes(max_passes)
            .time_limit(self.time_limit)
            .threads(self.threads)
            .lp_bound(if self.no_lp_bound {
                LpBound::Never
            } else {
                self.lp_bound.into()
            })
            .connectivity(conn.into())
            .probe(self.probe.into())
            .cuts(self.cuts)
            .memory_limit(agvplan::memory::limit())
    }
}

/// `--cuts`, read by [`CutFamilies::parse`].
fn parse_cuts(text: &str) -> Result<CutFamilies, String> {
    CutFamilies::parse(text).map_err(|e| e.to_string())
}

/// `--cost`.
#[derive(Clone, Copy, ValueEnum)]
pub enum CostArg {
    /// 1 - p: expected interventions.
    Expected,
    /// 1 if p < 0.5: the rounded prediction.
    Binary,
    /// -ln p: maximise the probability of no intervention.
    Neglog,
}

impl From<CostArg> for CostKind {
    fn from(arg: CostArg) -> Self {
        match arg {
            CostArg::Expected => CostKind::Expected,
            CostArg::Binary => CostKind::Binary,
            CostArg::Neglog => CostKind::Neglog,
        }
    }
}

/// Where edge preferences come from.
#[derive(Args)]
pub struct PreferenceArgs {
    /// Fill edge preferences from this model's predictions (needs --weather): an agvplan model
    /// file, or an ONNX model (`.onnx`; input [N, 5] or [N, 10] features in the documented
    /// order; output a probability [N] / [N, 1] or class probabilities [N, 2]).
    #[arg(long, conflicts_with_all = ["oracle", "preferences"])]
    pub model: Option<PathBuf>,
    /// Read per-edge probabilities (`p_feasible`) or costs (`preference`) from this CSV, by
    /// edge index or endpoints (see `agvplan features`).
    #[arg(long, conflicts_with = "oracle")]
    pub preferences: Option<PathBuf>,
    /// Fill edge preferences from the simulator's true failure probabilities (needs --weather).
    #[arg(long)]
    pub oracle: bool,
    /// Weather RAIN,FOG,WIND (integers 0..10) for --model or --oracle.
    #[arg(long)]
    pub weather: Option<String>,
    /// How predictions become preferences.
    #[arg(long, value_enum, default_value_t = CostArg::Expected)]
    pub cost: CostArg,
    /// How an ONNX model's output reads.
    #[arg(long, value_enum, default_value_t = ModelOutputArg::Auto)]
    pub model_output: ModelOutputArg,
}

/// `--model-output`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ModelOutputArg {
    /// [N, 2]: class probabilities; [N] or [N, 1]: a probability.
    Auto,
    /// [N] or [N, 1]: the probability of feasible.
    Probability,
    /// [N] or [N, 1]: the logit of feasible.
    Logit,
    /// [N, 2]: class probabilities, column 1 = feasible.
    Classes,
}

impl From<ModelOutputArg> for OnnxOutput {
    fn from(arg: ModelOutputArg) -> Self {
        match arg {
            ModelOutputArg::Auto => OnnxOutput::Auto,
            ModelOutputArg::Probability => OnnxOutput::Probability,
            ModelOutputArg::Logit => OnnxOutput::Logit,
            ModelOutputArg::Classes => OnnxOutput::Classes,
        }
    }
}

impl PreferenceArgs {
    /// Sets the graph's preferences from a model or the oracle, if asked.
    pub fn apply(&self, graph: &mut agvplan::graph::Graph) -> anyhow::Result<()> {
        if let Some(path) = &self.preferences {
            if self.weather.is_some() {
                bail!("--weather is used with --model or --oracle, not --preferences");
            }
            let source = PreferenceSource::File { path: path.clone() };
            source.apply(graph, self.cost.into())?;
            return Ok(());
        }
        let source = match (&self.model, self.oracle, &self.weather) {
            (None, false, None) => PreferenceSource::Graph,
            (None, false, Some(_)) => bail!("--weather is used with --model or --oracle"),
            (_, _, None) => bail!("--model and --oracle need --weather RAIN,FOG,WIND"),
            (Some(path), _, Some(w)) => PreferenceSource::Model {
                path: path.clone(),
                reading: self.model_output.into(),
                weather: Weather::parse(w)?,
            },
            (None, true, Some(w)) => PreferenceSource::Oracle {
                weather: Weather::parse(w)?,
            },
        };
        source.apply(graph, self.cost.into())?;
        Ok(())
    }
}

/// Where a planned walk is written besides the report.
#[derive(Args)]
pub struct WalkOutputs {
    /// The walk as GeoJSON (longitude/latitude): its line with distance, preference and each
    /// step's risk, the start, end and mandatory points, and the graph's edges.
    #[arg(long)]
    pub geojson: Option<PathBuf>,
    /// The walk as the Nav2 route-graph node and edge ids it follows (JSON), for a ROS 2
    /// vehicle; the ids are those of --nav2-graph (or of the Nav2 file the graph came from).
    #[arg(long)]
    pub nav2_route: Option<PathBuf>,
    /// The graph as a Nav2 route-graph file (GeoJSON), with the ids --nav2-route uses.
    #[arg(long)]
    pub nav2_graph: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

impl WalkOutputs {
    /// Fails early if an output exists (without --force).
    pub fn check(&self) -> anyhow::Result<()> {
        for p in [&self.geojson, &self.nav2_route, &self.nav2_graph]
            .into_iter()
            .flatten()
        {
            agvplan::io::files::check_writable(p, self.force)?;
        }
        Ok(())
    }

    /// Writes the outputs asked for.
    pub fn write(
        &self,
        doc: &GraphDocument,
        graph: &agvplan::graph::Graph,
        mission: &Mission,
        report: &agvplan::planning::SolveReport,
    ) -> anyhow::Result<()> {
        use agvplan::io::files::write_bytes;
        let wants = self.geojson.is_some() || self.nav2_route.is_some();
        let Some(plan) = &report.plan else {
            if wants {
                eprintln!("no walk to write: the report has no plan");
            }
            return Ok(());
        };
        let status = serde_json::to_value(report.status)?;
        if let Some(p) = &self.geojson {
            let text = agvplan::plot::geojson::plan_geojson(
                doc,
                graph,
                mission,
                plan,
                status.as_str().unwrap_or(""),
            )?;
            write_bytes(p, text.as_bytes())?;
        }
        if let Some(p) = &self.nav2_route {
            let route = agvplan::io::nav2::route(graph, &plan.walk)?;
            write_bytes(p, (serde_json::to_string_pretty(&route)? + "\n").as_bytes())?;
        }
        if let Some(p) = &self.nav2_graph {
            write_bytes(p, agvplan::io::nav2::write(doc, graph).as_bytes())?;
        }
        Ok(())
    }
}
