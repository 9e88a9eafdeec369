//! The project's own JSON graph format (documented in `instances/README.md`).
//!
//! The writer puts one node or edge on each line, so diffs stay readable and a reader's error can
//! name the line. Floats are written with the shortest representation that reads back exactly.

use crate::error::{Error, Location, Result};
use crate::graph::{Edge, Graph, GraphBuilder};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Identifier written in every file; a file with another value is rejected.
pub const FORMAT_NAME: &str = "agvplan-graph";
/// Version of the format this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeRecord {
    label: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    y: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    z: Option<f64>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EdgeRecord {
    u: String,
    v: String,
    distance: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_slope: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    preference: Option<f64>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    attributes: BTreeMap<String, f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    geometry: Vec<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GraphRecord {
    format: String,
    version: u32,
    #[serde(default)]
    #[allow(dead_code)]
    name: Option<String>,
    #[serde(default)]
    metadata: BTreeMap<String, serde_json::Value>,
    nodes: Vec<NodeRecord>,
    edges: Vec<EdgeRecord>,
}

/// A graph with the free-form metadata its JSON file carried (e.g. provenance).
#[derive(Debug, Clone, Default)]
pub struct GraphDocument {
    /// The graph's name, if given.
    pub name: Option<String>,
    /// Free-form metadata (provenance, parameters), kept as read.
    pub metadata: BTreeMap<String, serde_json::Value>,
    /// The graph.
    pub graph: Graph,
}

/// Parses the JSON format into a graph.
pub fn parse(text: &str, file: Option<PathBuf>) -> Result<Graph> {
    parse_document(text, file).map(|d| d.graph)
}

/// Parses the JSON format, keeping name and metadata.
pub fn parse_document(text: &str, file: Option<PathBuf>) -> Result<GraphDocument> {
    let record: GraphRecord = serde_json::from_str(text).map_err(|e| {
        Error::parse(
            Location::new(file.clone(), Some(e.line())),
            format!("invalid JSON graph: {e}"),
        )
    })?;
    let whole = Location::new(file.clone(), None);
    if record.format != FORMAT_NAME {
        return Err(Error::parse(
            whole,
            format!("'format' is '{}', expected '{FORMAT_NAME}'", record.format),
        ));
    }
    if record.version != FORMAT_VERSION {
        return Err(Error::parse(
            whole,
            format!(
                "format version {} is not supported (this build reads version {FORMAT_VERSION})",
                record.version
            ),
        ));
    }
    let at =
        |key: &str, index: usize| Location::new(file.clone(), array_element_line(text, key, index));
    let mut builder = GraphBuilder::new();
    for (i, n) in record.nodes.iter().enumerate() {
        let coords = match (n.x, n.y, n.z) {
            (None, None, None) => None,
            (Some(x), Some(y), z) => Some([x, y, z.unwrap_or(0.0)]),
            _ => {
                return Err(Error::parse(
                    at("nodes", i),
                    format!("node '{}': give both x and y, or neither", n.label),
                ))
            }
        };
        builder
            .add_node(&n.label, coords)
            .map_err(|m| Error::parse(at("nodes", i), m))?;
    }
    for (i, e) in record.edges.iter().enumerate() {
        let find = |label: &str| {
            builder.find(label).ok_or_else(|| {
                Error::parse(
                    at("edges", i),
                    format!("edge {}-{}: unknown node '{label}'", e.u, e.v),
                )
            })
        };
        let (u, v) = (find(&e.u)?, find(&e.v)?);
        if e.geometry.iter().flatten().any(|c| !c.is_finite()) {
            return Err(Error::parse(
                at("edges", i),
                format!("edge {}-{}: a geometry point is not finite", e.u, e.v),
            ));
        }
        let edge = Edge {
            geometry: e.geometry.clone(),
            distance: e.distance,
            max_slope: e.max_slope,
            preference: e.preference,
            attributes: e.attributes.clone(),
        };
        builder
            .add_edge(u, v, edge)
            .map_err(|m| Error::parse(at("edges", i), m))?;
    }
    let graph = builder.build();
    if graph.node_count() == 0 {
        return Err(Error::parse(
            Location::new(file, None),
            "the graph has no nodes (empty graph)",
        ));
    }
    Ok(GraphDocument {
        name: record.name,
        metadata: record.metadata,
        graph,
    })
}

/// Writes a graph in the JSON format (one node or edge a line).
pub fn write(doc: &GraphDocument) -> String {
    let g = &doc.graph;
    let mut out = String::new();
    out.push_str("{\n");
    out.push_str(&format!("  \"format\": \"{FORMAT_NAME}\",\n"));
    out.push_str(&format!("  \"version\": {FORMAT_VERSION},\n"));
    if let Some(name) = &doc.name {
        out.push_str(&format!("  \"name\": {},\n", to_json(name)));
    }
    if !doc.metadata.is_empty() {
        out.push_str(&format!("  \"metadata\": {},\n", to_json(&doc.metadata)));
    }
    out.push_str("  \"nodes\": [");
    // The input's nodes and edges: a subdivided parallel edge is written back as one edge.
    for (i, v) in g.node_ids().filter(|&v| !g.is_subdivision(v)).enumerate() {
        let n = g.node(v);
        let rec = NodeRecord {
            label: n.label.clone(),
            x: n.coords.map(|c| c[0]),
            y: n.coords.map(|c| c[1]),
            z: n.coords.map(|c| c[2]),
        };
        out.push_str(if i == 0 { "\n    " } else { ",\n    " });
        out.push_str(&to_json(&rec));
    }
    out.push_str("\n  ],\n  \"edges\": [");
    for (i, (e, u, v)) in g.input_edges().into_iter().enumerate() {
        let edge = g.edge(e);
        let rec = EdgeRecord {
            u: g.label(u).to_string(),
            v: g.label(v).to_string(),
            distance: edge.distance,
            max_slope: edge.max_slope,
            preference: edge.preference,
            attributes: edge.attributes.clone(),
            geometry: g.input_shape(e),
        };
        out.push_str(if i == 0 { "\n    " } else { ",\n    " });
        out.push_str(&to_json(&rec));
    }
    out.push_str("\n  ]\n}\n");
    out
}

fn to_json<T: Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).expect("graph records serialise")
}

/// 1-based line of element `index` of the top-level array `key`, found by a small scanner that
/// tracks strings and nesting. `None` if the text does not have that shape.
fn array_element_line(text: &str, key: &str, index: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let needle = format!("\"{key}\"");
    let mut depth = 0usize;
    let mut line = 1usize;
    let mut i = 0usize;
    let mut in_array = false;
    let mut element = 0usize;
    let mut array_depth = 0usize;
    let mut expect_element = false;
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b'\n' => line += 1,
            b'"' => {
                if !in_array && depth == 1 && text[i..].starts_with(&needle) {
                    // Skip to the '[' that opens this key's array.
                    let rest = &text[i + needle.len()..];
                    let open = rest.find('[')?;
                    line += rest[..open].matches('\n').count();
                    i += needle.len() + open;
                    depth += 1;
                    in_array = true;
                    array_depth = depth;
                    expect_element = true;
                    i += 1;
                    continue;
                }
                // Skip the string, minding escapes.
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    } else if bytes[i] == b'\n' {
                        line += 1;
                    }
                    i += 1;
                }
            }
            b'{' | b'[' => {
                if in_array && depth == array_depth && expect_element {
                    if element == index {
                        return Some(line);
                    }
                    expect_element = false;
                }
                depth += 1;
            }
            b'}' | b']' => {
                depth = depth.saturating_sub(1);
                if in_array && depth < array_depth {
                    return None;
                }
            }
            b',' if in_array && depth == array_depth => {
                element += 1;
                expect_element = true;
            }
            _ => {}
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn element_lines_are_found() {
        let text = "{\n \"nodes\": [\n  {\"label\": \"a,[\"},\n  {\"label\": \"b\"}\n ],\n \"edges\": [\n  {\"u\": \"a\"},\n  {\"u\": \"b\"}\n ]\n}";
        assert_eq!(array_element_line(text, "nodes", 0), Some(3));
        assert_eq!(array_element_line(text, "nodes", 1), Some(4));
        assert_eq!(array_element_line(text, "edges", 1), Some(8));
        assert_eq!(array_element_line(text, "edges", 2), None);
    }
}
