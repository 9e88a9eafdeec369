//! A plan request as JSON, named as `agvplan solve` names its flags, checked into the graph
//! (with its preferences), the mission and the settings one solve needs.

use super::catalog::Catalog;
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::learn::costs::{apply_model, apply_oracle, CostKind};
use crate::learn::Predict;
use crate::mission::{MandatorySpec, Mission};
use crate::planning::{Changes, Engine, Objective, Probe, ReplanRequest, SolveSettings};
use crate::sim::{FailureModel, Weather};
use serde::Deserialize;

/// `mandatory`: a list of labels, or `"all"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum MandatoryField {
    /// Every node (`"all"`).
    Word(String),
    /// These labels.
    Labels(Vec<String>),
}

/// The body of `POST /api/plan`, `POST /api/front` and `POST /api/replan` (every field as the
/// command line's flag of the same name; unknown fields are refused; the replanning fields
/// only in a replan).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    /// A graph of the server's `--graphs` folder, by name.
    pub graph: String,
    /// The start label.
    pub start: String,
    /// The end label.
    pub end: String,
    /// The mandatory labels, or `"all"`; none by default.
    #[serde(default)]
    pub mandatory: Option<MandatoryField>,
    /// `distance`, `lex` (the default), `probe` (PCMCO) or `weighted`.
    #[serde(default)]
    pub objective: Option<String>,
    /// Lex's allowed excess over the shortest distance (default 0).
    #[serde(default)]
    pub eps: Option<f64>,
    /// Weighted's weight of preference (default 1).
    #[serde(default)]
    pub lambda: Option<f64>,
    /// PCMCO's probe: `greedy` (default), `ordered` or `exact`.
    #[serde(default)]
    pub probe: Option<String>,
    /// Rain, fog and wind, each 0..10, for `model` or `oracle`.
    #[serde(default)]
    pub weather: Option<Vec<f64>>,
    /// A learner of the server's `--models` folder, by name.
    #[serde(default)]
    pub model: Option<String>,
    /// The simulator's true probabilities instead of a learner.
    #[serde(default)]
    pub oracle: bool,
    /// `expected` (default), `binary` or `neglog`.
    #[serde(default)]
    pub cost: Option<String>,
    /// `auto` (default), `dp`, `reduced`, `full` or `scalar-dp`.
    #[serde(default)]
    pub engine: Option<String>,
    /// Seconds; at most the server's `--time-limit`, which is also the default.
    #[serde(default)]
    pub time_limit: Option<f64>,
    /// Replan: where the vehicle is now (the mission is planned from `start` first).
    #[serde(default)]
    pub current: Option<String>,
    /// Replan: the mandatory nodes already visited.
    #[serde(default)]
    pub visited: Vec<String>,
    /// Replan: edges that can no longer be used, each `U:V`.
    #[serde(default)]
    pub block: Vec<String>,
    /// Replan: new preferences, each `U:V=COST`.
    #[serde(default)]
    pub recost: Vec<String>,
    /// Replan: mandatory nodes added.
    #[serde(default)]
    pub add_mandatory: Vec<String>,
}

/// A request checked: what one solve needs.
#[derive(Debug)]
pub struct PlanJob {
    /// The graph with the request's preferences.
    pub graph: Graph,
    /// The mission.
    pub mission: Mission,
    /// The settings (objective, engine, time limit, memory limit).
    pub settings: SolveSettings,
}

impl PlanRequest {
    /// Checks every field against `catalog` and the server's limits: the time limit is capped
    /// at `max_time_limit`, the memory at `memory_limit`.
    pub fn check(
        &self,
        catalog: &Catalog,
        max_time_limit: f64,
        memory_limit: u64,
    ) -> Result<PlanJob> {
        let doc = catalog.graph(&self.graph)?;
        let mut graph = doc.graph.clone();
        let mandatory = match &self.mandatory {
            None => MandatorySpec::Labels(Vec::new()),
            Some(MandatoryField::Word(w)) if w.eq_ignore_ascii_case("all") => MandatorySpec::All,
            Some(MandatoryField::Word(w)) => MandatorySpec::parse(w),
            Some(MandatoryField::Labels(l)) => MandatorySpec::Labels(l.clone()),
        };
        if let MandatorySpec::Labels(l) = &mandatory {
            if l.len() > graph.node_count() {
                return Err(Error::setting(
                    "mandatory",
                    format!(
                        "{} labels, more than the graph's {} nodes",
                        l.len(),
                        graph.node_count()
                    ),
                ));
            }
        }
        let mission = Mission::from_labels(&graph, &self.start, &self.end, &mandatory)?;
        self.apply_preferences(catalog, &mut graph)?;
        let time_limit = match self.time_limit {
            None => max_time_limit,
            Some(t) if t.is_finite() && t > 0.0 => t.min(max_time_limit),
            Some(t) => {
                return Err(Error::setting(
                    "time_limit",
                    format!("{t} is not a positive number of seconds"),
                ))
            }
        };
        let settings = SolveSettings::default()
            .objective(self.objective()?)
            .engine(self.engine()?)
            .probe(self.probe()?)
            .time_limit(Some(time_limit))
            .memory_limit(memory_limit);
        Ok(PlanJob {
            graph,
            mission,
            settings,
        })
    }

    /// Whether any replanning field is set.
    pub fn is_replan(&self) -> bool {
        self.current.is_some()
            || !(self.visited.is_empty()
                && self.block.is_empty()
                && self.recost.is_empty()
                && self.add_mandatory.is_empty())
    }

    /// The replanning request on `job` (checked from this request), as `agvplan replan` makes
    /// it from its flags.
    pub fn replan_request(&self, job: &PlanJob) -> Result<ReplanRequest> {
        let current = self.current.clone().ok_or_else(|| {
            Error::setting("current", "a replan needs the node the vehicle is at")
        })?;
        let edges = job.graph.edge_count();
        for (field, n) in [("block", self.block.len()), ("recost", self.recost.len())] {
            if n > edges {
                return Err(Error::setting(
                    field,
                    format!("{n} edges, more than the graph's {edges}"),
                ));
            }
        }
        let nodes = job.graph.node_count();
        for (field, n) in [
            ("visited", self.visited.len()),
            ("add_mandatory", self.add_mandatory.len()),
        ] {
            if n > nodes {
                return Err(Error::setting(
                    field,
                    format!("{n} labels, more than the graph's {nodes} nodes"),
                ));
            }
        }
        let changes = Changes {
            blocked: self
                .block
                .iter()
                .map(|b| Changes::parse_edge(b))
                .collect::<Result<_>>()?,
            recost: self
                .recost
                .iter()
                .map(|r| Changes::parse_recost(r))
                .collect::<Result<_>>()?,
            new_mandatory: self.add_mandatory.clone(),
        };
        Ok(ReplanRequest {
            current,
            end: self.end.clone(),
            mandatory: job
                .mission
                .mandatory
                .iter()
                .map(|&v| job.graph.label(v).to_string())
                .collect(),
            visited: self.visited.clone(),
            changes,
        })
    }

    fn objective(&self) -> Result<Objective> {
        let number = |name: &str, v: Option<f64>, default: f64| match v {
            None => Ok(default),
            Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
            Some(x) => Err(Error::setting(
                name,
                format!("{x} is not a finite number >= 0"),
            )),
        };
        Ok(match self.objective.as_deref().unwrap_or("lex") {
            "distance" => Objective::Distance,
            "lex" => Objective::Lex {
                eps: number("eps", self.eps, 0.0)?,
            },
            "probe" | "pcmco" => Objective::Probe,
            "weighted" => Objective::Weighted {
                lambda: number("lambda", self.lambda, 1.0)?,
            },
            other => {
                return Err(unknown(
                    "objective",
                    other,
                    "distance, lex, probe, weighted",
                ))
            }
        })
    }

    fn engine(&self) -> Result<Engine> {
        Ok(match self.engine.as_deref().unwrap_or("auto") {
            "auto" => Engine::Auto,
            "dp" | "pareto" => Engine::Dp,
            "reduced" => Engine::Reduced,
            "full" | "milp" => Engine::Full,
            "scalar-dp" => Engine::ScalarDp,
            other => {
                return Err(unknown(
                    "engine",
                    other,
                    "auto, dp, reduced, full, scalar-dp",
                ))
            }
        })
    }

    fn probe(&self) -> Result<Probe> {
        Ok(match self.probe.as_deref().unwrap_or("greedy") {
            "greedy" => Probe::Greedy,
            "ordered" => Probe::Ordered,
            "exact" => Probe::Exact,
            other => return Err(unknown("probe", other, "greedy, ordered, exact")),
        })
    }

    fn cost(&self) -> Result<CostKind> {
        Ok(match self.cost.as_deref().unwrap_or("expected") {
            "expected" => CostKind::Expected,
            "binary" => CostKind::Binary,
            "neglog" => CostKind::Neglog,
            other => return Err(unknown("cost", other, "expected, binary, neglog")),
        })
    }

    /// The learner's (or the oracle's) preferences under the request's weather, as the
    /// command line's `--model`/`--oracle` with `--weather` set them.
    fn apply_preferences(&self, catalog: &Catalog, graph: &mut Graph) -> Result<()> {
        let kind = self.cost()?;
        let weather = self.weather.as_deref().map(weather_of).transpose()?;
        match (&self.model, self.oracle, weather) {
            (None, false, None) => Ok(()),
            (None, false, Some(_)) => {
                Err(Error::setting("weather", "is used with model or oracle"))
            }
            (Some(_), true, _) => Err(Error::setting(
                "model",
                "give a model or the oracle, not both",
            )),
            (_, _, None) => Err(Error::setting(
                "weather",
                "model and oracle need a weather [rain, fog, wind]",
            )),
            (Some(name), false, Some(w)) => {
                let model = catalog.model(name)?;
                let set = model.feature_set();
                apply_model(graph, model.as_ref() as &dyn Predict, set, w, kind)
            }
            (None, true, Some(w)) => apply_oracle(graph, &FailureModel::default(), w, kind),
        }
    }
}

/// `[rain, fog, wind]`, each an integer 0..10.
fn weather_of(values: &[f64]) -> Result<Weather> {
    let bad = || {
        Error::setting(
            "weather",
            format!("{values:?} is not [rain, fog, wind], each an integer 0..10"),
        )
    };
    if values.len() != 3 || values.iter().any(|v| !(v.is_finite() && v.fract() == 0.0)) {
        return Err(bad());
    }
    Weather::new(values[0] as i64, values[1] as i64, values[2] as i64)
}

fn unknown(field: &str, value: &str, known: &str) -> Error {
    Error::setting(
        field,
        format!("unknown {field} '{}' ({known})", value.escape_debug()),
    )
}
