//! Terrain: elevation grids (a real DEM or a procedural one) and waypoint graphs built on them.

pub mod conditions;
pub mod dem;
pub mod fields;
pub mod procedural;
pub mod waypoints;

pub use dem::Terrain;

use crate::error::Result;
use crate::io::json::GraphDocument;
use std::path::PathBuf;

/// Where the terrain comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum TerrainSource {
    /// A DEM file and an optional window `(row0, col0, rows, cols)`.
    Dem {
        path: PathBuf,
        window: Option<[usize; 4]>,
    },
    /// A procedural `size x size` grid with 30 m cells and 300 m relief.
    Procedural { size: usize },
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

/// Loads the terrain, computes its hidden fields and builds the waypoint graph.
pub fn build(
    source: &TerrainSource,
    params: &waypoints::WaypointParams,
) -> Result<(Terrain, GraphDocument)> {
    let terrain = match source {
        TerrainSource::Dem { path, window } => {
            let full = Terrain::from_npz(path)?;
            match window {
                Some([r, c, h, w]) => full.window(*r, *c, *h, *w)?,
                None => full,
            }
        }
        TerrainSource::Procedural { size } => {
            procedural::fractal_terrain(*size, 30.0, 300.0, params.seed)
        }
    };
    let fields = fields::hidden_fields(&terrain, params.seed);
    let doc = waypoints::waypoint_graph(&terrain, &fields, params)?;
    Ok((terrain, doc))
}
