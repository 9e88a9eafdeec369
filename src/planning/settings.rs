//! Solve settings with documented defaults, checked before any solve (as linfa checks its
//! hyper-parameters before `fit`).

pub use super::model::formulation::ConnectivityChoice;
use crate::cancel::{CancelToken, Until};
use crate::error::{Error, Result};
use crate::planning::cuts::CutFamilies;
use serde::Serialize;
use std::time::{Duration, Instant};

/// The default distance slack of [`Objective::Lex`]: 0, the exact lexicographic optimum.
pub const DEFAULT_EPS: f64 = 0.0;
/// The default weight of preference in [`Objective::Weighted`].
pub const DEFAULT_LAMBDA: f64 = 1.0;

/// What to optimise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "mode")]
pub enum Objective {
    /// Minimise distance (the paper's PCO).
    Distance,
    /// Minimise distance (`D*`), then preference subject to `distance <= (1 + eps) D*`, then
    /// (for `eps > 0`) distance at that preference. `eps = 0` is the exact lexicographic optimum.
    Lex {
        /// Allowed relative excess over the shortest distance.
        eps: f64,
    },
    /// The paper's PCMCO: a probe walk gives `P0`; minimise distance subject to
    /// `preference <= P0`, then preference at that distance.
    Probe,
    /// Minimise `distance + lambda * preference`.
    Weighted {
        /// Weight of preference against distance.
        lambda: f64,
    },
}

impl Objective {
    /// Whether the objective reads edge preferences.
    pub fn needs_preferences(&self) -> bool {
        !matches!(self, Objective::Distance)
    }
    /// The objective's name (`distance`, `lex`, `probe`, `weighted`).
    pub fn name(&self) -> &'static str {
        match self {
            Objective::Distance => "distance",
            Objective::Lex { .. } => "lex",
            Objective::Probe => "probe",
            Objective::Weighted { .. } => "weighted",
        }
    }
}

/// How the paper's PCMCO ([`Objective::Probe`]) gets the preference cap `P0` of its search:
/// see `formulations/README.md`, "PCMCO".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Probe {
    /// Repeatedly the unvisited mandatory node cheapest by preference (the default).
    #[default]
    Greedy,
    /// The distance-optimal walk's visiting order, each leg by its least-preference path:
    /// `P0` is at most the shortest walk's preference, so PCMCO is never worse by preference
    /// than PCO.
    Ordered,
    /// The least-preference walk (an exact solve): PCMCO returns the shortest of those.
    Exact,
}

impl Probe {
    /// The probe's name (`greedy`, `ordered`, `exact`).
    pub fn name(self) -> &'static str {
        match self {
            Probe::Greedy => "greedy",
            Probe::Ordered => "ordered",
            Probe::Exact => "exact",
        }
    }
}

/// Which exact method solves the mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Engine {
    /// The fastest exact engine for the case: [`Engine::Dp`] without a pass limit and with at
    /// most [`SolveSettings::AUTO_DP_MAX_TARGETS`] targets, [`Engine::Reduced`] without a pass
    /// limit above that, [`Engine::Full`] with a pass limit.
    Auto,
    /// The flow MILP on the whole graph, solved with HiGHS (exact with or without a pass limit).
    Full,
    /// Terminal reduction to Pareto pieces, then the tour MILP on the terminal multigraph by
    /// branch and cut (`engines/reduced.rs`; `formulations/README.md`, "Reduced model"): exact
    /// for every objective without a pass limit, any number of targets.
    Reduced,
    /// Terminal reduction to Pareto pieces, then a bi-objective Held-Karp DP
    /// (`engines/pareto_dp.rs`): exact for every objective without a pass limit, at most
    /// [`SolveSettings::AUTO_DP_MAX_TARGETS`] targets.
    Dp,
    /// The cross-check: terminal shortest paths and Held-Karp over the mandatory set (exact for
    /// `distance`, `lex` with `eps = 0` and `weighted`; no pass limit; at most
    /// [`crate::algo::held_karp::MAX_TARGETS`] mandatory nodes).
    ScalarDp,
}

/// When the MILP engines solve a stage's LP relaxation with clarabel (the independent LP bound,
/// reported as `lp_bound` with its status).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LpBound {
    /// Beside the exact search, on a thread of its own at the lowest priority, on the stage's
    /// model as the search starts (the cuts known by then): taken if it is done by the time
    /// the search proves its result, abandoned otherwise; awaited when the search ends
    /// unproven, where it may tighten the gap. Skipped on one core and on models over
    /// [`LpBound::AUTO_MAX_NONZEROS`]. The default: it does not wait after a proof.
    #[default]
    Auto,
    /// After the search, on the stage's final model (every cut found), within the time limit.
    Always,
    /// Never (`--no-lp-bound`).
    Never,
}

impl LpBound {
    /// The largest model `auto` solves beside the search, in nonzeros of its rows: above it,
    /// clarabel's factorisation would take memory and time out of proportion to the search.
    pub const AUTO_MAX_NONZEROS: usize = 2_000_000;
}

/// Settings of a solve. Defaults: `objective` Distance, `engine` Auto, no pass limit, no time
/// limit, HiGHS's default threads, LP bound auto, connectivity Auto, probe Greedy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolveSettings {
    /// What to optimise. Default: distance.
    pub objective: Objective,
    /// Which engine. Default: auto.
    pub engine: Engine,
    /// At most this many passes through any node (`None`: unbounded).
    pub max_passes: Option<u32>,
    /// Wall-clock budget in seconds for all stages together (`None`: none).
    pub time_limit: Option<f64>,
    /// HiGHS threads (`None`: HiGHS's default).
    pub threads: Option<u32>,
    /// Solve each stage's LP relaxation with clarabel and report it as the lower bound.
    pub lp_bound: LpBound,
    /// The full MILP's connectivity. Default: auto.
    pub connectivity: ConnectivityChoice,
    /// The probe of [`Objective::Probe`]. Default: greedy.
    pub probe: Probe,
    /// Bytes the Pareto searches and DP may hold, and a branch and cut (its nodes, cuts and
    /// LP, HiGHS's copy estimated). Default: [`default_memory_limit`]. On
    /// reaching it, `auto` switches from the DP to the reduced MILP; a branch and cut stops with
    /// its best tour and bound (status `memory-limit`); a front stops with the points proven.
    pub memory_limit: u64,
    /// A cancel token of the caller's [`crate::cancel::CancelSource`]: when it cancels, the
    /// solve stops as at its time limit and reports `interrupted`. Default: none (only the
    /// process-wide request of [`crate::interrupt`] stops it early).
    #[serde(skip)]
    pub cancel: Option<CancelToken>,
    /// The cut families the reduced engine's branch and cut separates beyond subtours.
    /// Default: [`CutFamilies::default`] (every family).
    pub cuts: CutFamilies,
}

/// The default memory budget: the run's ([`crate::memory::limit`]; unless set, half the
/// machine's physical memory).
pub fn default_memory_limit() -> u64 {
    crate::memory::limit()
}

/// Parses a memory size: bytes, or a number with `K`, `M`, `G` (powers of 1024; a trailing `B`
/// or `iB` allowed).
///
/// ```
/// use agvplan::planning::settings::parse_memory;
/// assert_eq!(parse_memory("2G").unwrap(), 2 << 30);
/// assert_eq!(parse_memory("512MiB").unwrap(), 512 << 20);
/// assert_eq!(parse_memory("1000").unwrap(), 1000);
/// assert!(parse_memory("lots").is_err());
/// ```
pub fn parse_memory(text: &str) -> crate::error::Result<u64> {
    let t = text.trim().to_ascii_uppercase();
    let t = t.trim_end_matches("IB").trim_end_matches('B');
    let (number, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((i, _)) => (&t[..i], &t[i..]),
        None => (t, ""),
    };
    let scale: u64 = match unit {
        "" => 1,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => 0,
    };
    match number.trim().parse::<f64>() {
        Ok(v) if scale > 0 && v.is_finite() && v > 0.0 => Ok((v * scale as f64) as u64),
        _ => Err(crate::error::Error::setting(
            "memory_limit",
            format!("'{text}' is not a memory size such as 512M or 2G"),
        )),
    }
}

impl Default for SolveSettings {
    fn default() -> Self {
        Self {
            objective: Objective::Distance,
            engine: Engine::Auto,
            max_passes: None,
            time_limit: None,
            threads: None,
            lp_bound: LpBound::Auto,
            connectivity: ConnectivityChoice::Auto,
            memory_limit: default_memory_limit(),
            probe: Probe::Greedy,
            cancel: None,
            cuts: CutFamilies::default(),
        }
    }
}

/// Settings that passed [`SolveSettings::check`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CheckedSettings(pub(crate) SolveSettings);

impl CheckedSettings {
    /// The settings.
    pub fn get(&self) -> &SolveSettings {
        &self.0
    }
}

impl SolveSettings {
    /// Above this many mandatory nodes (besides the start), `Auto` connectivity uses cut rounds.
    pub const MULTI_COMMODITY_MAX_TARGETS: usize = ConnectivityChoice::MULTI_COMMODITY_MAX_TARGETS;
    /// Up to this many targets (and without a pass limit), `Auto` runs the Pareto DP.
    pub const AUTO_DP_MAX_TARGETS: usize = 16;

    /// The engine `Auto` stands for on a mission with `targets` mandatory nodes besides the
    /// start; other choices stand for themselves.
    pub fn resolved_engine(&self, targets: usize) -> Engine {
        match self.engine {
            Engine::Auto if self.max_passes.is_some() => Engine::Full,
            Engine::Auto if targets <= Self::AUTO_DP_MAX_TARGETS => Engine::Dp,
            Engine::Auto => Engine::Reduced,
            e => e,
        }
    }

    /// Sets what to optimise.
    pub fn objective(mut self, o: Objective) -> Self {
        self.objective = o;
        self
    }
    /// Sets the engine.
    pub fn engine(mut self, e: Engine) -> Self {
        self.engine = e;
        self
    }
    /// Sets the pass limit.
    pub fn max_passes(mut self, n: Option<u32>) -> Self {
        self.max_passes = n;
        self
    }
    /// Sets the memory budget, bytes.
    pub fn memory_limit(mut self, bytes: u64) -> Self {
        self.memory_limit = bytes;
        self
    }
    /// Sets the time limit, seconds.
    pub fn time_limit(mut self, t: Option<f64>) -> Self {
        self.time_limit = t;
        self
    }
    /// Sets HiGHS's threads.
    pub fn threads(mut self, t: Option<u32>) -> Self {
        self.threads = t;
        self
    }
    /// Sets when the LP relaxation bound is solved.
    pub fn lp_bound(mut self, when: LpBound) -> Self {
        self.lp_bound = when;
        self
    }
    /// Sets how the full MILP's connectivity is chosen.
    pub fn connectivity(mut self, c: ConnectivityChoice) -> Self {
        self.connectivity = c;
        self
    }

    /// Sets the cancel token.
    pub fn cancel(mut self, token: Option<CancelToken>) -> Self {
        self.cancel = token;
        self
    }
    /// Sets the cut families of the reduced engine's branch and cut.
    pub fn cuts(mut self, families: CutFamilies) -> Self {
        self.cuts = families;
        self
    }

    /// When a solve started at `started` must stop: its time limit and its cancel token.
    pub fn until(&self, started: Instant) -> Until {
        let at = self
            .time_limit
            .map(|t| started + Duration::from_secs_f64(t));
        Until::new(at, self.cancel)
    }

    /// Sets the probe of [`Objective::Probe`].
    pub fn probe(mut self, p: Probe) -> Self {
        self.probe = p;
        self
    }

    /// Validates every setting against its documented range.
    pub fn check(&self) -> Result<CheckedSettings> {
        let bad = |setting: &str, m: String| Err(Error::setting(setting, m));
        match self.objective {
            Objective::Lex { eps } if !(eps.is_finite() && eps >= 0.0) => {
                return bad("eps", format!("must be finite and >= 0, got {eps}"))
            }
            Objective::Weighted { lambda } if !(lambda.is_finite() && lambda >= 0.0) => {
                return bad("lambda", format!("must be finite and >= 0, got {lambda}"))
            }
            _ => {}
        }
        if self.max_passes == Some(0) {
            return bad("max_passes", "must be at least 1".into());
        }
        if let Some(t) = self.time_limit {
            if !(t.is_finite() && t > 0.0) {
                return bad(
                    "time_limit",
                    format!("must be a positive number of seconds, got {t}"),
                );
            }
        }
        if self.threads == Some(0) {
            return bad("threads", "must be at least 1".into());
        }
        if matches!(self.engine, Engine::Dp | Engine::Reduced) && self.max_passes.is_some() {
            return bad("engine", format!(
                "the {} engine works on Pareto pieces, exact only without a pass limit; the full engine takes one",
                if self.engine == Engine::Dp { "dp" } else { "reduced" }
            ));
        }
        if self.engine == Engine::ScalarDp {
            if self.max_passes.is_some() {
                return bad(
                    "engine",
                    "the scalar-dp engine does not support a pass limit; the full engine does"
                        .into(),
                );
            }
            match self.objective {
                Objective::Distance | Objective::Weighted { .. } => {}
                Objective::Lex { eps: 0.0 } => {}
                o => {
                    return bad("engine", format!(
                        "the scalar-dp engine is exact only for distance, lex with eps 0 and weighted, not {}{}; the other engines are exact for every objective",
                        o.name(),
                        if let Objective::Lex { eps } = o { format!(" with eps {eps}") } else { String::new() }
                    ))
                }
            }
        }
        Ok(CheckedSettings(*self))
    }
}
