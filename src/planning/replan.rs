//! Online replanning: during a mission, edges turn out impassable or costlier, and new
//! mandatory nodes appear; plan again from the current node.
//!
//! A [`Replanner`] keeps the Pareto searches of the engines on pieces (`dp`, `reduced`) in a
//! [`PieceCache`] from plan to plan: after edges are blocked or made costlier, a search is
//! reused wherever none of its Pareto pieces to the terminals crosses a changed edge (see
//! `planning/reduction/pieces.rs` for why that is exact); an edge made cheaper empties the cache.
//! The full-graph MILP (with a pass limit) reuses nothing.

use super::reduction::pieces::PieceCache;
use super::report::SolveReport;
use super::settings::{CheckedSettings, SolveSettings};
use super::solve::solve_cached;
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

impl Changes {
    /// Parses an edge written `U:V` (node labels).
    ///
    /// ```
    /// use agvplan::planning::Changes;
    /// assert_eq!(Changes::parse_edge("w3:w179").unwrap(), ("w3".into(), "w179".into()));
    /// assert!(Changes::parse_edge("w3").is_err());
    /// ```
    pub fn parse_edge(text: &str) -> Result<(String, String)> {
        match text.split_once(':') {
            Some((u, v)) if !u.trim().is_empty() && !v.trim().is_empty() => {
                Ok((u.trim().to_string(), v.trim().to_string()))
            }
            _ => Err(Error::setting(
                "block",
                format!("edge '{text}' must be written U:V"),
            )),
        }
    }

    /// Parses a new preference written `U:V=COST`.
    ///
    /// ```
    /// use agvplan::planning::Changes;
    /// let ((u, v), cost) = Changes::parse_recost("a:b=2.5").unwrap();
    /// assert_eq!((u.as_str(), v.as_str(), cost), ("a", "b", 2.5));
    /// assert!(Changes::parse_recost("a:b=x").is_err());
    /// ```
    pub fn parse_recost(text: &str) -> Result<((String, String), f64)> {
        let bad = |why: &str| Error::setting("recost", format!("'{text}' {why}"));
        let (edge, cost) = text
            .split_once('=')
            .ok_or_else(|| bad("must be written U:V=COST"))?;
        let cost: f64 = cost
            .trim()
            .parse()
            .map_err(|_| bad("has a COST that is not a number"))?;
        let edge = Self::parse_edge(edge).map_err(|_| bad("must be written U:V=COST"))?;
        Ok((edge, cost))
    }
}

/// A replanning request: where the vehicle is, what it has visited, where it must end.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanRequest {
    /// Where the vehicle is now.
    pub current: String,
    /// Where the mission ends.
    pub end: String,
    /// The mission's mandatory nodes (visited or not).
    pub mandatory: Vec<String>,
    /// Mandatory nodes already visited.
    pub visited: Vec<String>,
    /// What changed.
    pub changes: Changes,
}

/// The changed graph, the remaining mission, and its plan.
pub struct Replanned {
    /// The graph with the changes applied.
    pub graph: Graph,
    /// The remaining mission: from the current node through the unvisited mandatory nodes.
    pub mission: Mission,
    /// Its plan.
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

/// Plans and replans on one graph, keeping reusable work between plans.
pub struct Replanner {
    graph: Graph,
    settings: CheckedSettings,
    cache: PieceCache,
}

impl Replanner {
    /// A replanner on `graph` with `settings` (checked here).
    pub fn new(graph: Graph, settings: &SolveSettings) -> Result<Self> {
        Ok(Self {
            graph,
            settings: settings.check()?,
            cache: PieceCache::new(),
        })
    }

    /// The graph with every change applied so far.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// Plans a mission on the current graph, keeping its searches.
    pub fn plan(&mut self, mission: &Mission) -> Result<SolveReport> {
        solve_cached(&self.graph, mission, &self.settings, Some(&mut self.cache))
    }

    /// Applies the changes and plans the rest of the mission, reusing what is still valid.
    pub fn replan(&mut self, request: &ReplanRequest) -> Result<(Mission, SolveReport)> {
        let changed = apply_changes(&self.graph, &request.changes)?;
        if changed.cheaper {
            self.cache.cheaper();
        } else {
            self.cache.costlier(&changed.costlier);
        }
        self.graph = changed.graph;
        let mission = remaining_mission(&self.graph, request)?;
        let report = self.plan(&mission)?;
        Ok((mission, report))
    }
}

/// Applies the changes and plans the rest of the mission from scratch.
pub fn replan(
    graph: &Graph,
    request: &ReplanRequest,
    settings: &SolveSettings,
) -> Result<Replanned> {
    let mut planner = Replanner::new(graph.clone(), settings)?;
    let (mission, report) = planner.replan(request)?;
    Ok(Replanned {
        graph: planner.graph,
        mission,
        report,
    })
}

/// A graph after changes: the same nodes in the same order, the kept edges in their order.
struct Changed {
    graph: Graph,
    /// Node pairs of the edges removed or made costlier.
    costlier: Vec<(NodeId, NodeId)>,
    /// Whether some edge was made cheaper.
    cheaper: bool,
}

fn apply_changes(graph: &Graph, changes: &Changes) -> Result<Changed> {
    let mut blocked = vec![false; graph.edge_count()];
    let mut costlier = Vec::new();
    for pair in &changes.blocked {
        let e = edge_of(graph, pair)?;
        blocked[e.index()] = true;
        costlier.push(graph.endpoints(e));
    }
    let mut recost: Vec<Option<f64>> = vec![None; graph.edge_count()];
    let mut cheaper = false;
    for (pair, p) in &changes.recost {
        if !(p.is_finite() && *p >= 0.0) {
            return Err(Error::setting(
                "recost",
                format!(
                    "new preference of {}-{} must be finite and >= 0, got {p}",
                    pair.0, pair.1
                ),
            ));
        }
        let e = edge_of(graph, pair)?;
        recost[e.index()] = Some(*p);
        let old = graph.preference(e);
        if *p > old {
            costlier.push(graph.endpoints(e));
        } else if *p < old {
            cheaper = true;
        }
    }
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
    Ok(Changed {
        graph: b.build(),
        costlier,
        cheaper,
    })
}

/// The mission from the current node: the mandatory nodes and the new ones, less those
/// visited.
fn remaining_mission(changed: &Graph, request: &ReplanRequest) -> Result<Mission> {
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
    Ok(Mission::new(
        find(&request.current)?,
        find(&request.end)?,
        remaining,
    ))
}
