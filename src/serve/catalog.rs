//! What a server may plan on: the graphs of one folder and the learners of another, each by
//! its name (the file name without extension), never by a path.

use crate::error::{Error, Result};
use crate::io::json::GraphDocument;
use crate::learn::model_file::AnyModel;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The graphs and models a server offers, read once each on first use.
#[derive(Debug)]
pub struct Catalog {
    graphs: BTreeMap<String, PathBuf>,
    models: BTreeMap<String, PathBuf>,
    loaded_graphs: Mutex<BTreeMap<String, Arc<GraphDocument>>>,
    loaded_models: Mutex<BTreeMap<String, Arc<AnyModel>>>,
}

/// A graph file's extension the catalog offers.
const GRAPH_EXTENSIONS: [&str; 4] = ["json", "tsv", "tsp", "geojson"];

impl Catalog {
    /// Lists the graph files of `graphs` (`.json`, `.tsv`, `.tsp`, `.geojson`) and the model
    /// files of `models` (`.onnx`, and `.json` files in agvplan's model format; a results
    /// folder's metrics beside them are not models); a folder that cannot be read is an error.
    pub fn new(graphs: &Path, models: &Path) -> Result<Self> {
        let graph_files = list(graphs, &GRAPH_EXTENSIONS)?;
        let model_files = list(models, &["json", "onnx"])?
            .into_iter()
            .filter(|(_, path)| is_model_file(path))
            .collect();
        Ok(Self {
            graphs: graph_files,
            models: model_files,
            loaded_graphs: Mutex::new(BTreeMap::new()),
            loaded_models: Mutex::new(BTreeMap::new()),
        })
    }

    /// The graph names, in order.
    pub fn graph_names(&self) -> Vec<String> {
        self.graphs.keys().cloned().collect()
    }

    /// The model names, in order.
    pub fn model_names(&self) -> Vec<String> {
        self.models.keys().cloned().collect()
    }

    /// The graph called `name`, read on first use; an unknown or unsafe name is an error.
    pub fn graph(&self, name: &str) -> Result<Arc<GraphDocument>> {
        cached(&self.loaded_graphs, &self.graphs, name, "graph", |p| {
            crate::io::read_graph_document(p, None)
        })
    }

    /// The model called `name`, read on first use; an unknown or unsafe name is an error.
    pub fn model(&self, name: &str) -> Result<Arc<AnyModel>> {
        cached(&self.loaded_models, &self.models, name, "model", |p| {
            AnyModel::load(p, Default::default())
        })
    }
}

/// The `what` called `name` from `loaded`, or read from its file in `files` by `read` and
/// kept there.
fn cached<T>(
    loaded: &Mutex<BTreeMap<String, Arc<T>>>,
    files: &BTreeMap<String, PathBuf>,
    name: &str,
    what: &str,
    read: impl FnOnce(&Path) -> Result<T>,
) -> Result<Arc<T>> {
    check_name(name, what)?;
    if let Some(item) = lock(loaded).get(name) {
        return Ok(item.clone());
    }
    let path = files.get(name).ok_or_else(|| {
        Error::setting(
            what,
            format!("no {what} called '{name}' (GET /api/graphs lists them)"),
        )
    })?;
    let item = Arc::new(read(path)?);
    lock(loaded).insert(name.to_string(), item.clone());
    Ok(item)
}

/// An ONNX file, or a JSON file whose first bytes declare agvplan's model format.
fn is_model_file(path: &Path) -> bool {
    if path.extension().is_some_and(|e| e == "onnx") {
        return true;
    }
    let mut head = [0u8; 512];
    let n = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read(&mut f, &mut head))
        .unwrap_or(0);
    let text = String::from_utf8_lossy(&head[..n]);
    text.contains(&format!(
        "\"format\":\"{}\"",
        crate::learn::model_file::FORMAT_NAME
    )) || text.contains(&format!(
        "\"format\": \"{}\"",
        crate::learn::model_file::FORMAT_NAME
    ))
}

/// A name, never a path: not empty, at most 100 bytes, no `/`, `\`, `..` or NUL.
pub fn check_name(name: &str, what: &str) -> Result<()> {
    let bad = name.is_empty()
        || name.len() > 100
        || name.contains(['/', '\\', '\0'])
        || name.contains("..");
    if bad {
        return Err(Error::setting(
            what,
            format!(
                "'{}' is not a {what} name (names, never paths: no '/', '..' or NUL)",
                name.escape_debug()
            ),
        ));
    }
    Ok(())
}

/// The files of `dir` with one of `extensions`, by name (the file name without extension;
/// the first extension listed wins a clash).
fn list(dir: &Path, extensions: &[&str]) -> Result<BTreeMap<String, PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let mut out = BTreeMap::new();
    let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    files.sort();
    for ext in extensions {
        for path in &files {
            let matches = path.extension().is_some_and(|e| e == *ext) && path.is_file();
            let name = path.file_stem().and_then(|s| s.to_str());
            if let (true, Some(name)) = (matches, name) {
                if check_name(name, "file").is_ok() {
                    out.entry(name.to_string()).or_insert_with(|| path.clone());
                }
            }
        }
    }
    Ok(out)
}

/// A lock, recovered if a panicking request poisoned it (the maps stay consistent: an entry
/// is inserted whole or not at all).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}
