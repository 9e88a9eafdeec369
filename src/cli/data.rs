//! Data and learning commands: `terrain`, `simulate`, `train`, `evaluate`.

use super::decisions::{DecisionFitArgs, DecisionSource, LossArg};
use super::progress::Bar;
use agvplan::io::files::{check_writable, write_bytes};
use agvplan::io::read_graph;
use agvplan::learn::data::FeatureSet;
use agvplan::learn::decision_fit::DecisionLoss;
use agvplan::learn::forest::ForestParams;
use agvplan::learn::logistic::LogisticParams;
use agvplan::learn::metrics::Scores;
use agvplan::learn::mlp::MlpParams;
use agvplan::learn::model_file::AnyModel;
use agvplan::learn::train::{train as fit, LearnerKind};
use agvplan::sim::dataset::{
    intervention_calibration, read_csv, simulate as run_missions, write_csv, DatasetParams,
    FeasibilitySummary, DEFAULT_CALIBRATION_MISSIONS,
};
use agvplan::sim::FailureModel;
use agvplan::terrain::waypoints::WaypointParams;
use agvplan::terrain::TerrainSource;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// `agvplan terrain`.
#[derive(Args)]
pub struct TerrainArgs {
    /// DEM file: .npz, GeoTIFF (.tif/.tiff) or ESRI ASCII grid (.asc); default
    /// instances/dem/jacksboro_fault_dem.npz.
    #[arg(long, conflicts_with = "procedural")]
    dem: Option<PathBuf>,
    /// Use a seeded procedural terrain of SIZE x SIZE cells (30 m) instead of a DEM.
    #[arg(long)]
    procedural: Option<usize>,
    /// DEM window ROW0,COL0,ROWS,COLS; default for the shipped DEM: 120,140,100,120; `full` for all.
    #[arg(long)]
    window: Option<String>,
    #[arg(long, default_value_t = WaypointParams::default().waypoints)]
    waypoints: usize,
    /// Steepest passable edge, degrees.
    #[arg(long, default_value_t = WaypointParams::default().max_slope)]
    max_slope: f64,
    #[arg(long, default_value_t = WaypointParams::default().seed)]
    seed: u64,
    /// Loose-ground model parameters (JSON; missing ones keep their defaults), e.g.
    /// `{"hidden_share": 1}` for loose ground that nothing observable announces.
    #[arg(long)]
    loose_ground: Option<PathBuf>,
    /// Graph JSON to write (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Map to write (.png or .svg).
    #[arg(long)]
    map: Option<PathBuf>,
    /// The graph as GeoJSON (edges and waypoints in longitude/latitude).
    #[arg(long)]
    geojson: Option<PathBuf>,
    /// The graph as a ROS 2 Nav2 route-graph file (GeoJSON in the graph's metres).
    #[arg(long)]
    nav2: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// Builds a waypoint graph and writes it (and its map).
pub fn terrain(args: TerrainArgs) -> anyhow::Result<ExitCode> {
    check_writable(&args.out, args.force)?;
    for p in [&args.map, &args.geojson, &args.nav2].into_iter().flatten() {
        check_writable(p, args.force)?;
    }
    let source = match args.procedural {
        Some(size) => TerrainSource::Procedural { size },
        None => TerrainSource::dem(args.dem.clone(), args.window.as_deref())?,
    };
    let params = WaypointParams {
        waypoints: args.waypoints,
        max_slope: args.max_slope,
        seed: args.seed,
        loose_ground: match &args.loose_ground {
            Some(p) => agvplan::terrain::fields::LooseGround::load(p)?,
            None => Default::default(),
        },
        ..Default::default()
    };
    let (terrain, doc) = agvplan::terrain::build(&source, &params)?;
    write_bytes(&args.out, agvplan::io::json::write(&doc).as_bytes())?;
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
    super::maps::graph_outputs(&doc, args.geojson.as_deref(), args.nav2.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// `agvplan features`.
#[derive(Args)]
pub struct FeaturesArgs {
    /// Terrain graph JSON.
    #[arg(long)]
    graph: PathBuf,
    /// Weather RAIN,FOG,WIND (integers 0..10).
    #[arg(long)]
    weather: String,
    /// CSV to write (`-`: standard output): edge, u, v and every feature column.
    #[arg(long)]
    out: PathBuf,
    /// Overwrite --out if it exists.
    #[arg(long)]
    force: bool,
}

/// Writes every edge's features under a weather, for an outside learner to predict.
pub fn features(args: FeaturesArgs) -> anyhow::Result<ExitCode> {
    check_writable(&args.out, args.force)?;
    let graph = read_graph(&args.graph, None)?;
    let weather = agvplan::sim::Weather::parse(&args.weather)?;
    let text = agvplan::learn::exchange::features_csv(&graph, weather)?;
    write_bytes(&args.out, text.as_bytes())?;
    eprintln!("wrote {}: {} edges", args.out.display(), graph.edge_count());
    Ok(ExitCode::SUCCESS)
}

/// `agvplan simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// Terrain graph JSON (from `agvplan terrain`).
    #[arg(long)]
    graph: PathBuf,
    #[arg(long, default_value_t = DatasetParams::default().missions)]
    missions: usize,
    #[arg(long, default_value_t = DatasetParams::default().seed)]
    seed: u64,
    /// Dataset CSV to write (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Random missions per weather class for the intervention calibration summary.
    #[arg(long, default_value_t = DEFAULT_CALIBRATION_MISSIONS)]
    calibration: usize,
    /// Simulate on the world's eight training maps instead (the new-map protocol's data: other
    /// windows of the shipped DEM and procedural terrains, with --graph's loose-ground model),
    /// the missions spread evenly over them.
    #[arg(long)]
    training_maps: bool,
    /// Overwrite --out if it exists.
    #[arg(long)]
    force: bool,
}

/// Simulates missions and writes the dataset; prints the feasible rates and the calibration.
pub fn simulate(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    check_writable(&args.out, args.force)?;
    let doc = agvplan::io::read_graph_document(&args.graph, None)?;
    let graph = &doc.graph;
    let teacher = FailureModel::default();
    let params = DatasetParams {
        missions: args.missions,
        seed: args.seed,
        ..DatasetParams::default()
    };
    let started = std::time::Instant::now();
    let rows = if args.training_maps {
        use agvplan::experiments::world;
        let maps = world::training_maps(world::loose_ground_of(&doc)?);
        eprintln!("simulating on {} training maps", maps.len());
        world::simulate_maps(&world::build_all(&maps)?, &teacher, &params)?
    } else {
        run_missions(graph, &teacher, &params)?
    };
    write_csv(&args.out, &rows)?;
    let summary = FeasibilitySummary::of(&rows);
    eprintln!(
        "wrote {}: {} rows from {} missions in {:.2} s; feasible rate {:.4}",
        args.out.display(),
        summary.rows,
        args.missions,
        started.elapsed().as_secs_f64(),
        summary.feasible_rate
    );
    for (class, count, rate) in &summary.by_class {
        eprintln!(
            "  {:<9} rows {count:>6}, feasible rate {rate:.4}",
            class.name()
        );
    }
    if args.calibration > 0 {
        eprintln!("interventions of distance-optimal walks ({} random missions per class, 1-10 mandatory nodes):", args.calibration);
        for c in intervention_calibration(graph, &teacher, args.calibration, 10, args.seed)? {
            eprintln!(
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

/// `--model` of `train`.
#[derive(Clone, Copy, ValueEnum)]
pub enum LearnerArg {
    /// The paper's network (4 fully connected layers).
    Mlp,
    /// Logistic regression (linfa), the baseline.
    Logistic,
    /// A random forest (scikit-learn's RandomForestClassifier, grown here).
    Forest,
}

/// `--features` of `train`.
#[derive(Clone, Copy, ValueEnum)]
pub enum FeaturesArg {
    /// rain, fog, wind, max slope, distance.
    Paper,
    /// The paper's five, then wetness, vegetation, exposure, roughness and stream.
    Extended,
}

/// `agvplan train`.
#[derive(Args)]
pub struct TrainArgs {
    #[arg(long, value_enum)]
    model: LearnerArg,
    /// Dataset CSV (from `agvplan simulate` or another simulator with the same columns; `-`:
    /// standard input).
    #[arg(long)]
    data: PathBuf,
    /// Model file to write (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Metrics JSON to write.
    #[arg(long)]
    metrics: Option<PathBuf>,
    /// Seed of the split and of the network's initialisation and shuffling.
    #[arg(long, default_value_t = MlpParams::default().seed)]
    seed: u64,
    /// MLP hidden layer widths.
    #[arg(long, value_delimiter = ',', default_values_t = MlpParams::default().hidden)]
    hidden: Vec<usize>,
    #[arg(long, default_value_t = MlpParams::default().learning_rate)]
    learning_rate: f64,
    #[arg(long, default_value_t = MlpParams::default().momentum)]
    momentum: f64,
    #[arg(long, default_value_t = MlpParams::default().batch_size)]
    batch_size: usize,
    #[arg(long, default_value_t = MlpParams::default().max_epochs)]
    max_epochs: usize,
    #[arg(long, default_value_t = MlpParams::default().patience)]
    patience: usize,
    /// The features the learner reads: the paper's five, or those and the measurable hidden
    /// attributes.
    #[arg(long, value_enum, default_value_t = FeaturesArg::Paper)]
    features: FeaturesArg,
    /// Logistic regression: L2 weight.
    #[arg(long, default_value_t = LogisticParams::default().alpha)]
    alpha: f64,
    /// Forest: trees.
    #[arg(long, default_value_t = ForestParams::default().trees)]
    trees: usize,
    /// Forest: fewest training rows in a leaf.
    #[arg(long, default_value_t = ForestParams::default().min_samples_leaf)]
    min_samples_leaf: usize,
    /// Forest: features tried at a split (default: the square root of their count).
    #[arg(long)]
    max_features: Option<usize>,
    /// Write the split: a CSV of each dataset row's index and its split (train, validation,
    /// test), so another learner can be fitted and scored on the same rows.
    #[arg(long)]
    split_out: Option<PathBuf>,
    /// The loss: binary cross-entropy, or (logistic regression) SPO+ or PFYL through the
    /// budget decision, starting from the BCE fit.
    #[arg(long, value_enum, default_value_t = LossArg::Bce)]
    loss: LossArg,
    #[command(flatten)]
    decision_source: DecisionSource,
    #[command(flatten)]
    decision_fit: DecisionFitArgs,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// The command that stamps the model and metrics files.
const TRAIN: &str = "agvplan train";

/// Trains a learner, writes the model (and metrics) and prints its scores.
pub fn train(args: TrainArgs) -> anyhow::Result<ExitCode> {
    check_writable(&args.out, args.force)?;
    if let Some(m) = &args.metrics {
        check_writable(m, args.force)?;
    }
    let rows = read_csv(&args.data)?;
    if rows.is_empty() {
        anyhow::bail!("{}: the dataset has no rows", args.data.display());
    }
    let kind = match args.model {
        LearnerArg::Mlp => LearnerKind::Mlp,
        LearnerArg::Logistic => LearnerKind::Logistic,
        LearnerArg::Forest => LearnerKind::Forest,
    };
    let forest = ForestParams {
        trees: args.trees,
        min_samples_leaf: args.min_samples_leaf,
        max_features: args.max_features,
        seed: args.seed,
        ..ForestParams::default()
    };
    let mlp = MlpParams {
        hidden: args.hidden.clone(),
        learning_rate: args.learning_rate,
        momentum: args.momentum,
        batch_size: args.batch_size,
        max_epochs: args.max_epochs,
        patience: args.patience,
        seed: args.seed,
    };
    let logistic = LogisticParams {
        alpha: args.alpha,
        ..Default::default()
    };
    let by_decision = args.loss != LossArg::Bce;
    let bar = Bar::new(
        !args.quiet && (kind == LearnerKind::Mlp || by_decision),
        "{bar:40} epoch {pos}/{len} {msg}",
    );
    bar.start_with(if by_decision {
        args.decision_fit.decision_epochs
    } else {
        args.max_epochs
    });
    let mut progress = |epoch: usize, tl: f64, vl: f64| {
        bar.set(epoch, format!("train loss {tl:.4} validation loss {vl:.4}"));
    };
    let set = match args.features {
        FeaturesArg::Paper => FeatureSet::Paper,
        FeaturesArg::Extended => FeatureSet::Extended,
    };
    let params = agvplan::learn::train::LearnerParams {
        mlp,
        logistic,
        forest,
    };
    let (file, metrics) = match args.loss {
        LossArg::Bce => fit(&rows, kind, set, args.seed, &params, &mut progress)?,
        loss => {
            if !matches!(kind, LearnerKind::Logistic | LearnerKind::Mlp) {
                anyhow::bail!("--loss spo+ and pfyl train --model logistic or mlp (not the forest: it has no gradient)");
            }
            let loss = match loss {
                LossArg::SpoPlus => DecisionLoss::SpoPlus,
                _ => DecisionLoss::Pfyl,
            };
            let decisions = args.decision_source.load()?;
            let fit_params = args.decision_fit.params(loss, args.seed);
            agvplan::learn::train_decision::train_decision_focused(
                &rows,
                kind,
                set,
                args.seed,
                &params,
                &decisions,
                &fit_params,
                &mut progress,
            )?
        }
    };
    bar.finish();
    write_bytes(
        &args.out,
        agvplan::provenance::json_stamped(TRAIN, &file.to_json()).as_bytes(),
    )?;
    if let Some(p) = &args.split_out {
        let parts =
            agvplan::sim::dataset::split_by_mission(&rows, agvplan::learn::train::SPLIT, args.seed);
        let mut text = String::from("row,split\n");
        let mut tagged: Vec<(usize, &str)> = Vec::new();
        for (rows, name) in parts.iter().zip(["train", "validation", "test"]) {
            tagged.extend(rows.iter().map(|&r| (r, name)));
        }
        tagged.sort_unstable();
        for (r, name) in tagged {
            text.push_str(&format!("{r},{name}\n"));
        }
        write_bytes(p, text.as_bytes())?;
    }
    if let Some(m) = &args.metrics {
        write_bytes(
            m,
            (agvplan::provenance::json_stamped(TRAIN, &serde_json::to_string_pretty(&metrics)?)
                + "\n")
                .as_bytes(),
        )?;
    }
    eprintln!(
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
    for (name, s) in [
        ("train", &metrics.train),
        ("validation", &metrics.validation),
        ("test", &metrics.test),
    ] {
        eprintln!("{}", scores_line(name, s));
    }
    Ok(ExitCode::SUCCESS)
}

fn scores_line(name: &str, s: &Scores) -> String {
    format!(
        "  {name:<10} rows {:>6}  accuracy {:.4}  majority {:.4}  log loss {:.4}  Brier {:.4}  AUC {:.4}",
        s.rows, s.accuracy, s.majority_rate, s.log_loss, s.brier, s.auc
    )
}

/// `agvplan evaluate`.
#[derive(Args)]
pub struct EvaluateArgs {
    /// Model file (agvplan JSON, or ONNX by the `.onnx` extension).
    #[arg(long)]
    model: PathBuf,
    /// Dataset CSV (`-`: standard input).
    #[arg(long)]
    data: PathBuf,
    /// How an ONNX model's output reads.
    #[arg(long, value_enum, default_value_t = super::args::ModelOutputArg::Auto)]
    model_output: super::args::ModelOutputArg,
}

/// Scores a model on every row of a dataset; prints the scores as JSON.
pub fn evaluate(args: EvaluateArgs) -> anyhow::Result<ExitCode> {
    let model = AnyModel::load(&args.model, args.model_output.into())?;
    let rows = read_csv(&args.data)?;
    let scores = agvplan::learn::metrics::evaluate(&model, model.feature_set(), &rows)?;
    println!("{}", serde_json::to_string_pretty(&scores)?);
    Ok(ExitCode::SUCCESS)
}
