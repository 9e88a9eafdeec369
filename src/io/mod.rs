//! Readers and writers of graph files. Every error names the file, the line and the problem.

pub mod ascii_grid;
pub mod edgelist;
pub mod files;
pub mod geojson;
pub mod geotiff;
pub mod json;
pub mod nav2;
pub mod npz_check;
pub mod osm;
pub mod raster;
pub mod tsplib;

use crate::error::{Error, Result};
use crate::graph::Graph;
use std::path::Path;

/// The graph file formats agvplan reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GraphFormat {
    /// The project's own JSON format (`instances/README.md`).
    Json,
    /// Lines `u v distance [preference]`, whitespace- or tab-separated, `#` comments.
    EdgeList,
    /// TSPLIB95 `.tsp` (symmetric TSP): a complete graph on labels `1..n`.
    Tsplib,
    /// A ROS 2 Nav2 route graph (`.geojson`, see [`nav2`]).
    Nav2,
}

impl GraphFormat {
    /// The format implied by a file name's extension.
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "json" => Some(Self::Json),
            "tsv" | "txt" | "edges" => Some(Self::EdgeList),
            "tsp" => Some(Self::Tsplib),
            "geojson" => Some(Self::Nav2),
            _ => None,
        }
    }

    /// Parses a format name as given to `--format`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "json" => Some(Self::Json),
            "edgelist" | "edge-list" | "tsv" | "txt" => Some(Self::EdgeList),
            "tsplib" | "tsp" => Some(Self::Tsplib),
            "nav2" | "geojson" => Some(Self::Nav2),
            _ => None,
        }
    }
}

/// Reads a graph file (`-`: standard input), choosing the format from `format` or else the
/// extension.
pub fn read_graph(path: &Path, format: Option<GraphFormat>) -> Result<Graph> {
    read_graph_document(path, format).map(|d| d.graph)
}

/// Reads a graph file with its name and metadata (geographic reference, provenance) where the
/// format has them; a TSPLIB file's fixed edges are its metadata `fixed_edges` (label pairs).
pub fn read_graph_document(
    path: &Path,
    format: Option<GraphFormat>,
) -> Result<json::GraphDocument> {
    let format = match format.or_else(|| GraphFormat::from_path(path)) {
        Some(f) => f,
        None => {
            return Err(Error::setting(
                "format",
                format!(
                    "cannot tell the format of {} from its extension (.json, .tsp, .tsv, .txt, .geojson); name the format",
                    path.display()
                ),
            ))
        }
    };
    let text = files::read_text(path)?;
    let file = Some(path.to_path_buf());
    let plain = |graph: Result<Graph>| {
        graph.map(|graph| json::GraphDocument {
            graph,
            ..Default::default()
        })
    };
    match format {
        GraphFormat::Json => json::parse_document(&text, file),
        GraphFormat::EdgeList => plain(edgelist::parse(&text, file)),
        GraphFormat::Tsplib => {
            let graph = tsplib::parse(&text, file)?;
            let mut metadata = std::collections::BTreeMap::new();
            let fixed = tsplib::fixed_edges(&text);
            if !fixed.is_empty() {
                metadata.insert("fixed_edges".into(), serde_json::json!(fixed));
            }
            Ok(json::GraphDocument {
                graph,
                metadata,
                ..Default::default()
            })
        }
        GraphFormat::Nav2 => nav2::parse(&text, file),
    }
}

/// Reads CSV records (a header, then one record per line) from `path` (`-`: standard input),
/// after agvplan's provenance line if the file has one; a bad record is an error naming the
/// file and line, with `what` the records' name.
pub fn read_csv_records<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<Vec<T>> {
    let text = files::read_text(path)?;
    let body = crate::provenance::strip_stamp(&text);
    let header_line = if body.len() < text.len() { 2 } else { 1 };
    let mut r = csv::Reader::from_reader(body.as_bytes());
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| {
                Error::parse(
                    crate::error::Location::new(
                        Some(path.to_path_buf()),
                        Some(i + 1 + header_line),
                    ),
                    format!("bad {what}: {e}"),
                )
            })
        })
        .collect()
}

/// Reads one JSON value from `path` (`-`: standard input); a parse error names the file and
/// line, with `what` the value's name (`not a {what}: ...`).
pub fn read_json_record<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    let text = files::read_text(path)?;
    serde_json::from_str(&text).map_err(|e| {
        Error::parse(
            crate::error::Location::new(Some(path.to_path_buf()), Some(e.line())),
            format!("not a {what}: {e}"),
        )
    })
}

/// Writes serialisable records as CSV (a header from the field names, one line per record) to
/// `path` (`-`: standard output).
pub fn write_csv_records<T: serde::Serialize>(path: &Path, records: &[T]) -> Result<()> {
    files::write_bytes(path, &files::csv_text(records)?)
}
