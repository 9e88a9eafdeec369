//! Bring your own learner: per-edge features out (`agvplan features`), per-edge predictions or
//! costs back in (`--preferences FILE`), so that any tool can predict.
//!
//! Features file: one row per edge, `edge,u,v` (the edge's index and its endpoints' labels),
//! then the columns of [`EXTENDED_FEATURES`] (the paper's five first).
//!
//! Preferences file: one row per edge, identified by `edge` (index) or by `u,v` (labels, either
//! order), with either `p_feasible` (a probability in `[0, 1]`, turned into a cost by the
//! chosen [`CostKind`]) or `preference` (a cost, finite and `>= 0`). Every edge must appear
//! exactly once; a missing, duplicate, unknown or out-of-range row is an error naming the file
//! and the line.

use super::costs::{edge_features, CostKind};
use super::data::{FeatureSet, EXTENDED_FEATURES};
use crate::error::{Error, Location, Result};
use crate::graph::{EdgeId, Graph};
use crate::sim::Weather;
use std::path::Path;

/// The features file of `graph` under `weather` (see the module documentation).
pub fn features_csv(graph: &Graph, weather: Weather) -> Result<String> {
    let x = edge_features(graph, weather, FeatureSet::Extended)?;
    // The csv writer quotes a label with a separator, quote or newline: it stays one field.
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let csv_err = |e: csv::Error| Error::Internal(format!("writing the features: {e}"));
    let mut header = vec!["edge", "u", "v"];
    header.extend(EXTENDED_FEATURES);
    w.write_record(&header).map_err(csv_err)?;
    for e in graph.edge_ids() {
        let (u, v) = graph.endpoints(e);
        let mut record = vec![
            e.index().to_string(),
            graph.label(u).to_string(),
            graph.label(v).to_string(),
        ];
        record.extend((0..EXTENDED_FEATURES.len()).map(|j| x[[e.index(), j]].to_string()));
        w.write_record(&record).map_err(csv_err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::Internal(format!("writing the features: {e}")))?;
    String::from_utf8(bytes).map_err(|e| Error::Internal(e.to_string()))
}

/// Reads a preferences file and sets every edge's preference (see the module documentation).
pub fn apply_preferences_file(graph: &mut Graph, path: &Path, kind: CostKind) -> Result<()> {
    let text = crate::io::files::read_text(path)?;
    let costs = parse_preferences(graph, &text, Some(path), kind)?;
    for (e, c) in costs.into_iter().enumerate() {
        graph.edge_mut(EdgeId::new(e)).preference = Some(c);
    }
    graph.zero_connectors();
    Ok(())
}

/// Parses preferences text for `graph`: the cost of every edge, in edge order.
pub fn parse_preferences(
    graph: &Graph,
    text: &str,
    file: Option<&Path>,
    kind: CostKind,
) -> Result<Vec<f64>> {
    let at = |line: usize| Location::new(file.map(Path::to_path_buf), Some(line));
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| Error::parse(at(1), format!("cannot read the header: {e}")))?
        .clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let by_id = col("edge");
    let by_ends = col("u").zip(col("v"));
    if by_id.is_none() && by_ends.is_none() {
        return Err(Error::parse(
            at(1),
            "needs an 'edge' column or 'u' and 'v' columns",
        ));
    }
    let (value, is_probability) = match (col("p_feasible"), col("preference")) {
        (Some(c), None) => (c, true),
        (None, Some(c)) => (c, false),
        (Some(_), Some(_)) => {
            return Err(Error::parse(
                at(1),
                "has both 'p_feasible' and 'preference': give one",
            ))
        }
        (None, None) => {
            return Err(Error::parse(
                at(1),
                "needs a 'p_feasible' or a 'preference' column",
            ))
        }
    };
    let mut costs: Vec<Option<(f64, usize)>> = vec![None; graph.edge_count()];
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| Error::parse(at(line), e.to_string()))?;
        let field = |c: usize| rec.get(c).unwrap_or("");
        let e = match by_id {
            Some(c) => {
                let id: usize = field(c).parse().map_err(|_| {
                    Error::parse(
                        at(line),
                        format!("edge '{}' is not an edge index", field(c)),
                    )
                })?;
                if id >= graph.edge_count() {
                    return Err(Error::parse(
                        at(line),
                        format!(
                            "edge {id} is not in the graph ({} edges)",
                            graph.edge_count()
                        ),
                    ));
                }
                EdgeId::new(id)
            }
            None => {
                let (cu, cv) = by_ends.expect("checked above");
                let node = |label: &str| {
                    graph.find(label).ok_or_else(|| {
                        Error::parse(at(line), format!("node '{label}' is not in the graph"))
                    })
                };
                let (u, v) = (node(field(cu))?, node(field(cv))?);
                graph.find_edge(u, v).ok_or_else(|| {
                    Error::parse(
                        at(line),
                        format!("there is no edge {}-{}", field(cu), field(cv)),
                    )
                })?
            }
        };
        let x: f64 = field(value)
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .ok_or_else(|| Error::parse(at(line), format!("'{}' is not a number", field(value))))?;
        let cost = if is_probability {
            if !(0.0..=1.0).contains(&x) {
                return Err(Error::parse(
                    at(line),
                    format!("p_feasible {x} is outside [0, 1]"),
                ));
            }
            kind.cost(x)
        } else {
            if x < 0.0 {
                return Err(Error::parse(
                    at(line),
                    format!("preference {x} is negative"),
                ));
            }
            x
        };
        if let Some((_, first)) = costs[e.index()] {
            let (u, v) = graph.endpoints(e);
            return Err(Error::parse(
                at(line),
                format!(
                    "edge {} ({}-{}) appears twice (first on line {first})",
                    e.index(),
                    graph.label(u),
                    graph.label(v)
                ),
            ));
        }
        costs[e.index()] = Some((cost, line));
    }
    if let Some(e) = costs.iter().position(Option::is_none) {
        let (u, v) = graph.endpoints(EdgeId::new(e));
        return Err(Error::parse(
            Location::new(file.map(Path::to_path_buf), None),
            format!(
                "edge {e} ({}-{}) has no row: every edge needs one",
                graph.label(u),
                graph.label(v)
            ),
        ));
    }
    Ok(costs.into_iter().map(|c| c.expect("checked").0).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph() -> Graph {
        crate::io::edgelist::parse("a b 1\nb c 2\n", None).unwrap()
    }

    #[test]
    fn rows_by_id_or_by_ends_in_any_order() {
        let g = graph();
        let by_id = parse_preferences(
            &g,
            "edge,preference\n1,2.5\n0,0\n",
            None,
            CostKind::Expected,
        )
        .unwrap();
        assert_eq!(by_id, vec![0.0, 2.5]);
        let by_ends = parse_preferences(
            &g,
            "u,v,p_feasible\nc,b,0.25\na,b,1\n",
            None,
            CostKind::Expected,
        )
        .unwrap();
        assert_eq!(by_ends, vec![0.0, 0.75]);
    }

    #[test]
    fn bad_rows_are_named() {
        let g = graph();
        for (text, needle) in [
            ("edge,preference\n0,1\n", "edge 1 (b-c) has no row"),
            (
                "edge,preference\n0,1\n0,2\n1,1\n",
                "line 3: edge 0 (a-b) appears twice (first on line 2)",
            ),
            (
                "edge,preference\n0,1\n7,1\n",
                "line 3: edge 7 is not in the graph",
            ),
            ("u,v,preference\na,c,1\n", "line 2: there is no edge a-c"),
            ("u,v,preference\na,z,1\n", "node 'z'"),
            (
                "edge,p_feasible\n0,1.5\n1,0\n",
                "p_feasible 1.5 is outside [0, 1]",
            ),
            ("edge,preference\n0,-1\n1,0\n", "preference -1 is negative"),
            ("edge,preference\n0,x\n1,0\n", "'x' is not a number"),
            (
                "edge,cost\n0,1\n",
                "needs a 'p_feasible' or a 'preference' column",
            ),
            ("id,preference\n0,1\n", "needs an 'edge' column"),
        ] {
            let e = parse_preferences(&g, text, None, CostKind::Expected)
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
