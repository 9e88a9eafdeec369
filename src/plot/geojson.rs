//! GeoJSON documents of plans and fronts (RFC 7946), built from [`crate::io::geojson`]: what
//! `--geojson` writes on `solve`, `replan`, `pareto` and `terrain`.

use crate::error::Result;
use crate::graph::Graph;
use crate::io::geojson::{collection, GeoGraph};
use crate::io::json::GraphDocument;
use crate::mission::Mission;
use crate::planning::front::MarkedFront;
use crate::planning::report::Plan;
use serde_json::json;

/// A planned walk: the walk line (distance, preference, each step's risk), its start, end and
/// mandatory points, then the graph's edges.
pub fn plan_geojson(
    doc: &GraphDocument,
    graph: &Graph,
    mission: &Mission,
    plan: &Plan,
    status: &str,
) -> Result<String> {
    let geo = GeoGraph::new(doc, graph)?;
    let mut features = vec![geo.walk_feature(
        &plan.walk,
        json!({
            "role": "walk",
            "status": status,
            "distance": plan.distance,
            "preference": plan.preference,
        }),
    )?];
    features.extend(geo.stop_features(mission));
    features.extend(geo.edge_features());
    Ok(collection(features))
}

/// A Pareto front: one walk feature per point (index, distance, preference, and which of
/// shortest, lex and probe it is), then the mission's points.
pub fn front_geojson(
    doc: &GraphDocument,
    graph: &Graph,
    mission: &Mission,
    marked: &MarkedFront,
) -> Result<String> {
    let geo = GeoGraph::new(doc, graph)?;
    let (shortest, lex, probe) = (marked.shortest(), marked.lex(), marked.probe());
    let mut features = Vec::new();
    for (i, p) in marked.front.points.iter().enumerate() {
        let marks: Vec<&str> = [("shortest", shortest), ("lex", lex), ("probe", probe)]
            .into_iter()
            .filter(|(_, q)| std::ptr::eq(*q, p))
            .map(|(name, _)| name)
            .collect();
        features.push(geo.walk_feature(
            &p.walk,
            json!({
                "role": "front-point",
                "index": i,
                "distance": p.distance,
                "preference": p.preference,
                "marks": marks,
            }),
        )?);
    }
    features.extend(geo.stop_features(mission));
    Ok(collection(features))
}

/// A graph: its edges and nodes.
pub fn graph_geojson(doc: &GraphDocument) -> Result<String> {
    let geo = GeoGraph::new(doc, &doc.graph)?;
    let mut features = geo.edge_features();
    features.extend(geo.node_features());
    Ok(collection(features))
}
