//! The decision a decision-focused learner is trained through: the least-preference walk within
//! a distance budget, `w*(c) = argmin { c . w : w a walk of the mission, distance(w) <= (1 +
//! eps) D* }`, as edge-use counts.
//!
//! The feasible set does not depend on the costs `c` (the budget is on the known distance, `D*`
//! the mission's shortest walk), so `c . w*(c)` is linear in `c` over a fixed set of walks, as
//! SPO+ (Elmachtoub and Grigas 2022) and the perturbed optimisers (Berthet et al. 2020) need.
//! It is the trade-off curves' decision at budget `eps` ([`crate::experiments::tradeoff`]),
//! solved by the same exact engine: the Pareto DP's front within the budget, its point of least
//! preference (ties: least distance). Every walk is checked by the independent validator.
//!
//! Costs must be non-negative: walks may revisit edges, so a negative edge would be driven back
//! and forth until the budget is spent, which the engines do not model. The losses say how they
//! keep their costs non-negative ([`super::spo_plus`], [`super::pfyl`]).

use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::graph::{EdgeId, Graph};
use crate::mission::Mission;
use crate::planning::engines::pareto_dp::front_within;
use crate::planning::engines::pareto_solve::complete;
use crate::planning::engines::scalar_dp::scalar_dp;
use crate::planning::front::Bounds;
use crate::planning::model::formulation::with_slack;
use crate::planning::reduction::lex_trees::LexTrees;
use crate::planning::settings::default_memory_limit;
use crate::planning::validation::{validate, Requirements};
use crate::planning::Objective;
use std::sync::Arc;

/// One mission's budget decision: the graph (its distances), the mission and the cap.
#[derive(Debug, Clone)]
pub struct DecisionProblem {
    graph: Arc<Graph>,
    mission: Mission,
    shortest: f64,
    cap: f64,
}

/// The decision under one cost vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// How many times the walk uses each edge (edge order).
    pub uses: Vec<f64>,
    /// `c . uses`: the walk's cost.
    pub objective: f64,
    /// The walk's distance, metres.
    pub distance: f64,
}

/// `graph` with what a decision reads only: its nodes, edges, distances and zero
/// preferences (no attributes or shapes, so that a solve's copy is cheap). Share it between
/// the problems on one map.
pub fn bare(graph: &Graph) -> Arc<Graph> {
    let mut g = graph.clone();
    for e in g.edge_ids().collect::<Vec<_>>() {
        let edge = g.edge_mut(e);
        edge.preference = Some(0.0);
        edge.attributes.clear();
        edge.geometry.clear();
    }
    Arc::new(g)
}

/// The decision problem of every instance of `set` at `budget`, in instance order (the
/// problems on one map share its [`bare`] graph), built on every core: each solves for its
/// shortest distance.
pub fn problems_of(
    set: &super::decision_data::DecisionSet,
    budget: f64,
) -> Result<Vec<DecisionProblem>> {
    use rayon::prelude::*;
    let graphs: Vec<Arc<Graph>> = set.maps.iter().map(|(_, g)| bare(g)).collect();
    set.instances
        .par_iter()
        .map(|i| DecisionProblem::new(graphs[i.map].clone(), i.mission.clone(), budget))
        .collect()
}

impl DecisionProblem {
    /// The decision of `mission` on `graph` (from [`bare`]) within `(1 + budget)` times its
    /// shortest distance. An error when no walk reaches every mandatory node or `budget` is
    /// not in `[0, 10]`.
    pub fn new(graph: Arc<Graph>, mission: Mission, budget: f64) -> Result<Self> {
        if !(0.0..=10.0).contains(&budget) {
            return Err(Error::setting(
                "budget",
                format!("{budget} is not a distance budget in [0, 10]"),
            ));
        }
        let shortest = scalar_dp(&graph, &mission, Objective::Distance)?
            .map(|a| a.distance)
            .ok_or_else(|| Error::setting("mission", "no walk visits every mandatory node"))?;
        Ok(Self {
            cap: with_slack((1.0 + budget) * shortest),
            graph,
            mission,
            shortest,
        })
    }

    /// Edges of the graph: the length of a cost vector.
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// The mission's shortest distance `D*`.
    pub fn shortest(&self) -> f64 {
        self.shortest
    }

    /// The graph the decision is taken on.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// `w*(costs)`: the least-cost walk within the budget. Costs are per edge (edge order),
    /// finite and non-negative; the edges that subdivide a parallel edge cost nothing.
    pub fn solve(&self, costs: &[f64]) -> Result<Decision> {
        if costs.len() != self.edge_count() {
            return Err(Error::setting(
                "costs",
                format!(
                    "{} costs for a graph of {} edges",
                    costs.len(),
                    self.edge_count()
                ),
            ));
        }
        if let Some(bad) = costs.iter().find(|c| !(c.is_finite() && **c >= 0.0)) {
            return Err(Error::setting(
                "costs",
                format!("{bad} is not a finite, non-negative edge cost"),
            ));
        }
        let mut g = Graph::clone(&self.graph);
        for (i, &c) in costs.iter().enumerate() {
            g.edge_mut(EdgeId::new(i)).preference = Some(c);
        }
        g.zero_connectors();
        let limit = default_memory_limit();
        let lex = LexTrees::new(&g, &self.mission);
        let bounds = Bounds {
            distance: self.cap,
            preference: f64::INFINITY,
        };
        let outcome = front_within(&g, &self.mission, &lex, bounds, limit, Until::never())?;
        let front = complete(outcome, limit, Bounds::NONE)?;
        // Points by increasing distance, so strictly decreasing preference: the last within the
        // cap is the least preference, at the least distance for it.
        let point = front
            .points
            .iter()
            .rev()
            .find(|p| p.distance <= self.cap)
            .ok_or_else(|| Error::Internal("the shortest walk is within every budget".into()))?;
        validate(
            &g,
            &self.mission,
            &point.walk,
            Some((point.distance, point.preference)),
            &Requirements {
                distance_cap: Some(self.cap),
                ..Requirements::default()
            },
        )
        .map_err(Error::Validation)?;
        let mut uses = vec![0.0; self.edge_count()];
        for pair in point.walk.windows(2) {
            let e = g
                .find_edge(pair[0], pair[1])
                .ok_or_else(|| Error::Internal("a validated walk uses edges".into()))?;
            uses[e.index()] += 1.0;
        }
        Ok(Decision {
            objective: dot(costs, &uses),
            uses,
            distance: point.distance,
        })
    }
}

/// `a . b`.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
