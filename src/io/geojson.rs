//! GeoJSON output (RFC 7946: WGS84 longitude and latitude): a planned walk with its stops, a
//! Pareto front as one feature per point, and a graph's edges, for QGIS, geojson.io or a
//! browser. Needs a graph with a geographic reference (from a georeferenced DEM or
//! OpenStreetMap); other graphs (TSPLIB, procedural terrain) get a clear error.

use super::json::GraphDocument;
use crate::error::{Error, Result};
use crate::geo::Georeference;
use crate::graph::{EdgeId, Graph, NodeId};
use crate::mission::Mission;
use serde_json::{json, Value};

/// Decimal places of written coordinates: 1e-7 degrees, about a centimetre.
const DECIMALS: f64 = 1e7;

/// A graph with its geographic reference, ready to be written as GeoJSON.
pub struct GeoGraph<'a> {
    graph: &'a Graph,
    georef: Georeference,
}

impl<'a> GeoGraph<'a> {
    /// The graph of `doc` on `graph` (the same nodes and edges, perhaps with other
    /// preferences); an error if the document has no geographic reference.
    pub fn new(doc: &GraphDocument, graph: &'a Graph) -> Result<Self> {
        let georef = Georeference::from_metadata(&doc.metadata)?.ok_or_else(|| {
            Error::setting(
                "geojson",
                "this graph has no geographic reference (a TSPLIB, edge-list or procedural graph): GeoJSON needs a graph built from a georeferenced DEM or from OpenStreetMap",
            )
        })?;
        if graph.node_ids().any(|v| graph.node(v).coords.is_none()) {
            return Err(Error::setting(
                "geojson",
                "every node needs coordinates for GeoJSON",
            ));
        }
        Ok(Self { graph, georef })
    }

    /// Longitude and latitude of a local point, rounded to [`DECIMALS`].
    fn lon_lat(&self, x: f64, y: f64) -> [f64; 2] {
        let (lon, lat) = self.georef.to_lon_lat(x, y);
        [
            (lon * DECIMALS).round() / DECIMALS,
            (lat * DECIMALS).round() / DECIMALS,
        ]
    }

    fn node_position(&self, v: NodeId) -> [f64; 2] {
        let c = self.graph.node(v).coords.expect("checked in new");
        self.lon_lat(c[0], c[1])
    }

    /// The positions along an edge traversed from `from`: endpoints and shape.
    fn edge_line(&self, e: EdgeId, from: NodeId) -> Vec<[f64; 2]> {
        let (a, b) = self.graph.endpoints(e);
        let mut line = vec![self.node_position(a)];
        line.extend(
            self.graph
                .edge(e)
                .geometry
                .iter()
                .map(|p| self.lon_lat(p[0], p[1])),
        );
        line.push(self.node_position(b));
        if from != a {
            line.reverse();
        }
        line
    }

    /// The line of a walk, through every edge's shape.
    pub fn walk_line(&self, walk: &[NodeId]) -> Result<Vec<[f64; 2]>> {
        let mut line = vec![self.node_position(walk[0])];
        for pair in walk.windows(2) {
            let e = self.graph.find_edge(pair[0], pair[1]).ok_or_else(|| {
                Error::Internal(format!(
                    "walk step {}-{} is not an edge",
                    self.graph.label(pair[0]),
                    self.graph.label(pair[1])
                ))
            })?;
            line.extend(self.edge_line(e, pair[0]).into_iter().skip(1));
        }
        Ok(line)
    }

    /// The walk as a feature: its line, distance, preference and each step with its risk (the
    /// edge's preference cost: with the default `--cost expected`, the probability of a
    /// take-over on it).
    pub fn walk_feature(&self, walk: &[NodeId], properties: Value) -> Result<Value> {
        let steps: Vec<Value> = walk
            .windows(2)
            .filter_map(|p| {
                let e = self.graph.find_edge(p[0], p[1])?;
                let edge = self.graph.edge(e);
                Some(json!({
                    "edge": e.index(),
                    "from": self.graph.label(p[0]),
                    "to": self.graph.label(p[1]),
                    "distance": edge.distance,
                    "risk": edge.preference,
                }))
            })
            .collect();
        let mut props = properties;
        props["steps"] = Value::Array(steps);
        props["labels"] = json!(self.graph.walk_labels(walk));
        Ok(json!({
            "type": "Feature",
            "geometry": { "type": "LineString", "coordinates": self.walk_line(walk)? },
            "properties": props,
        }))
    }

    /// Point features for the start, the end and each mandatory node.
    pub fn stop_features(&self, mission: &Mission) -> Vec<Value> {
        let point = |v: NodeId, role: &str| {
            json!({
                "type": "Feature",
                "geometry": { "type": "Point", "coordinates": self.node_position(v) },
                "properties": { "role": role, "label": self.graph.label(v) },
            })
        };
        let mut out = vec![point(mission.start, "start"), point(mission.end, "end")];
        out.extend(mission.mandatory.iter().map(|&m| point(m, "mandatory")));
        out
    }

    /// Every edge as a line feature with its distance, slope and preference.
    pub fn edge_features(&self) -> Vec<Value> {
        self.graph
            .edge_ids()
            .map(|e| {
                let (a, b) = self.graph.endpoints(e);
                let edge = self.graph.edge(e);
                json!({
                    "type": "Feature",
                    "geometry": { "type": "LineString", "coordinates": self.edge_line(e, a) },
                    "properties": {
                        "role": "edge",
                        "edge": e.index(),
                        "u": self.graph.label(a),
                        "v": self.graph.label(b),
                        "distance": edge.distance,
                        "max_slope": edge.max_slope,
                        "preference": edge.preference,
                    },
                })
            })
            .collect()
    }

    /// Every node as a point feature.
    pub fn node_features(&self) -> Vec<Value> {
        self.graph
            .node_ids()
            .map(|v| {
                json!({
                    "type": "Feature",
                    "geometry": { "type": "Point", "coordinates": self.node_position(v) },
                    "properties": { "role": "node", "label": self.graph.label(v),
                                    "elevation": self.graph.node(v).coords.map(|c| c[2]) },
                })
            })
            .collect()
    }
}

/// A feature collection, serialised with one feature a line.
pub fn collection(features: Vec<Value>) -> String {
    let mut out = String::from("{\"type\": \"FeatureCollection\", \"features\": [\n");
    for (i, f) in features.iter().enumerate() {
        if i > 0 {
            out.push_str(",\n");
        }
        out.push_str(&serde_json::to_string(f).expect("features serialise"));
    }
    out.push_str("\n]}\n");
    out
}
