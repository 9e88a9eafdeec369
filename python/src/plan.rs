//! `agvplan.Plan`: what a solve returns (status, walk, costs, bound, gap, stages, notes).

use agvplan::graph::Graph;
use agvplan::planning::{SolveReport, SolveStatus};
use pyo3::prelude::*;

/// The outcome of a solve. `status` is `optimal` (proven), `time-limit` or `memory-limit` (the
/// best walk found, not proven) or `infeasible` (no walk; `walk` is empty, `reason` says why).
#[pyclass(module = "agvplan", frozen, get_all)]
pub struct Plan {
    /// `optimal`, `time-limit`, `memory-limit` or `infeasible`.
    pub status: String,
    /// The walk's node labels, start to end (empty without a walk).
    pub walk: Vec<String>,
    /// The walk's edge ids, one a step.
    pub edges: Vec<usize>,
    /// Total distance of the walk (None without one).
    pub distance: Option<f64>,
    /// Total preference of the walk (None without one).
    pub preference: Option<f64>,
    /// The last stage's objective value.
    pub objective: Option<f64>,
    /// The best proven lower bound on it (the objective itself when proven optimal).
    pub bound: Option<f64>,
    /// `(objective - bound) / objective`: 0 for a proven optimum.
    pub gap: Option<f64>,
    /// The engine that ran.
    pub engine: String,
    /// Why the mission is infeasible, when it is.
    pub reason: Option<String>,
    /// Remarks (why `auto` chose its engine, limits reached).
    pub notes: Vec<String>,
    /// Wall-clock seconds of the solve in agvplan.
    pub solve_seconds: f64,
    /// The whole report as the command line's `--json` writes it, as a JSON text.
    pub json: String,
}

#[pymethods]
impl Plan {
    /// The report as `agvplan solve --json` gives it, as Python objects (stages included).
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = py.import("json")?;
        json.call_method1("loads", (&self.json,))
    }

    fn __repr__(&self) -> String {
        match (self.distance, self.preference) {
            (Some(d), Some(p)) => format!(
                "Plan(status={:?}, distance={d}, preference={p}, steps={})",
                self.status,
                self.edges.len()
            ),
            _ => format!("Plan(status={:?})", self.status),
        }
    }
}

impl Plan {
    /// The plan of a report on `graph`.
    pub fn of(graph: &Graph, report: &SolveReport) -> Self {
        let json = report.to_json(graph);
        let status = match report.status {
            SolveStatus::Optimal => "optimal",
            SolveStatus::TimeLimit => "time-limit",
            SolveStatus::Interrupted => "interrupted",
            SolveStatus::MemoryLimit => "memory-limit",
            SolveStatus::Infeasible => "infeasible",
        };
        let (walk, edges) = match &report.plan {
            Some(p) => (
                p.labels(graph),
                p.walk
                    .windows(2)
                    .map(|w| {
                        graph
                            .find_edge(w[0], w[1])
                            .map_or(usize::MAX, |e| e.index())
                    })
                    .collect(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        Plan {
            status: status.into(),
            walk,
            edges,
            distance: report.plan.as_ref().map(|p| p.distance),
            preference: report.plan.as_ref().map(|p| p.preference),
            objective: report.objective,
            bound: report.lower_bound,
            gap: report.gap(),
            engine: json["engine"].as_str().unwrap_or("").to_string(),
            reason: report.infeasible_reason.clone(),
            notes: report.notes.clone(),
            solve_seconds: report.solve_seconds,
            json: json.to_string(),
        }
    }
}
