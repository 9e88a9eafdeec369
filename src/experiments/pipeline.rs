//! The experiment pipeline end to end, as `agvplan experiment` and `agvplan merge` run it:
//! load the graph, instances and learners, run every method (one shard or all), write the runs,
//! the tables, the solve times and the pictures.

use super::benchmark::Benchmark;
use super::bootstrap::Bootstrap;
use super::ceilings::Ceilings;
use super::runs::{self, Learners, RunRow, Shard};
use super::{figures, tables, tradeoff};
use crate::error::{Error, Result};
use crate::io::files::{check_writable, write_bytes, write_new};
use crate::learn::metrics::ReliabilityBin;
use crate::learn::model_file::AnyModel;
use crate::sim::FailureModel;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What [`run_experiment`] reads and where it writes. Defaults: the shipped files.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentConfig {
    /// The terrain graph. Default `instances/jacksboro.json`.
    pub graph: PathBuf,
    /// The benchmark instances. Default `instances/benchmarks/instances.json`.
    pub instances: PathBuf,
    /// The learners by name and model file, in table order; the first is the paper's network.
    /// Default: `NN` and `LR` on the paper's features (`results/model-mlp.json`,
    /// `results/model-logistic.json`), then `NN-ext` and `LR-ext` on the extended features
    /// (`results/model-mlp-extended.json`, `results/model-logistic-extended.json`).
    pub learners: Vec<(String, PathBuf)>,
    /// The learners' metrics, for the calibration picture (skipped when either is absent).
    /// Defaults `results/metrics-mlp.json` and `results/metrics-logistic.json`.
    pub metrics: [PathBuf; 2],
    /// Where the outputs go. Default `results`.
    pub out_dir: PathBuf,
    /// Run only this shard (its runs go to `runs-shard-I-of-N.csv`, no tables). Default all.
    pub shard: Option<Shard>,
    /// Overwrite existing outputs. Default false.
    pub force: bool,
    /// Add the world's information ceilings to the runs and trade-off curves (when the graph
    /// is a waypoint graph that names its loose-ground model). Default true.
    pub ceilings: bool,
    /// The intervals of the trade-off tables ([`super::bootstrap`]). Default 2,000 resamples,
    /// seed 0.
    pub bootstrap: Bootstrap,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            graph: "instances/jacksboro.json".into(),
            instances: "instances/benchmarks/instances.json".into(),
            // The same-map protocol's learners (the shipped models in results/).
            learners: super::learners::LEARNERS
                .iter()
                .map(|(name, stem)| {
                    (
                        name.to_string(),
                        format!("results/model-{stem}.json").into(),
                    )
                })
                .collect(),
            metrics: [
                "results/metrics-mlp.json".into(),
                "results/metrics-logistic.json".into(),
            ],
            out_dir: "results".into(),
            shard: None,
            force: false,
            ceilings: true,
            bootstrap: Bootstrap::default(),
        }
    }
}

/// What an experiment run did.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentOutcome {
    /// Runs made (instances times methods).
    pub runs: usize,
    /// Instances of the shard.
    pub instances: usize,
    /// Wall-clock seconds of the runs.
    pub seconds: f64,
    /// The runs file.
    pub runs_file: PathBuf,
    /// Every other file written, in order.
    pub written: Vec<PathBuf>,
}

/// Progress of a long pipeline, for a progress bar.
pub trait Progress: Sync {
    /// The work is `total` steps.
    fn start(&self, total: usize);
    /// One step is done.
    fn advance(&self);
}

/// A [`Progress`] that shows nothing.
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: usize) {}
    fn advance(&self) {}
}

/// Runs the experiment; see the module documentation.
pub fn run_experiment(
    config: &ExperimentConfig,
    progress: &dyn Progress,
) -> Result<ExperimentOutcome> {
    let doc = crate::io::read_graph_document(&config.graph, None)?;
    let loose_ground = super::world::loose_ground_of(&doc).ok();
    let graph = doc.graph;
    let bench = Benchmark::load(&config.instances)?;
    if config.learners.is_empty() {
        return Err(Error::setting("learners", "name at least one learner"));
    }
    for (name, _) in &config.learners {
        check_learner_name(name)?;
    }
    let files = config
        .learners
        .iter()
        .map(|(_, p)| AnyModel::load(p, Default::default()))
        .collect::<Result<Vec<_>>>()?;
    // The runs and trade-off curves add the world's information ceilings (as learners:
    // planning on the Bayes predictor of each feature set), where the graph says which world
    // it is (a waypoint graph of `agvplan terrain`).
    let ceilings = match (config.ceilings, loose_ground) {
        (true, Some(loose)) => Some(Ceilings::of_world(FailureModel::default(), loose)?),
        _ => None,
    };
    let mut learners = Learners::of_models(&config.learners, &files, FailureModel::default());
    let models = learners.list.len();
    if let Some(c) = &ceilings {
        learners.list.extend(c.learners());
    }
    let shard = config.shard.unwrap_or(Shard::ALL);
    let dir = &config.out_dir;
    let (runs_file, times_file) = match config.shard {
        Some(s) => (
            dir.join(format!("runs-shard-{}.csv", s.tag())),
            dir.join(format!("times-shard-{}.csv", s.tag())),
        ),
        None => (
            dir.join("experiment-runs.csv"),
            dir.join("experiment-times.csv"),
        ),
    };
    check_writable(&runs_file, config.force)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::Write {
        path: dir.clone(),
        source: e,
    })?;
    let instances = shard.size_of(bench.instances.len());
    progress.start(instances);
    let started = Instant::now();
    let (rows, times) = runs::run(&graph, &bench, &learners, shard, &|| progress.advance())?;
    let curves = tradeoff::run(&graph, &bench, &learners, shard)?;
    let seconds = started.elapsed().as_secs_f64();
    let curves_file = tradeoff_file_of(&runs_file);
    runs::write_rows(&runs_file, &rows)?;
    runs::write_rows(&times_file, &times)?;
    runs::write_rows(&curves_file, &curves)?;
    let mut outcome = ExperimentOutcome {
        runs: rows.len(),
        instances,
        seconds,
        runs_file,
        written: vec![times_file, curves_file],
    };
    if config.shard.is_some() {
        return Ok(outcome);
    }
    outcome.written.extend(write_tables(
        dir,
        &rows,
        &curves,
        &config.bootstrap,
        config.force,
    )?);
    let times_md = dir.join("solve-times.md");
    let times_text =
        crate::provenance::markdown_stamp(EXPERIMENT) + &tables::solve_times_md(&rows, &times);
    write_bytes(&times_md, times_text.as_bytes())?;
    outcome.written.push(times_md);
    // Pictures: the first instance of each weather class (the models' fronts and walks, not
    // the ceilings'), and the learners' calibration.
    learners.list.truncate(models);
    let terrain = crate::terrain::default_terrain()?;
    for group in ["fine", "moderate", "difficult"] {
        if let Some(inst) = bench.instances.iter().find(|i| i.group == group) {
            outcome
                .written
                .extend(figures::pareto_fronts(dir, &graph, inst, &learners)?);
            outcome
                .written
                .extend(figures::walk_map(dir, &terrain, &graph, inst, &learners)?);
        }
    }
    let [nn_metrics, lr_metrics] = &config.metrics;
    if nn_metrics.exists() && lr_metrics.exists() {
        outcome.written.extend(figures::calibration(
            dir,
            &reliability_bins(nn_metrics)?,
            &reliability_bins(lr_metrics)?,
        )?);
    }
    Ok(outcome)
}

/// Joins the run files of shards (`runs-shard-*.csv`) into `experiment-runs.csv` in `out_dir`,
/// byte-identical to one unsharded run, and writes the tables. Returns the rows merged and
/// the files written.
pub fn merge_shards(
    shards: &[PathBuf],
    out_dir: &Path,
    bootstrap: &Bootstrap,
    force: bool,
) -> Result<(usize, Vec<PathBuf>)> {
    if shards.is_empty() {
        return Err(Error::setting(
            "shards",
            "name the shard run files to merge",
        ));
    }
    let parts = shards
        .iter()
        .map(|p| runs::read_rows(p))
        .collect::<Result<Vec<_>>>()?;
    let rows = runs::merge(parts)?;
    let curves = tradeoff::merge(
        shards
            .iter()
            .map(|p| tradeoff::read_rows(&tradeoff_file_of(p)))
            .collect::<Result<Vec<_>>>()?,
    );
    let out = out_dir.join("experiment-runs.csv");
    check_writable(&out, force)?;
    runs::write_rows(&out, &rows)?;
    let curves_out = tradeoff_file_of(&out);
    runs::write_rows(&curves_out, &curves)?;
    let mut written = vec![out, curves_out];
    written.extend(write_tables(out_dir, &rows, &curves, bootstrap, force)?);
    Ok((rows.len(), written))
}

/// The trade-off rows' file beside a runs file: `experiment-runs.csv` ->
/// `tradeoff-runs.csv`, `runs-shard-I-of-N.csv` -> `tradeoff-shard-I-of-N.csv`.
pub fn tradeoff_file_of(runs_file: &Path) -> PathBuf {
    let name = runs_file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match name.strip_prefix("experiment-") {
        Some(rest) => format!("tradeoff-{rest}"),
        None => name.replacen("runs-", "tradeoff-", 1),
    };
    runs_file.with_file_name(name)
}

/// The command whose files [`write_tables`] stamps.
pub const EXPERIMENT: &str = crate::provenance::EXPERIMENT;

/// Writes Table 1, Table 2, the PCMCO probe table and the trade-off table (Markdown and CSV) of
/// `rows` and `curves` into `dir` (the trade-off table's intervals by `bootstrap`), and the
/// trade-off pictures; returns the paths.
pub fn write_tables(
    dir: &Path,
    rows: &[RunRow],
    curves: &[tradeoff::TradeoffRow],
    bootstrap: &Bootstrap,
    force: bool,
) -> Result<Vec<PathBuf>> {
    let (t1md, t1csv) = tables::table1(rows, bootstrap);
    let (t2md, t2csv) = tables::table2(rows);
    let (tmd, tcsv) = tradeoff::tables_with(curves, bootstrap, &|class| {
        super::differences::table(curves, class, bootstrap)
    });
    let files = [
        ("table1.md", t1md),
        ("table1.csv", t1csv),
        ("table2.md", t2md),
        ("table2.csv", t2csv),
        ("probes.md", tables::probes_md(rows, bootstrap)),
        ("tradeoff.md", tmd),
        ("tradeoff.csv", tcsv),
    ];
    let mut out = Vec::new();
    for (name, text) in files {
        let p = dir.join(name);
        let text = if name.ends_with(".md") {
            crate::provenance::markdown_stamp(EXPERIMENT) + &text
        } else {
            crate::provenance::csv_stamp(EXPERIMENT) + &text
        };
        write_new(&p, text.as_bytes(), force)?;
        out.push(p);
    }
    out.extend(tradeoff::plots(dir, curves)?);
    Ok(out)
}

/// The test split's reliability bins of a metrics file (from `agvplan train --metrics`).
pub fn reliability_bins(path: &Path) -> Result<Vec<ReliabilityBin>> {
    let text = crate::io::files::read_text(path)?;
    let bad = |e: serde_json::Error| {
        Error::parse(
            crate::error::Location::new(Some(path.to_path_buf()), Some(e.line())),
            format!("not a metrics file with test reliability bins: {e}"),
        )
    };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(bad)?;
    serde_json::from_value(v["test"]["reliability"].clone()).map_err(bad)
}

/// A learner's name lands in Markdown tables, CSV files, plot legends and file names: a letter
/// or digit, then up to 31 letters, digits, spaces or `. _ + -`. Anything else (a `|`, a
/// newline, markup) is refused rather than escaped, so every output reads it the same.
pub fn check_learner_name(name: &str) -> Result<()> {
    let mut chars = name.chars();
    let first_ok = chars.next().is_some_and(|c| c.is_ascii_alphanumeric());
    let rest_ok = chars.all(|c| c.is_ascii_alphanumeric() || " ._+-".contains(c));
    if first_ok && rest_ok && name.len() <= 32 {
        Ok(())
    } else {
        Err(Error::setting(
            "learner",
            format!(
                "the name {name:?} must start with a letter or digit and hold at most 32 letters, digits, spaces or . _ + -"
            ),
        ))
    }
}
