//! Experiment commands: `benchmark-instances`, `experiment`, `merge`.

use super::progress::Bar;
use agvplan::experiments::benchmark::{generate, DEFAULT_PER_GROUP};
use agvplan::experiments::bootstrap::Bootstrap;
use agvplan::experiments::ceiling_error::CeilingErrorSettings;
use agvplan::experiments::decision_report::write_decision_report;
use agvplan::experiments::pipeline::{merge_shards, run_experiment, ExperimentConfig};
use agvplan::experiments::protocol::{write_joined_tables, Protocol};
use agvplan::experiments::runs::Shard;
use agvplan::io::files::write_new;
use agvplan::io::read_graph;
use anyhow::Context;
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `agvplan benchmark-instances`.
#[derive(Args)]
pub struct BenchmarkInstancesArgs {
    #[arg(long, default_value_os_t = ExperimentConfig::default().graph)]
    graph: PathBuf,
    /// Instances per group (fine, moderate, difficult, mixed).
    #[arg(long, default_value_t = DEFAULT_PER_GROUP)]
    per_group: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Benchmark file to write (`-`: standard output).
    #[arg(long, default_value_os_t = ExperimentConfig::default().instances)]
    out: PathBuf,
    #[arg(long)]
    force: bool,
}

/// Draws the seeded benchmark instances.
pub fn benchmark_instances(args: BenchmarkInstancesArgs) -> anyhow::Result<ExitCode> {
    let graph = read_graph(&args.graph, None)?;
    let b = generate(
        &graph,
        &args.graph.to_string_lossy(),
        args.per_group,
        args.seed,
    );
    write_new(&args.out, b.to_json().as_bytes(), args.force)?;
    eprintln!(
        "wrote {}: {} instances",
        args.out.display(),
        b.instances.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// `agvplan experiment`.
#[derive(Args)]
pub struct ExperimentArgs {
    #[arg(long, default_value_os_t = ExperimentConfig::default().graph)]
    graph: PathBuf,
    #[arg(long, default_value_os_t = ExperimentConfig::default().instances)]
    instances: PathBuf,
    /// A learner, `NAME=MODEL`; repeat for more (the first is the paper's network). With
    /// learners named, one experiment on them runs into --out-dir (no protocol).
    #[arg(long = "learner")]
    learners: Vec<String>,
    /// Without --learner: `both` (default), `new-map` or `same-map`. Each protocol runs its
    /// learners (NN, LR and Forest on both feature sets; new-map from results/new-map/, same-map
    /// from results/) into --out-dir/PROTOCOL, then the tables of both are joined in --out-dir.
    #[arg(long, default_value = "both")]
    protocol: String,
    /// Learners' metrics (for the calibration plot); skipped when absent.
    #[arg(long, default_value_os_t = ExperimentConfig::default().metrics[0].clone())]
    nn_metrics: PathBuf,
    #[arg(long, default_value_os_t = ExperimentConfig::default().metrics[1].clone())]
    lr_metrics: PathBuf,
    /// Where the outputs go.
    #[arg(long, default_value_os_t = ExperimentConfig::default().out_dir)]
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
    /// Bootstrap resamples of the trade-off tables' 95 % intervals (paired over missions,
    /// seed 0; 0: no intervals).
    #[arg(long, default_value_t = Bootstrap::default().resamples)]
    bootstrap: usize,
    /// Instead of the experiment: the new-map protocol's trade-off curves on this many
    /// benchmark maps (the shipped one first), summarised in results/worlds.md.
    #[arg(long)]
    worlds: Option<usize>,
    /// With --worlds: run only this world (1..=K) and write its rows to
    /// results/worlds/tradeoff-world-I-of-K.csv, for `agvplan merge --worlds` (one task of an
    /// array job or of a Dask cluster a world).
    #[arg(long, requires = "worlds")]
    world: Option<usize>,
    /// Instances a weather group on each map of --worlds.
    #[arg(long, default_value_t = agvplan::experiments::benchmark::DEFAULT_PER_GROUP)]
    worlds_per_group: usize,
    /// Instead of the experiment: the paper ceiling's own error on the benchmark missions
    /// (16, 64 and 256 neighbours; population resamples), in results/ceiling-error.md.
    #[arg(long, conflicts_with = "worlds")]
    ceiling_error: bool,
    /// Population resamples of --ceiling-error (at most 200).
    #[arg(long, default_value_t = CeilingErrorSettings::default().resamples)]
    ceiling_resamples: usize,
}

/// `experiment --ceiling-error`: the paper ceiling's error -> `results/ceiling-error.md`.
fn ceiling_error(base: &ExperimentConfig, resamples: usize) -> anyhow::Result<ExitCode> {
    use agvplan::experiments::ceiling_error::{ceiling_error_md, run_ceiling_error};
    let doc = agvplan::io::read_graph_document(&base.graph, None)?;
    let loose = agvplan::experiments::world::loose_ground_of(&doc)?;
    let bench = agvplan::experiments::benchmark::Benchmark::load(&base.instances)?;
    let settings = CeilingErrorSettings {
        resamples,
        ..CeilingErrorSettings::default()
    };
    let out = base.out_dir.join("ceiling-error.md");
    agvplan::io::files::check_writable(&out, base.force)?;
    let rows = run_ceiling_error(&doc.graph, &bench, loose, &settings)?;
    let text = agvplan::provenance::markdown_stamp("agvplan experiment --ceiling-error")
        + &ceiling_error_md(&rows, &settings);
    agvplan::io::files::write_new(&out, text.as_bytes(), base.force)?;
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// `experiment --worlds K [--world I]`: the new-map learners on K benchmark maps ->
/// `results/worlds.md`, or world I only -> `results/worlds/tradeoff-world-I-of-K.csv`.
fn worlds(
    base: &ExperimentConfig,
    k: usize,
    only: Option<usize>,
    per_group: usize,
) -> anyhow::Result<ExitCode> {
    use agvplan::experiments::world_shards::{write_one_world, write_worlds};
    use agvplan::experiments::worlds::WorldsConfig;
    let config = WorldsConfig::new_map(base, Path::new(RESULTS), k, per_group)?;
    let mut progress = |line: String| eprintln!("{line}");
    let out = match only {
        Some(i) => write_one_world(&config, i, &base.out_dir, base.force, &mut progress)?,
        None => write_worlds(&config, &base.out_dir, base.force, &mut progress)?,
    };
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// Runs every method on the benchmark instances and writes runs, tables and pictures.
pub fn experiment(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    if let Some(t) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .context("setting up threads")?;
    }
    let custom = !args.learners.is_empty();
    let base = ExperimentConfig {
        graph: args.graph,
        instances: args.instances,
        learners: args
            .learners
            .iter()
            .map(|l| match l.split_once('=') {
                Some((n, p)) if !n.is_empty() && !p.is_empty() => {
                    Ok((n.to_string(), PathBuf::from(p)))
                }
                _ => anyhow::bail!("--learner '{l}' must be NAME=MODEL"),
            })
            .collect::<anyhow::Result<_>>()?,
        metrics: [args.nn_metrics, args.lr_metrics],
        out_dir: args.out_dir,
        shard: args.shard.as_deref().map(Shard::parse).transpose()?,
        force: args.force,
        ceilings: true,
        bootstrap: Bootstrap {
            resamples: checked_resamples(args.bootstrap)?,
            ..Bootstrap::default()
        },
    };
    if let Some(k) = args.worlds {
        return worlds(&base, k, args.world, args.worlds_per_group);
    }
    if args.ceiling_error {
        return ceiling_error(&base, args.ceiling_resamples);
    }
    let configs = if custom {
        vec![base.clone()]
    } else {
        let protocols = match args.protocol.as_str() {
            "both" if base.shard.is_some() => {
                anyhow::bail!("--shard runs one protocol: add --protocol new-map or same-map")
            }
            "both" => Protocol::ALL.to_vec(),
            one => vec![Protocol::parse(one)?],
        };
        protocols
            .iter()
            .map(|p| p.config(&base, Path::new(RESULTS)))
            .collect::<agvplan::Result<Vec<_>>>()?
    };
    for config in &configs {
        let bar = Bar::new(!args.quiet, "{bar:40} {pos}/{len} instances {elapsed}");
        let outcome = run_experiment(config, &bar)?;
        bar.finish();
        println!(
            "{} runs of {} instances in {:.1} s -> {}",
            outcome.runs,
            outcome.instances,
            outcome.seconds,
            outcome.runs_file.display()
        );
        for p in &outcome.written {
            println!("wrote {}", p.display());
        }
    }
    if !custom && base.shard.is_none() {
        for p in write_joined_tables(&base.out_dir, base.force)? {
            println!("wrote {}", p.display());
        }
        let report = write_decision_report(
            &base.out_dir,
            Path::new(RESULTS),
            &base.bootstrap,
            base.force,
        )?;
        if let Some(p) = report {
            println!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Where the shipped model files live.
const RESULTS: &str = "results";

/// `agvplan merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Shard run files (runs-shard-*.csv).
    shards: Vec<PathBuf>,
    #[arg(long, default_value_os_t = ExperimentConfig::default().out_dir)]
    out_dir: PathBuf,
    #[arg(long)]
    force: bool,
    /// Bootstrap resamples of the trade-off tables' intervals, as `experiment --bootstrap`.
    #[arg(long, default_value_t = Bootstrap::default().resamples)]
    bootstrap: usize,
    /// The files are the worlds of `experiment --worlds K --world I`
    /// (tradeoff-world-I-of-K.csv): merge them into worlds.md.
    #[arg(long)]
    worlds: bool,
}

/// `--bootstrap`: at most 20,000 resamples (each holds a draw of every mission of a class).
fn checked_resamples(n: usize) -> anyhow::Result<usize> {
    if n > 20_000 {
        anyhow::bail!("--bootstrap {n}: at most 20000 resamples");
    }
    Ok(n)
}

/// Joins shards and writes the tables.
pub fn merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    if args.worlds {
        let out = agvplan::experiments::world_shards::merge_worlds(
            &args.shards,
            &args.out_dir,
            args.force,
        )?;
        println!("wrote {}", out.display());
        return Ok(ExitCode::SUCCESS);
    }
    let bootstrap = Bootstrap {
        resamples: checked_resamples(args.bootstrap)?,
        ..Bootstrap::default()
    };
    let (rows, written) = merge_shards(&args.shards, &args.out_dir, &bootstrap, args.force)?;
    println!("merged {rows} runs");
    for p in written {
        println!("wrote {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `agvplan calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    #[arg(long, default_value_os_t = ExperimentConfig::default().graph)]
    graph: PathBuf,
    /// Failure-model parameters (JSON; missing ones keep their defaults) instead of the default.
    #[arg(long)]
    teacher: Option<PathBuf>,
    /// Skip the learners (dataset and training, a few seconds).
    #[arg(long)]
    no_learners: bool,
    /// Markdown report to write (`-`: standard output).
    #[arg(long, default_value = "results/calibration.md")]
    out: PathBuf,
    /// JSON of every figure.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Measures the world against its design targets; exits 1 when one is missed.
pub fn calibrate(args: CalibrateArgs) -> anyhow::Result<ExitCode> {
    use agvplan::experiments::calibration::calibrate;
    use agvplan::io::files::write_bytes;
    use agvplan::sim::FailureModel;
    let doc = agvplan::io::read_graph_document(&args.graph, None)?;
    let loose_ground = agvplan::experiments::world::loose_ground_of(&doc)?;
    let teacher = match &args.teacher {
        Some(p) => FailureModel::load(p)?,
        None => FailureModel::default(),
    };
    let c = calibrate(&doc.graph, loose_ground, &teacher, !args.no_learners)?;
    let command = "agvplan calibrate";
    let text = agvplan::provenance::markdown_stamp(command) + &c.to_markdown();
    write_bytes(&args.out, text.as_bytes())?;
    if let Some(j) = &args.json {
        let json = serde_json::to_string_pretty(&c)? + "\n";
        write_bytes(
            j,
            agvplan::provenance::json_stamped(command, &json).as_bytes(),
        )?;
    }
    if !agvplan::io::files::is_stdio(&args.out) {
        print!("{text}");
    }
    Ok(if c.all_met() {
        ExitCode::SUCCESS
    } else {
        eprintln!("calibration: some targets are missed");
        ExitCode::from(1)
    })
}
