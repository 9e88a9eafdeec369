//! `agvplan.solve` and `agvplan.solve_many`: a mission solved with the library's settings, the
//! GIL released while agvplan works and Ctrl-C stopping it; many missions in parallel over the
//! cores.

use crate::errors::{bad_argument, to_py};
use crate::graph::Graph;
use crate::interruptible;
use crate::plan::Plan;
use agvplan::mission::{MandatorySpec, Mission};
use agvplan::planning::{Engine, LpBound, Objective, Probe, SolveSettings};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use rayon::prelude::*;

/// The mandatory nodes as given: a list of labels, or the string `all` (or a comma list).
#[derive(FromPyObject)]
pub enum Mandatory {
    /// `"all"` or `"a,b,c"`.
    Text(String),
    /// Labels.
    Labels(Vec<String>),
}

impl Mandatory {
    /// The library's mandatory set.
    pub fn spec(&self) -> MandatorySpec {
        match self {
            Mandatory::Text(t) => MandatorySpec::parse(t),
            Mandatory::Labels(l) => MandatorySpec::Labels(l.clone()),
        }
    }
}

/// Solve settings from the keyword arguments shared by `solve` and `solve_many`.
pub struct Options {
    /// The settings.
    pub settings: SolveSettings,
}

impl Options {
    /// Checks and converts the keywords.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        objective: &str,
        eps: f64,
        lam: f64,
        probe: &str,
        engine: &str,
        time_limit: Option<f64>,
        max_passes: Option<u32>,
        lp_bound: &str,
    ) -> PyResult<Self> {
        let objective = pick(
            "objective",
            objective,
            &[
                ("distance", Objective::Distance),
                ("lex", Objective::Lex { eps }),
                ("probe", Objective::Probe),
                ("weighted", Objective::Weighted { lambda: lam }),
            ],
        )?;
        let engine = match engine {
            // The command line's old name of the full MILP.
            "milp" => Engine::Full,
            name => pick(
                "engine",
                name,
                &[
                    ("auto", Engine::Auto),
                    ("full", Engine::Full),
                    ("reduced", Engine::Reduced),
                    ("dp", Engine::Dp),
                    ("scalar-dp", Engine::ScalarDp),
                ],
            )?,
        };
        let probe = pick(
            "probe",
            probe,
            &[
                ("greedy", Probe::Greedy),
                ("ordered", Probe::Ordered),
                ("exact", Probe::Exact),
            ],
        )?;
        let lp_bound = pick(
            "lp_bound",
            lp_bound,
            &[
                ("auto", LpBound::Auto),
                ("always", LpBound::Always),
                ("never", LpBound::Never),
            ],
        )?;
        let settings = SolveSettings::default()
            .objective(objective)
            .engine(engine)
            .probe(probe)
            .time_limit(time_limit)
            .max_passes(max_passes)
            .lp_bound(lp_bound);
        settings.check().map_err(to_py)?;
        Ok(Options { settings })
    }
}

/// The value named `name` among `choices`; a `ValueError` listing them otherwise.
fn pick<T: Copy>(keyword: &str, name: &str, choices: &[(&str, T)]) -> PyResult<T> {
    match choices.iter().find(|(n, _)| *n == name) {
        Some(&(_, value)) => Ok(value),
        None => {
            let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
            Err(bad_argument(format!(
                "{keyword} '{name}' is not one of {}",
                names.join(", ")
            )))
        }
    }
}

/// Solves one mission on `graph` (its own preferences, or `preferences`); the GIL is released.
fn solve_one(
    graph: &agvplan::graph::Graph,
    start: &str,
    end: &str,
    mandatory: &MandatorySpec,
    settings: &SolveSettings,
) -> agvplan::error::Result<agvplan::planning::SolveReport> {
    let mission = Mission::from_labels(graph, start, end, mandatory)?;
    agvplan::planning::solve(graph, &mission, settings)
}

/// Plans a walk from `start` to `end` through every `mandatory` node (labels, or `"all"`).
///
/// `preferences`: a numpy array of per-edge costs (finite, >= 0; by edge id) that replaces the
/// graph's own. The keywords are those of `agvplan solve`. Bad input raises `ValueError`, a
/// solver failure `RuntimeError`; an infeasible mission is a plan with status `infeasible`.
#[pyfunction]
#[pyo3(signature = (graph, start, end, mandatory=Mandatory::Labels(Vec::new()), *, objective="lex", eps=0.0, lam=1.0, probe="greedy", preferences=None, engine="auto", time_limit=None, max_passes=None, lp_bound="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    graph: &Graph,
    start: &str,
    end: &str,
    mandatory: Mandatory,
    objective: &str,
    eps: f64,
    lam: f64,
    probe: &str,
    preferences: Option<PyReadonlyArray1<'_, f64>>,
    engine: &str,
    time_limit: Option<f64>,
    max_passes: Option<u32>,
    lp_bound: &str,
) -> PyResult<Plan> {
    let options = Options::new(
        objective, eps, lam, probe, engine, time_limit, max_passes, lp_bound,
    )?;
    let spec = mandatory.spec();
    let owned = match &preferences {
        Some(p) => Some(graph.with_preferences(p.as_slice()?)?),
        None => None,
    };
    let g = owned.as_ref().unwrap_or(&graph.inner);
    let report = interruptible::run(py, || solve_one(g, start, end, &spec, &options.settings))?
        .map_err(to_py)?;
    Ok(Plan::of(g, &report))
}

/// Solves many missions on one graph in parallel over the cores (the GIL released), in input
/// order. `missions`: `(start, end, mandatory)` tuples; `preferences`: an array of shape
/// `[len(missions), edge_count]`, row `i` the costs of mission `i` (or None: the graph's own).
/// With `return_edges=True`, returns `(plans, uses)`: `uses` a float64 array
/// `[len(missions), edge_count]`, row `i` how many times plan `i`'s walk takes each edge (a row
/// of zeros where the plan has no walk), what a decision-focused training loop needs.
#[pyfunction]
#[pyo3(signature = (graph, missions, preferences=None, *, objective="lex", eps=0.0, lam=1.0, probe="greedy", engine="auto", time_limit=None, max_passes=None, lp_bound="auto", return_edges=false))]
#[allow(clippy::too_many_arguments)]
pub fn solve_many<'py>(
    py: Python<'py>,
    graph: &Graph,
    missions: Vec<(String, String, Mandatory)>,
    preferences: Option<PyReadonlyArray2<'_, f64>>,
    objective: &str,
    eps: f64,
    lam: f64,
    probe: &str,
    engine: &str,
    time_limit: Option<f64>,
    max_passes: Option<u32>,
    lp_bound: &str,
    return_edges: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let options = Options::new(
        objective, eps, lam, probe, engine, time_limit, max_passes, lp_bound,
    )?;
    let rows = match &preferences {
        None => None,
        Some(p) => {
            let p = p.as_array();
            if p.nrows() != missions.len() {
                return Err(bad_argument(format!(
                    "preferences has {} rows, there are {} missions",
                    p.nrows(),
                    missions.len()
                )));
            }
            let rows: Vec<Vec<f64>> = p.rows().into_iter().map(|r| r.to_vec()).collect();
            for (i, row) in rows.iter().enumerate() {
                graph
                    .check_preferences(row)
                    .map_err(|e| bad_argument(format!("mission {i}: {e}")))?;
            }
            Some(rows)
        }
    };
    let specs: Vec<(String, String, MandatorySpec)> = missions
        .into_iter()
        .map(|(s, e, m)| (s, e, m.spec()))
        .collect();
    let settings = options.settings;
    // Each mission's graph copy, solve and plan on the pool: nothing of it needs the GIL.
    let plans = interruptible::run(py, || {
        specs
            .par_iter()
            .enumerate()
            .map(|(i, (s, e, m))| {
                let owned = rows.as_ref().map(|r| graph.with_checked_preferences(&r[i]));
                let g = owned.as_ref().unwrap_or(&graph.inner);
                solve_one(g, s, e, m, &settings).map(|r| Plan::of(g, &r))
            })
            .collect::<Vec<_>>()
    })?;
    let plans = plans
        .into_iter()
        .map(|p| p.map_err(to_py))
        .collect::<PyResult<Vec<Plan>>>()?;
    if !return_edges {
        return plans.into_pyobject(py).map(|l| l.into_any());
    }
    let uses = edge_uses(&plans, graph.inner.edge_count());
    (plans, uses.into_pyarray(py))
        .into_pyobject(py)
        .map(|t| t.into_any())
}

/// Each plan's edge-use counts: row `i`, column `e` the times plan `i`'s walk takes edge `e`.
fn edge_uses(plans: &[Plan], edges: usize) -> numpy::ndarray::Array2<f64> {
    let mut uses = numpy::ndarray::Array2::<f64>::zeros((plans.len(), edges));
    for (i, plan) in plans.iter().enumerate() {
        for &e in &plan.edges {
            uses[[i, e]] += 1.0;
        }
    }
    uses
}
