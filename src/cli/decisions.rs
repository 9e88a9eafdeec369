//! Decision-focused learning commands: `decisions` (the training data) and the options of
//! `train --loss spo+|pfyl`.

use agvplan::experiments::decision_sim::{protocol_maps, simulate_decisions, DEFAULT_PER_GROUP};
use agvplan::io::files::check_writable;
use agvplan::learn::decision_data::DecisionSet;
use agvplan::learn::decision_fit::{DecisionFitParams, DecisionLoss};
use agvplan::sim::FailureModel;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// Where decision instances come from, and how many.
#[derive(Args, Clone)]
pub struct DecisionSource {
    /// Terrain graph JSON whose world gives the decision instances (required by --loss spo+
    /// and pfyl; with --decision-training-maps its loose-ground model only).
    #[arg(long)]
    pub decision_graph: Option<PathBuf>,
    /// Draw the decision instances on the world's eight training maps (the new-map protocol)
    /// instead of on --decision-graph itself.
    #[arg(long)]
    pub decision_training_maps: bool,
    /// Decision instances a weather group (fine, moderate, difficult, mixed) on each map.
    #[arg(long, default_value_t = DEFAULT_PER_GROUP)]
    pub decision_per_group: usize,
    /// Traversals an edge of each instance: its observed cost is the share a human took over.
    #[arg(long, default_value_t = DEFAULT_TRAVERSALS)]
    pub decision_traversals: usize,
    /// Seed of the decision instances (map k draws with seed + k).
    #[arg(long, default_value_t = DEFAULT_DECISION_SEED)]
    pub decision_seed: u64,
}

/// The decision instances' default seed: apart from the benchmark's and the datasets'.
pub const DEFAULT_DECISION_SEED: u64 = 100;

/// Default traversals an edge: eight (one leaves most predicted costs under half an observed
/// take-over, where SPO+'s costs are clipped; on the new-map validation share eight gave the
/// lower validation figure).
pub const DEFAULT_TRAVERSALS: usize = 8;

/// Most decision instances a weather group on a map.
const MAX_PER_GROUP: usize = 1000;

impl DecisionSource {
    /// The decision instances, simulated.
    pub fn load(&self) -> anyhow::Result<DecisionSet> {
        let Some(path) = &self.decision_graph else {
            anyhow::bail!(
                "--loss spo+ and pfyl need --decision-graph (the world of the decisions)"
            );
        };
        if !(1..=MAX_PER_GROUP).contains(&self.decision_per_group) {
            anyhow::bail!(
                "--decision-per-group must be 1 to {MAX_PER_GROUP}, got {}",
                self.decision_per_group
            );
        }
        let doc = agvplan::io::read_graph_document(path, None)?;
        let maps = protocol_maps(&doc, self.decision_training_maps)?;
        Ok(simulate_decisions(
            maps,
            &FailureModel::default(),
            self.decision_per_group,
            self.decision_traversals,
            self.decision_seed,
        )?)
    }
}

/// `--loss` of `train`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LossArg {
    /// Binary cross-entropy (accuracy).
    Bce,
    /// SPO+ through the budget decision.
    #[value(name = "spo+")]
    SpoPlus,
    /// The perturbed Fenchel-Young loss through the budget decision.
    Pfyl,
}

/// The decision-focused fit's options of `train`.
#[derive(Args, Clone)]
pub struct DecisionFitArgs {
    /// The decision's distance budget (lex eps) the loss trains through.
    #[arg(long, default_value_t = DecisionFitParams::default().budget)]
    pub budget: f64,
    /// Most epochs of decision-focused training.
    #[arg(long, default_value_t = DecisionFitParams::default().epochs)]
    pub decision_epochs: usize,
    /// Step size of decision-focused training.
    #[arg(long, default_value_t = DecisionFitParams::default().learning_rate)]
    pub decision_learning_rate: f64,
    /// Weight of the edges' binary cross-entropy added to the decision loss.
    #[arg(long, default_value_t = DecisionFitParams::default().bce_weight)]
    pub bce_weight: f64,
    /// PFYL: perturbed decisions a loss.
    #[arg(long, default_value_t = DecisionFitParams::default().perturbation.samples)]
    pub pfyl_samples: usize,
    /// PFYL: the log-normal noise's scale.
    #[arg(long, default_value_t = DecisionFitParams::default().perturbation.sigma)]
    pub pfyl_sigma: f64,
}

impl DecisionFitArgs {
    /// The fit's parameters for `loss`, seeded with `seed`.
    pub fn params(&self, loss: DecisionLoss, seed: u64) -> DecisionFitParams {
        let defaults = DecisionFitParams::default();
        DecisionFitParams {
            loss,
            budget: self.budget,
            epochs: self.decision_epochs,
            learning_rate: self.decision_learning_rate,
            perturbation: agvplan::learn::pfyl::Perturbation {
                samples: self.pfyl_samples,
                sigma: self.pfyl_sigma,
            },
            bce_weight: self.bce_weight,
            seed,
            ..defaults
        }
    }
}

/// `agvplan decisions`.
#[derive(Args)]
pub struct DecisionsArgs {
    #[command(flatten)]
    source: DecisionSource,
    /// The `.npz` archive to write (format: the user guide, or `agvplan::learn::decision_data`).
    #[arg(long)]
    out: PathBuf,
    /// Overwrite --out if it exists.
    #[arg(long)]
    force: bool,
}

/// Simulates decision instances and writes them.
pub fn decisions(args: DecisionsArgs) -> anyhow::Result<ExitCode> {
    check_writable(&args.out, args.force)?;
    if args.source.decision_graph.is_none() {
        anyhow::bail!("agvplan decisions needs --decision-graph (the world of the decisions)");
    }
    let set = args.source.load()?;
    set.write_npz(&args.out)?;
    eprintln!(
        "wrote {}: {} decision instances on {} maps",
        args.out.display(),
        set.instances.len(),
        set.maps.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// `agvplan bench decisions`.
#[derive(Args)]
pub struct DecisionBenchArgs {
    /// The world's graph: its own decisions (same-map) and its training maps' (new-map).
    #[arg(long, default_value = "instances/jacksboro.json")]
    graph: PathBuf,
    /// Decision instances a weather group on each map.
    #[arg(long, default_value_t = DEFAULT_PER_GROUP)]
    per_group: usize,
    /// The decision's distance budget.
    #[arg(long, default_value_t = DecisionFitParams::default().budget)]
    budget: f64,
    /// Timed rounds of each case.
    #[arg(long, default_value_t = agvplan::bench::decisions::DEFAULT_ROUNDS)]
    rounds: usize,
    /// Markdown to write.
    #[arg(long, default_value = "results/bench-decisions.md")]
    pub out: PathBuf,
}

/// The table of `agvplan bench decisions`.
pub fn bench_table(args: &DecisionBenchArgs) -> anyhow::Result<String> {
    use agvplan::bench::decisions::{bench_decisions, DecisionCase};
    if !(1..=100).contains(&args.rounds) {
        anyhow::bail!("--rounds must be 1 to 100, got {}", args.rounds);
    }
    let mut sets = Vec::new();
    for (name, training_maps) in [("same-map", false), ("new-map", true)] {
        let source = DecisionSource {
            decision_graph: Some(args.graph.clone()),
            decision_training_maps: training_maps,
            decision_per_group: args.per_group,
            decision_traversals: DEFAULT_TRAVERSALS,
            decision_seed: DEFAULT_DECISION_SEED,
        };
        sets.push((name, source.load()?));
    }
    let cases: Vec<DecisionCase> = sets
        .iter()
        .map(|(name, set)| DecisionCase {
            name: format!("{name} training decisions"),
            set,
        })
        .collect();
    Ok(bench_decisions(&cases, args.budget, args.rounds)?)
}
