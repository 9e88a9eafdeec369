//! Terrain: elevation grids (a real DEM or a procedural one) and waypoint graphs built on them.

pub mod conditions;
pub mod dem;
pub mod fields;
pub mod procedural;
pub mod tracks;
pub mod waypoints;

pub use dem::Terrain;

use crate::error::{Error, Result};
use crate::io::json::GraphDocument;
use std::path::PathBuf;

/// Where the terrain comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum TerrainSource {
    /// A DEM file and an optional window `(row0, col0, rows, cols)`.
    Dem {
        /// The DEM file.
        path: PathBuf,
        /// The window `[row0, col0, rows, cols]`; `None`: the whole grid.
        window: Option<[usize; 4]>,
    },
    /// A procedural `size x size` grid with 30 m cells and 300 m relief.
    Procedural {
        /// Cells per side.
        size: usize,
    },
}

impl TerrainSource {
    /// A DEM source: `path` (default: the shipped DEM) and `window` as [`parse_window`] reads
    /// it (default: [`DEFAULT_WINDOW`] on the shipped DEM, the whole grid on another).
    pub fn dem(path: Option<PathBuf>, window: Option<&str>) -> Result<Self> {
        let window = match window {
            Some(text) => parse_window(text)?,
            None if path.is_none() => Some(DEFAULT_WINDOW),
            None => None,
        };
        Ok(TerrainSource::Dem {
            path: path.unwrap_or_else(default_dem_path),
            window,
        })
    }
}

/// Parses a DEM window `ROW0,COL0,ROWS,COLS`, or `full` (the whole grid: `None`).
///
/// ```
/// use agvplan::terrain::parse_window;
/// assert_eq!(parse_window("120,140,100,120").unwrap(), Some([120, 140, 100, 120]));
/// assert_eq!(parse_window("full").unwrap(), None);
/// assert!(parse_window("1,2,3").is_err());
/// ```
pub fn parse_window(text: &str) -> Result<Option<[usize; 4]>> {
    if text.trim().eq_ignore_ascii_case("full") {
        return Ok(None);
    }
    let bad = || {
        Error::setting(
            "window",
            format!("'{text}' must be ROW0,COL0,ROWS,COLS or full"),
        )
    };
    let v: Vec<usize> = text
        .split(',')
        .map(|x| x.trim().parse::<usize>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad())?;
    match v[..] {
        [a, b, c, d] => Ok(Some([a, b, c, d])),
        _ => Err(bad()),
    }
}

/// The shipped DEM cut to [`DEFAULT_WINDOW`]: the terrain of the default graph.
pub fn default_terrain() -> Result<Terrain> {
    let [r, c, h, w] = DEFAULT_WINDOW;
    Terrain::from_npz(&default_dem_path())?.window(r, c, h, w)
}

/// The window of the shipped Jacksboro DEM used by default: about 8.9 km by 9.2 km around the
/// fault's ridges and valleys.
pub const DEFAULT_WINDOW: [usize; 4] = [120, 140, 100, 120];

/// The DEM shipped in `instances/dem/`.
pub fn default_dem_path() -> PathBuf {
    let relative = PathBuf::from("instances/dem/jacksboro_fault_dem.npz");
    if relative.exists() {
        relative
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(relative)
    }
}

/// Metadata key of a waypoint graph's DEM: `{"path": ..., "window": [row0, col0, rows, cols]}`.
pub const DEM_METADATA_KEY: &str = "dem";

/// The terrain a waypoint graph was built on, from its metadata ([`DEM_METADATA_KEY`]); a
/// relative path is taken from the working directory, then from the repository.
pub fn terrain_of(doc: &GraphDocument) -> Result<Option<Terrain>> {
    let Some(dem) = doc.metadata.get(DEM_METADATA_KEY) else {
        return Ok(None);
    };
    let bad = || {
        Error::InvalidGraph(format!(
            "the graph's '{DEM_METADATA_KEY}' metadata is not {{\"path\": ..., \"window\": ...}}"
        ))
    };
    let path = PathBuf::from(dem.get("path").and_then(|p| p.as_str()).ok_or_else(bad)?);
    let path = if path.is_relative() && !path.exists() {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
    } else {
        path
    };
    let window: Option<[usize; 4]> =
        serde_json::from_value(dem.get("window").cloned().unwrap_or_default())
            .map_err(|_| bad())?;
    let full = Terrain::from_file(&path)?;
    Ok(Some(match window {
        Some([r, c, h, w]) => full.window(r, c, h, w)?,
        None => full,
    }))
}

/// Bytes the terrain build holds for each cell of its grid: the terrain's fields (elevation,
/// slope, roughness, streams), the hidden fields and their noise. Measured 101 bytes a cell at
/// 1 and 4 million cells (procedural and `.asc`, peak resident memory); rounded up.
pub const BUILD_BYTES_PER_CELL: u64 = 128;

/// An error message unless building a terrain on `rows x cols` cells fits the run's memory
/// budget ([`crate::memory`]).
pub fn check_build_memory(rows: usize, cols: usize) -> std::result::Result<(), String> {
    let cells = (rows as u64).saturating_mul(cols as u64);
    crate::memory::check(
        cells.saturating_mul(BUILD_BYTES_PER_CELL),
        &format!("building a terrain on {rows} x {cols} cells"),
    )
}

/// Loads the terrain, computes its hidden fields and builds the waypoint graph; a grid whose
/// build needs more than the run's memory budget is refused first ([`check_build_memory`]).
pub fn build(
    source: &TerrainSource,
    params: &waypoints::WaypointParams,
) -> Result<(Terrain, GraphDocument)> {
    let terrain = match source {
        TerrainSource::Dem { path, window } => {
            let full = Terrain::from_file(path)?;
            let terrain = match window {
                Some([r, c, h, w]) => full.window(*r, *c, *h, *w)?,
                None => full,
            };
            check_build_memory(terrain.rows(), terrain.cols()).map_err(|m| {
                let m = format!("{m}; or build on a window of it (--window)");
                Error::parse(crate::error::Location::new(Some(path.clone()), None), m)
            })?;
            terrain
        }
        TerrainSource::Procedural { size } => {
            check_build_memory(*size, *size).map_err(|m| Error::setting("procedural", m))?;
            procedural::fractal_terrain(*size, 30.0, 300.0, params.seed)
        }
    };
    let fields = fields::hidden_fields(&terrain, params.seed, params.loose_ground);
    let mut doc = waypoints::waypoint_graph(&terrain, &fields, params)?;
    if let TerrainSource::Dem { path, window } = source {
        // Where the report and the maps find the terrain again.
        doc.metadata.insert(
            DEM_METADATA_KEY.into(),
            serde_json::json!({ "path": path, "window": window }),
        );
    }
    Ok((terrain, doc))
}
