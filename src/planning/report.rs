//! What a solve returns: a status (as Clarabel does, not an error), the plan if any, and one
//! report per solved stage.

use super::model::formulation::{Cap, StageObjective};
use super::settings::{Engine, Objective};
use super::solvers::certificate::Certification;
use super::solvers::highs::MilpStatus;
use crate::display::{number, optional};
use crate::graph::{Graph, NodeId};
use serde::Serialize;

/// A validated walk with its costs (recomputed by the validator).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The walk, start to end.
    pub walk: Vec<NodeId>,
    /// Its total distance.
    pub distance: f64,
    /// Its total preference.
    pub preference: f64,
}

impl Plan {
    /// The walk's node labels, as the input names them ([`Graph::walk_labels`]).
    pub fn labels(&self, graph: &Graph) -> Vec<String> {
        graph.walk_labels(&self.walk)
    }
}

/// Overall outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolveStatus {
    /// Every stage proven optimal.
    Optimal,
    /// A stage stopped at the time limit: the plan (if any) is the best incumbent, not proven.
    TimeLimit,
    /// A stage stopped at the memory limit: the plan (if any) is the best incumbent, not
    /// proven.
    MemoryLimit,
    /// No walk satisfies the mission; `infeasible_reason` says why.
    Infeasible,
    /// The solve was asked to stop (its cancel token, or Ctrl-C) before it proved its plan:
    /// the plan (if any) is the best incumbent, not proven.
    Interrupted,
}

/// Outcome of one stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StageStatus {
    /// Proven optimal.
    Optimal,
    /// Stopped at the time limit: the objective (if any) is an incumbent, not proven.
    TimeLimit,
    /// Stopped at the memory limit: the objective (if any) is an incumbent, not proven.
    MemoryLimit,
    /// No solution satisfies the stage.
    Infeasible,
    /// A heuristic stage (the probe walk): feasible, with no optimality claim.
    Heuristic,
}

/// How a stage's LP relaxation bound (clarabel) ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LpBoundStatus {
    /// Solved: `lp_bound` is a proven lower bound (to clarabel's tolerances).
    Solved,
    /// Stopped unsolved: the search proved its result first, or the time limit came.
    Abandoned,
    /// Not run (`never`; or `auto` on one core, on a model too large, or in an engine without
    /// an LP).
    #[default]
    Skipped,
    /// clarabel ended without a bound (numerical trouble); `lp_note` says how.
    Failed,
}

/// Held and Karp's 1-tree bound of a stage without caps ([`crate::algo::one_tree`]): computed
/// before the branch and cut of the reduced engine in a solve with a time limit, it bounds the
/// stage when the search stops before its root LP is done.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OneTreeReport {
    /// Every tour of the stage costs at least this much.
    pub bound: f64,
    /// 1-trees the subgradient ascent solved.
    pub iterations: usize,
    /// Wall-clock seconds of the ascent (included in the stage's).
    pub seconds: f64,
}

/// The first tour of a stage without caps (the reduced engine's local search on the terminal
/// pairs' least costs), before any LP: where the branch and cut's incumbent starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FirstTourReport {
    /// The tour's objective value.
    pub objective: f64,
    /// Wall-clock seconds from the stage's start to the tour (included in the stage's).
    pub seconds: f64,
}

/// One solved stage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageReport {
    /// The stage's name (`distance`, `preference`, `distance-at-preference`, `probe`, ...).
    pub name: String,
    /// What the stage minimises (none for the probe stage).
    pub minimise: Option<StageObjective>,
    /// The caps it is subject to.
    pub caps: Vec<Cap>,
    /// How it ended.
    pub status: StageStatus,
    /// Objective value of the stage's best solution.
    pub objective: Option<f64>,
    /// Best proven lower bound from the solver (HiGHS's dual bound, the branch and cut's or the
    /// 1-tree bound, whichever is higher; the exact value for dp).
    pub dual_bound: Option<f64>,
    /// Relative gap between the objective and the dual bound.
    pub mip_gap: Option<f64>,
    /// The LP relaxation's optimum (clarabel), when `lp_status` is solved.
    pub lp_bound: Option<f64>,
    /// How the LP relaxation ended.
    pub lp_status: LpBoundStatus,
    /// Why it was skipped, abandoned or failed.
    pub lp_note: Option<String>,
    /// Time the LP relaxation ran (beside the search in `auto`; after it, and included in
    /// `seconds`, in `always`).
    pub lp_seconds: Option<f64>,
    /// Cut rounds solved (cut-round connectivity only).
    pub cut_rounds: Option<usize>,
    /// Branch-and-cut nodes (reduced engine).
    pub nodes: Option<usize>,
    /// Columns of the stage's model (MILP engines).
    pub columns: Option<usize>,
    /// Rows of the stage's model (MILP engines).
    pub rows: Option<usize>,
    /// Pieces left out by the previous stage's root LP bound (reduced engine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub excluded_pieces: Option<usize>,
    /// The 1-tree bound of a stage without caps (reduced engine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub one_tree: Option<OneTreeReport>,
    /// The local search's first tour of a stage without caps (reduced engine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_tour: Option<FirstTourReport>,
    /// The branch and cut's root LP bound, every root cut in it (reduced engine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub root_bound: Option<f64>,
    /// Whether the stage's optimum is certified by a safe bound (reduced engine's branch and
    /// cut, when optimal; [`crate::planning::solvers::safe_bound`]).
    pub certification: Option<Certification>,
    /// Wall-clock seconds of the stage.
    pub seconds: f64,
}

impl From<MilpStatus> for StageStatus {
    fn from(s: MilpStatus) -> Self {
        match s {
            MilpStatus::Optimal => StageStatus::Optimal,
            MilpStatus::TimeLimit => StageStatus::TimeLimit,
            MilpStatus::MemoryLimit => StageStatus::MemoryLimit,
            MilpStatus::Infeasible => StageStatus::Infeasible,
        }
    }
}

impl StageReport {
    /// A report for a stage that minimises `objective` subject to `caps`.
    pub fn for_stage(name: &str, objective: StageObjective, caps: &[Cap]) -> Self {
        let mut r = Self::new(name);
        r.minimise = Some(objective);
        r.caps = caps.to_vec();
        r
    }

    /// An empty report for a stage called `name`.
    pub fn new(name: &str) -> Self {
        Self {
            name: name.into(),
            minimise: None,
            caps: Vec::new(),
            status: StageStatus::Optimal,
            objective: None,
            dual_bound: None,
            mip_gap: None,
            lp_bound: None,
            lp_status: LpBoundStatus::Skipped,
            lp_note: None,
            lp_seconds: None,
            cut_rounds: None,
            nodes: None,
            columns: None,
            rows: None,
            excluded_pieces: None,
            one_tree: None,
            first_tour: None,
            root_bound: None,
            certification: None,
            seconds: 0.0,
        }
    }
}

/// Everything a solve returns.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// The overall outcome.
    pub status: SolveStatus,
    /// The objective asked for.
    pub objective_kind: Objective,
    /// The engine that ran (what `auto` resolved to).
    pub engine: Engine,
    /// The validated plan, if any.
    pub plan: Option<Plan>,
    /// Value of the last stage's objective for the plan.
    pub objective: Option<f64>,
    /// The best proven lower bound on the last stage's objective: the objective itself when
    /// proven optimal, else the better of the search's dual bound and the LP bound.
    pub lower_bound: Option<f64>,
    /// The LP relaxation bound of the plan's stage (clarabel): value, status and time.
    pub lp_bound: LpBoundSummary,
    /// One report per stage, in order.
    pub stages: Vec<StageReport>,
    /// Why the mission is infeasible, when it is.
    pub infeasible_reason: Option<String>,
    /// Remarks for the reader (e.g. why `auto` chose its engine).
    pub notes: Vec<String>,
    /// Time spent on the terminal reduction (Pareto engine), included in `solve_seconds`.
    pub reduction_seconds: Option<f64>,
    /// Pareto searches taken from a [`crate::planning::PieceCache`] (replanning).
    pub reused_searches: Option<usize>,
    /// Wall-clock seconds of the whole solve.
    pub solve_seconds: f64,
}

/// The LP relaxation bound of a solve, as its own field: [`StageReport`]'s `lp_*` of the
/// plan's stage.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct LpBoundSummary {
    /// How it ended.
    pub status: LpBoundStatus,
    /// Its value, when solved.
    pub value: Option<f64>,
    /// Seconds it ran.
    pub seconds: Option<f64>,
    /// Why it was skipped, abandoned or failed.
    pub note: Option<String>,
}

impl LpBoundSummary {
    /// The summary of `stage`'s LP bound.
    pub fn of(stage: &StageReport) -> Self {
        Self {
            status: stage.lp_status,
            value: stage.lp_bound,
            seconds: stage.lp_seconds,
            note: stage.lp_note.clone(),
        }
    }
}

impl SolveReport {
    /// An infeasible report with nothing solved yet, for `objective` on `engine`.
    pub fn new(objective: Objective, engine: Engine) -> Self {
        SolveReport {
            status: SolveStatus::Infeasible,
            objective_kind: objective,
            engine,
            plan: None,
            objective: None,
            lower_bound: None,
            lp_bound: LpBoundSummary::default(),
            stages: Vec::new(),
            infeasible_reason: None,
            notes: Vec::new(),
            reduction_seconds: None,
            reused_searches: None,
            solve_seconds: 0.0,
        }
    }

    /// Whether the optimum is certified: proven optimal, and every stage's optimum proven by a
    /// bound computed in safe arithmetic from its LP's duals (so far only the reduced
    /// engine's branch and cut computes one).
    pub fn certified(&self) -> bool {
        self.status == SolveStatus::Optimal
            && !self.stages.is_empty()
            && self
                .stages
                .iter()
                .filter(|s| s.status != StageStatus::Heuristic)
                .all(|s| s.certification.as_ref().is_some_and(|c| c.certified))
    }

    /// The last stage's certified bound, when the optimum is certified.
    pub fn certified_bound(&self) -> Option<f64> {
        if !self.certified() {
            return None;
        }
        self.stages
            .iter()
            .rev()
            .find(|s| s.status != StageStatus::Heuristic)
            .and_then(|s| s.certification.as_ref()?.bound)
    }

    /// Relative gap between the objective and the best proven bound: `(objective -
    /// lower_bound) / |objective|`; 0 for a proven optimum.
    pub fn gap(&self) -> Option<f64> {
        let (o, b) = (self.objective?, self.lower_bound?);
        Some(if o.abs() < 1e-12 {
            (o - b).max(0.0)
        } else {
            ((o - b) / o.abs()).max(0.0)
        })
    }

    /// The JSON view (labels instead of node ids). On a graph with parallel edges, `via`
    /// names the subdividing nodes the walk passes ([`Graph::walk_via`]).
    pub fn to_json(&self, graph: &Graph) -> serde_json::Value {
        let mut json = serde_json::json!({
            "status": self.status,
            "objective_kind": self.objective_kind,
            "engine": self.engine,
            "objective": self.objective,
            "distance": self.plan.as_ref().map(|p| p.distance),
            "preference": self.plan.as_ref().map(|p| p.preference),
            "walk": self.plan.as_ref().map(|p| p.labels(graph)),
            "lower_bound": self.lower_bound,
            "gap": self.gap(),
            "certified": self.certified(),
            "certified_bound": self.certified_bound(),
            "lp_bound": self.lp_bound,
            "solve_seconds": self.solve_seconds,
            "reduction_seconds": self.reduction_seconds,
            "reused_searches": self.reused_searches,
            "stages": self.stages,
            "infeasible_reason": self.infeasible_reason,
            "notes": self.notes,
        });
        if graph.has_subdivisions() {
            json["via"] = serde_json::json!(self.plan.as_ref().map(|p| graph.walk_via(&p.walk)));
        }
        json
    }
}

impl SolveReport {
    /// A short human-readable summary.
    pub fn summary(&self, graph: &Graph) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let status = match self.status {
            SolveStatus::Optimal => "optimal (proven)",
            SolveStatus::TimeLimit => "time limit reached (best incumbent, not proven optimal)",
            SolveStatus::MemoryLimit => "memory limit reached (best incumbent, not proven optimal)",
            SolveStatus::Infeasible => "infeasible",
            SolveStatus::Interrupted => "interrupted (best incumbent, not proven optimal)",
        };
        let _ = writeln!(s, "status: {status}");
        let _ = writeln!(
            s,
            "objective: {:?}, engine: {:?}",
            self.objective_kind, self.engine
        );
        if let Some(reason) = &self.infeasible_reason {
            let _ = writeln!(s, "reason: {reason}");
        }
        match &self.plan {
            Some(p) => {
                let _ = writeln!(s, "distance: {}", number(p.distance));
                let _ = writeln!(s, "preference: {}", number(p.preference));
                let labels = p.labels(graph);
                let shown = if labels.len() > 40 {
                    format!(
                        "{} ... {}",
                        labels[..20].join(" -> "),
                        labels[labels.len() - 5..].join(" -> ")
                    )
                } else {
                    labels.join(" -> ")
                };
                let _ = writeln!(s, "walk ({} steps): {shown}", labels.len() - 1);
            }
            None if self.status != SolveStatus::Infeasible => {
                let _ = writeln!(s, "no incumbent walk was found");
            }
            None => {}
        }
        if let (Some(lb), Some(gap)) = (self.lower_bound, self.gap()) {
            let _ = writeln!(
                s,
                "proven lower bound: {} (gap {:.3} %)",
                number(lb),
                100.0 * gap
            );
        }
        if let Some(b) = self.certified_bound() {
            let _ = writeln!(s, "certified: the safe bound {} proves it", number(b));
        }
        let lp = &self.lp_bound;
        if lp.status != LpBoundStatus::Skipped || lp.note.is_some() {
            let _ = writeln!(
                s,
                "LP relaxation bound: {} ({}{})",
                optional(lp.value),
                format!("{:?}", lp.status).to_lowercase(),
                lp.note.as_ref().map_or(String::new(), |n| format!(": {n}"))
            );
        }
        for st in &self.stages {
            let _ = writeln!(
                s,
                "  stage {:<24} {:<10} objective {:<14} dual bound {:<14} LP {:<14} {:.3} s",
                st.name,
                format!("{:?}", st.status).to_lowercase(),
                optional(st.objective),
                optional(st.dual_bound),
                optional(st.lp_bound),
                st.seconds
            );
        }
        for n in &self.notes {
            let _ = writeln!(s, "note: {n}");
        }
        let _ = writeln!(s, "solve time: {:.3} s", self.solve_seconds);
        s
    }
}
