//! ROS 2 Nav2 route graphs: the GeoJSON graph files of Nav2's Route Server. Nodes are `Point`
//! features with a unique integer `id` (and usually `frame`); edges are features with their
//! own `id`, `startid` and `endid`, an optional `cost`, `metadata` and `operations`, and a
//! `MultiLineString` geometry that may be empty. Coordinates are in the file's frame (metres in
//! `map`), or longitude and latitude when the file's `crs` is EPSG:4326.
//!
//! Nav2 edges are directed; agvplan's graphs are undirected. The reader merges the two
//! directions of a two-way edge into one edge (keeping both ids and costs as attributes; two
//! two-way edges between the same nodes are two edges, each arc paired with the reverse arc of
//! the nearest cost) and refuses a one-way edge with an error naming it. The writer writes each edge as two directed
//! edges, and a walk as the sequence of Nav2 node and edge ids it follows.

use super::json::GraphDocument;
use crate::error::{Error, Location, Result};
use crate::geo::{metres_per_degree, Crs, Georeference};
use crate::graph::{Edge, EdgeId, Graph, GraphBuilder, NodeId};
use serde_json::{json, Value};
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

/// The CRS written when the graph has none of its own (Nav2's sample graphs name it too).
pub const DEFAULT_CRS: &str = "urn:ogc:def:crs:EPSG::3857";

/// Metadata keys the reader sets.
const CRS_KEY: &str = "nav2_crs";
const FRAME_KEY: &str = "nav2_frame";

struct DirectedEdge {
    id: i64,
    from: i64,
    to: i64,
    cost: Option<f64>,
    line: Vec<[f64; 2]>,
    index: usize,
}

/// Parses a Nav2 route graph file.
pub fn parse(text: &str, file: Option<PathBuf>) -> Result<GraphDocument> {
    let whole = Location::new(file.clone(), None);
    let err = |m: String| Error::parse(whole.clone(), m);
    let root: Value = serde_json::from_str(text).map_err(|e| {
        Error::parse(
            Location::new(file.clone(), Some(e.line())),
            format!("invalid JSON: {e}"),
        )
    })?;
    if root.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
        return Err(err(
            "a Nav2 route graph is a GeoJSON FeatureCollection".into()
        ));
    }
    let crs_name = root
        .pointer("/crs/properties/name")
        .and_then(Value::as_str)
        .map(str::to_string);
    let geographic = crs_name.as_deref().is_some_and(|n| {
        n.ends_with("EPSG::4326") || n.ends_with("CRS84") || n.ends_with("EPSG:4326")
    });
    let features = root
        .get("features")
        .and_then(Value::as_array)
        .ok_or_else(|| err("no 'features' array".into()))?;
    let (nodes, edges, frame) = read_features(features, &err)?;
    if nodes.is_empty() {
        return Err(err("the file has no nodes".into()));
    }
    // The local frame: metres; longitude/latitude files are projected around their corner.
    let georef = geographic.then(|| local_frame(&nodes));
    let local = |p: [f64; 2]| match &georef {
        Some(g) => {
            let (x, y) = g.from_crs(p[0], p[1]);
            [x, y]
        }
        None => p,
    };
    let mut b = GraphBuilder::new();
    let mut by_id: HashMap<i64, (NodeId, [f64; 2])> = HashMap::new();
    for &(id, p) in &nodes {
        let q = local(p);
        let v = b
            .add_node(&id.to_string(), Some([q[0], q[1], 0.0]))
            .map_err(|m| err(format!("node {id}: {m}")))?;
        if by_id.insert(id, (v, q)).is_some() {
            return Err(err(format!("node id {id} is used twice")));
        }
    }
    // Pair the two directions of each edge.
    let mut pairs: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
    for (k, e) in edges.iter().enumerate() {
        for end in [e.from, e.to] {
            if !by_id.contains_key(&end) {
                return Err(err(format!(
                    "edge {} refers to node {end}, which is not in the file (feature {} of the file)",
                    e.id, e.index
                )));
            }
        }
        if e.from == e.to {
            return Err(err(format!(
                "edge {} is a loop on node {} (feature {} of the file)",
                e.id, e.from, e.index
            )));
        }
        pairs
            .entry((e.from.min(e.to), e.from.max(e.to)))
            .or_default()
            .push(k);
    }
    let mut order: Vec<(usize, Vec<usize>)> = pairs.into_values().map(|ks| (ks[0], ks)).collect();
    order.sort_unstable();
    for (_, ks) in order {
        // Each arc one way paired with one the other way: two tracks between the same nodes
        // are two edges (kept: the builder subdivides the second), each arc with the reverse
        // arc of the nearest cost.
        let a = edges[ks[0]].from;
        let (forward, mut back): (Vec<usize>, Vec<usize>) =
            ks.iter().partition(|&&k| edges[k].from == a);
        for &f in &forward {
            let first = &edges[f];
            let nearest = back.iter().enumerate().min_by(|(_, &x), (_, &y)| {
                let gap =
                    |k: usize| (edges[k].cost.unwrap_or(0.0) - first.cost.unwrap_or(0.0)).abs();
                gap(x).total_cmp(&gap(y))
            });
            let Some((at, _)) = nearest else {
                return Err(err(one_way(first)));
            };
            let rev = &edges[back.remove(at)];
            let (u, pu) = by_id[&first.from];
            let (v, pv) = by_id[&first.to];
            let edge = merged_edge(first, rev, pu, pv, &local);
            b.add_edge(u, v, edge).map_err(|m| {
                err(format!(
                    "edge {} ({} -> {}): {m}",
                    first.id, first.from, first.to
                ))
            })?;
        }
        if let Some(&k) = back.first() {
            return Err(err(one_way(&edges[k])));
        }
    }
    let mut doc = GraphDocument {
        name: root.get("name").and_then(Value::as_str).map(str::to_string),
        graph: b.build(),
        ..GraphDocument::default()
    };
    doc.metadata
        .insert(CRS_KEY.into(), crs_name.map_or(Value::Null, Value::from));
    if let Some(f) = frame {
        doc.metadata.insert(FRAME_KEY.into(), f.into());
    }
    if let Some(g) = georef {
        g.write_metadata(&mut doc.metadata);
    }
    Ok(doc)
}

/// The nodes, directed edges and first frame name of a route graph's features.
#[allow(clippy::type_complexity)]
fn read_features(
    features: &[Value],
    err: &dyn Fn(String) -> Error,
) -> Result<(Vec<(i64, [f64; 2])>, Vec<DirectedEdge>, Option<String>)> {
    let mut nodes: Vec<(i64, [f64; 2])> = Vec::new();
    let mut edges: Vec<DirectedEdge> = Vec::new();
    let mut frame = None;
    for (i, f) in features.iter().enumerate() {
        let at = |m: String| err(format!("feature {i}: {m}"));
        let props = f
            .get("properties")
            .ok_or_else(|| at("no properties".into()))?;
        let int = |k: &str| -> Result<Option<i64>> {
            match props.get(k) {
                None | Some(Value::Null) => Ok(None),
                Some(v) => v
                    .as_i64()
                    .map(Some)
                    .ok_or_else(|| at(format!("'{k}' must be an integer, got {v}"))),
            }
        };
        let id = int("id")?.ok_or_else(|| at("no integer 'id'".into()))?;
        let ends = (int("startid")?, int("endid")?);
        // From here on the messages lead with the feature's id, the file's position after.
        let at = |m: String| err(format!("{m} (feature {i} of the file)"));
        let kind = f.pointer("/geometry/type").and_then(Value::as_str);
        match ends {
            (Some(from), Some(to)) => {
                let cost = match props.get("cost") {
                    None | Some(Value::Null) => None,
                    Some(v) => Some(v.as_f64().filter(|c| c.is_finite()).ok_or_else(|| {
                        at(format!("edge {id}: 'cost' must be a number, got {v}"))
                    })?),
                };
                let line = match f.pointer("/geometry/coordinates") {
                    None | Some(Value::Null) => Vec::new(),
                    Some(c) => line_of(c, kind).map_err(|m| at(format!("edge {id}: {m}")))?,
                };
                edges.push(DirectedEdge {
                    id,
                    from,
                    to,
                    cost,
                    line,
                    index: i,
                });
            }
            (None, None) => {
                if kind != Some("Point") {
                    return Err(at(format!(
                        "node {id}: a node is a Point (an edge needs startid and endid)"
                    )));
                }
                let c = f
                    .pointer("/geometry/coordinates")
                    .ok_or_else(|| at(format!("node {id}: no coordinates")))?;
                let p = point_of(c).map_err(|m| at(format!("node {id}: {m}")))?;
                if frame.is_none() {
                    frame = props
                        .get("frame")
                        .and_then(Value::as_str)
                        .map(str::to_string);
                }
                nodes.push((id, p));
            }
            _ => return Err(at(format!("edge {id}: give both startid and endid"))),
        }
    }
    Ok((nodes, edges, frame))
}

/// The local metric frame of a longitude/latitude file: projected around its south-west
/// corner.
fn local_frame(nodes: &[(i64, [f64; 2])]) -> Georeference {
    let lon0 = nodes.iter().map(|n| n.1[0]).fold(f64::INFINITY, f64::min);
    let lat0 = nodes.iter().map(|n| n.1[1]).fold(f64::INFINITY, f64::min);
    let lat1 = nodes
        .iter()
        .map(|n| n.1[1])
        .fold(f64::NEG_INFINITY, f64::max);
    let (per_lat, per_lon) = metres_per_degree(0.5 * (lat0 + lat1));
    Georeference {
        crs: Crs::Geographic { epsg: 4326 },
        origin: [lon0, lat0],
        units_per_metre: [1.0 / per_lon, 1.0 / per_lat],
    }
}

/// The message for an arc without its reverse.
fn one_way(e: &DirectedEdge) -> String {
    format!(
        "edge {} ({} -> {}) is one-way: agvplan plans on two-way edges; add the reverse edge {} -> {} to the file, or remove this one",
        e.id, e.from, e.to, e.to, e.from
    )
}

/// The undirected edge of the two directions `first` and `rev` between nodes at `pu` and
/// `pv`: `first`'s shape (in the local frame by `local`), its length, and both ids and costs
/// as attributes.
fn merged_edge(
    first: &DirectedEdge,
    rev: &DirectedEdge,
    pu: [f64; 2],
    pv: [f64; 2],
    local: &dyn Fn([f64; 2]) -> [f64; 2],
) -> Edge {
    let shape: Vec<[f64; 2]> = first.line.iter().map(|&p| local(p)).collect();
    let mut path = vec![pu];
    let interior: Vec<[f64; 2]> = if shape.len() >= 2 {
        shape[1..shape.len() - 1].to_vec()
    } else {
        Vec::new()
    };
    path.extend(interior.iter().copied());
    path.push(pv);
    let distance: f64 = path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let mut edge = Edge {
        distance,
        geometry: interior,
        ..Edge::default()
    };
    edge.attributes
        .insert("nav2_id_forward".into(), first.id as f64);
    edge.attributes
        .insert("nav2_id_backward".into(), rev.id as f64);
    if let Some(c) = first.cost {
        edge.attributes.insert("nav2_cost_forward".into(), c);
    }
    if let Some(c) = rev.cost {
        edge.attributes.insert("nav2_cost_backward".into(), c);
    }
    edge
}

fn point_of(c: &Value) -> std::result::Result<[f64; 2], String> {
    let a = c.as_array().ok_or("coordinates must be an array")?;
    match (
        a.first().and_then(Value::as_f64),
        a.get(1).and_then(Value::as_f64),
    ) {
        (Some(x), Some(y)) if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => Err(format!("coordinates {c} are not two numbers")),
    }
}

fn line_of(c: &Value, kind: Option<&str>) -> std::result::Result<Vec<[f64; 2]>, String> {
    let a = c.as_array().ok_or("coordinates must be an array")?;
    let line = match kind {
        Some("MultiLineString") => match a.first() {
            None => return Ok(Vec::new()),
            Some(l) => l.as_array().ok_or("a MultiLineString holds lines")?,
        },
        Some("LineString") => a,
        other => {
            return Err(format!(
                "an edge's geometry is a MultiLineString or LineString, got {other:?}"
            ))
        }
    };
    line.iter().map(point_of).collect()
}

/// The Nav2 ids of a graph's nodes and directed edges: the ids read from a Nav2 file where
/// the graph has them, else node `i` gets id `i` and the arcs of edge `e` ids `n + 2e` and
/// `n + 2e + 1` (ids unique over nodes and edges, as in Nav2's samples).
pub struct Nav2Ids<'a> {
    graph: &'a Graph,
    numeric_labels: bool,
}

impl<'a> Nav2Ids<'a> {
    /// The ids of `graph`.
    pub fn new(graph: &'a Graph) -> Self {
        // A parallel edge's subdividing node is no node of the file: it does not count.
        let numeric_labels = graph
            .node_ids()
            .filter(|&v| !graph.is_subdivision(v))
            .all(|v| graph.label(v).parse::<i64>().is_ok())
            && graph.edge_ids().all(|e| {
                let a = &graph.edge(e).attributes;
                a.contains_key("nav2_id_forward") && a.contains_key("nav2_id_backward")
            });
        Self {
            graph,
            numeric_labels,
        }
    }

    /// The id of node `v`.
    pub fn node(&self, v: NodeId) -> i64 {
        if self.numeric_labels && !self.graph.is_subdivision(v) {
            self.graph.label(v).parse().expect("checked numeric")
        } else {
            v.index() as i64
        }
    }

    /// The id of edge `e` traversed from `from`.
    pub fn arc(&self, e: EdgeId, from: NodeId) -> i64 {
        let forward = self.graph.endpoints(e).0 == from;
        if self.numeric_labels {
            let key = if forward {
                "nav2_id_forward"
            } else {
                "nav2_id_backward"
            };
            self.graph.edge(e).attributes[key] as i64
        } else {
            (self.graph.node_count() + 2 * e.index() + usize::from(!forward)) as i64
        }
    }
}

/// Writes a graph as a Nav2 route graph (two directed edges per edge), coordinates in the
/// graph's frame (metres), with the CRS name it was read with or [`DEFAULT_CRS`].
pub fn write(doc: &GraphDocument, graph: &Graph) -> String {
    let ids = Nav2Ids::new(graph);
    let georef = Georeference::from_metadata(&doc.metadata).ok().flatten();
    let crs_name = doc
        .metadata
        .get(CRS_KEY)
        .and_then(Value::as_str)
        .unwrap_or(DEFAULT_CRS);
    let geographic_file = crs_name.ends_with("EPSG::4326");
    let frame = doc
        .metadata
        .get(FRAME_KEY)
        .and_then(Value::as_str)
        .unwrap_or("map");
    let pos = |p: [f64; 2]| -> [f64; 2] {
        match (&georef, geographic_file) {
            (Some(g), true) => {
                let (x, y) = g.to_crs(p[0], p[1]);
                [x, y]
            }
            _ => p,
        }
    };
    let node_pos = |v: NodeId| {
        let c = graph.node(v).coords.unwrap_or([0.0; 3]);
        pos([c[0], c[1]])
    };
    let mut features = Vec::new();
    // The input's nodes and edges: a subdivided parallel edge is written back as one edge.
    for v in graph.node_ids().filter(|&v| !graph.is_subdivision(v)) {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": node_pos(v)},
            "properties": {"id": ids.node(v), "frame": frame, "metadata": {"label": graph.label(v)}},
        }));
    }
    for (e, a, b) in graph.input_edges() {
        let edge = graph.edge(e);
        for (from, to, key) in [(a, b, "forward"), (b, a, "backward")] {
            let mut line = vec![node_pos(from)];
            let mut shape: Vec<[f64; 2]> = graph.input_shape(e).iter().map(|&p| pos(p)).collect();
            if from != a {
                shape.reverse();
            }
            line.extend(shape);
            line.push(node_pos(to));
            let mut props = json!({
                "id": ids.arc(e, from),
                "startid": ids.node(from),
                "endid": ids.node(to),
                "metadata": {"distance": edge.distance, "preference": edge.preference},
            });
            if let Some(c) = edge.attributes.get(&format!("nav2_cost_{key}")) {
                props["cost"] = json!(c);
            }
            features.push(json!({
                "type": "Feature",
                "geometry": {"type": "MultiLineString", "coordinates": [line]},
                "properties": props,
            }));
        }
    }
    let mut out = format!(
        "{{\"type\": \"FeatureCollection\", \"name\": {}, \"crs\": {{\"type\": \"name\", \"properties\": {{\"name\": {}}}}}, \"features\": [\n",
        json!(doc.name.as_deref().unwrap_or("graph")),
        json!(crs_name)
    );
    for (i, f) in features.iter().enumerate() {
        if i > 0 {
            out.push_str(",\n");
        }
        out.push_str(&f.to_string());
    }
    out.push_str("\n]}\n");
    out
}

/// A walk as the Nav2 ids it follows: `{"nodes": [...], "edges": [...]}`.
pub fn route(graph: &Graph, walk: &[NodeId]) -> Result<Value> {
    let ids = Nav2Ids::new(graph);
    // A parallel edge's two halves are one Nav2 edge: its connector and its subdividing
    // node are left out (the carrying half's arc names the direction).
    let mut edges = Vec::new();
    for p in walk.windows(2) {
        let e = graph
            .find_edge(p[0], p[1])
            .ok_or_else(|| Error::Internal("walk step is not an edge".into()))?;
        if !graph.is_connector(e) {
            edges.push(ids.arc(e, p[0]));
        }
    }
    let nodes: Vec<_> = walk
        .iter()
        .filter(|&&v| !graph.is_subdivision(v))
        .map(|&v| ids.node(v))
        .collect();
    Ok(json!({
        "nodes": nodes,
        "edges": edges,
    }))
}
