//! Online replanning: during a mission, edges turn out impassable or costlier, and new
//! mandatory nodes appear; plan again from the current node.
//!
//! The new plan is computed from scratch on the changed graph (with the Pareto engine this
//! takes milliseconds on terrain graphs of a few hundred nodes); precomputed Pareto pieces are
//! not reused yet.

use super::report::SolveReport;
use super::settings::SolveSettings;
use super::solve::solve;
use crate::error::{Error, Result};
use crate::graph::{Edge, Graph, GraphBuilder, NodeId};
use crate::mission::Mission;

/// What changed since the plan was made.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Changes {
    /// Edges (by their endpoints' labels) that can no longer be used.
    pub blocked: Vec<(String, String)>,
    /// New preference costs for edges.
    pub recost: Vec<((String, String), f64)>,
    /// Mandatory nodes added.
    pub new_mandatory: Vec<String>,
}

/// A replanning request: where the vehicle is, what it has visited, where it must end.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanRequest {
    pub current: String,
    pub end: String,
    pub mandatory: Vec<String>,
    pub visited: Vec<String>,
    pub changes: Changes,
}

/// The changed graph, the remaining mission, and its plan.
pub struct Replanned {
    pub graph: Graph,
    pub mission: Mission,
    pub report: SolveReport,
}

fn edge_of(graph: &Graph, (u, v): &(String, String)) -> Result<crate::graph::EdgeId> {
    let find = |l: &str| {
        graph
            .find(l)
            .ok_or_else(|| Error::InvalidMission(format!("node '{l}' is not in the graph")))
    };
    let (a, b) = (find(u)?, find(v)?);
    graph
        .find_edge(a, b)
        .ok_or_else(|| Error::InvalidMission(format!("there is no edge {u}-{v}")))
}

/// Applies the changes and plans the rest of the mission.
pub fn replan(
    graph: &Graph,
    request: &ReplanRequest,
    settings: &SolveSettings,
) -> Result<Replanned> {
    let mut blocked = vec![false; graph.edge_count()];
    for pair in &request.changes.blocked {
        blocked[edge_of(graph, pair)?.index()] = true;
    }
    let mut recost: Vec<Option<f64>> = vec![None; graph.edge_count()];
    for (pair, p) in &request.changes.recost {
        if !(p.is_finite() && *p >= 0.0) {
            return Err(Error::InvalidSetting(format!(
                "new preference of {}-{} must be finite and >= 0, got {p}",
                pair.0, pair.1
            )));
        }
        recost[edge_of(graph, pair)?.index()] = Some(*p);
    }
    // The same nodes in the same order; the kept edges in their order.
    let mut b = GraphBuilder::new();
    for v in graph.node_ids() {
        let n = graph.node(v);
        b.add_node(&n.label, n.coords)
            .map_err(Error::InvalidGraph)?;
    }
    for e in graph.edge_ids().filter(|e| !blocked[e.index()]) {
        let (u, v) = graph.endpoints(e);
        let mut edge: Edge = graph.edge(e).clone();
        if let Some(p) = recost[e.index()] {
            edge.preference = Some(p);
        }
        b.add_edge(u, v, edge).map_err(Error::InvalidGraph)?;
    }
    let changed = b.build();
    let find = |l: &String| {
        changed
            .find(l)
            .ok_or_else(|| Error::InvalidMission(format!("node '{l}' is not in the graph")))
    };
    let visited: Vec<NodeId> = request.visited.iter().map(find).collect::<Result<_>>()?;
    let remaining: Vec<NodeId> = request
        .mandatory
        .iter()
        .chain(&request.changes.new_mandatory)
        .map(find)
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .filter(|v| !visited.contains(v))
        .collect();
    let mission = Mission::new(find(&request.current)?, find(&request.end)?, remaining);
    let report = solve(&changed, &mission, settings)?;
    Ok(Replanned {
        graph: changed,
        mission,
        report,
    })
}
