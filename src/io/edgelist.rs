//! Edge lists: one edge a line, `u v distance [preference]`, separated by tabs or spaces.
//! `#` starts a comment; blank lines are skipped; nodes are created in order of first mention.

use crate::error::{Error, Location, Result};
use crate::graph::{Edge, Graph, GraphBuilder};
use std::path::PathBuf;

/// Parses an edge list.
///
/// ```
/// let g = agvplan::io::edgelist::parse("a b 2.5\nb c 1 0.3 # a comment\n", None).unwrap();
/// assert_eq!((g.node_count(), g.edge_count()), (3, 2));
/// ```
pub fn parse(text: &str, file: Option<PathBuf>) -> Result<Graph> {
    let mut builder = GraphBuilder::new();
    for (i, raw) in text.lines().enumerate() {
        let at = || Location::new(file.clone(), Some(i + 1));
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if !(3..=4).contains(&fields.len()) {
            return Err(Error::parse(
                at(),
                format!(
                    "expected 'u v distance [preference]', found {} field(s): '{line}'",
                    fields.len()
                ),
            ));
        }
        let number = |name: &str, s: &str| -> Result<f64> {
            s.parse::<f64>()
                .map_err(|_| Error::parse(at(), format!("{name} '{s}' is not a number")))
        };
        let distance = number("distance", fields[2])?;
        let preference = fields.get(3).map(|s| number("preference", s)).transpose()?;
        let u = builder
            .node_or_insert(fields[0])
            .map_err(|m| Error::parse(at(), m))?;
        let v = builder
            .node_or_insert(fields[1])
            .map_err(|m| Error::parse(at(), m))?;
        let edge = Edge {
            geometry: Vec::new(),
            distance,
            preference,
            ..Edge::default()
        };
        builder
            .add_edge(u, v, edge)
            .map_err(|m| Error::parse(at(), m))?;
    }
    let graph = builder.build();
    if graph.node_count() == 0 {
        return Err(Error::parse(
            Location::new(file, None),
            "the edge list has no edges (empty graph)",
        ));
    }
    Ok(graph)
}
