//! An elevation raster as the DEM readers return it, before it becomes a terrain: the grid, its
//! missing cells, its CRS and where its cells lie in that CRS.

use crate::geo::Crs;
use ndarray::Array2;

/// Bytes a reader holds for each cell besides the file's own sample: the f64 elevation, its
/// missing-cell mask and the mask's transient copy.
pub const READ_BYTES_PER_CELL: u64 = 24;

/// An error message unless reading `cols x rows` cells of `sample_bytes` each fits the run's
/// memory budget ([`crate::memory`]).
pub fn check_read(cols: u64, rows: u64, sample_bytes: u64) -> Result<(), String> {
    let cells = cols.saturating_mul(rows);
    crate::memory::check(
        cells.saturating_mul(sample_bytes + READ_BYTES_PER_CELL),
        &format!("reading {cols} x {rows} cells"),
    )
}

/// A single-band elevation raster, row 0 north.
#[derive(Debug, Clone, PartialEq)]
pub struct ElevationRaster {
    /// Elevation in metres, `[row, column]`; missing cells hold 0 (see `missing`).
    pub elevation: Array2<f64>,
    /// Cells holding the nodata value (or not finite), if any.
    pub missing: Option<Array2<bool>>,
    /// The CRS, if the file names one (`None`: cell sizes and corners taken as metres in a local
    /// frame without geographic reference).
    pub crs: Option<Crs>,
    /// CRS coordinates of the north-west corner of the grid (the outer edge of cell `[0, 0]`).
    pub north_west: [f64; 2],
    /// Cell size in CRS units: east-west, north-south (both positive).
    pub cell: [f64; 2],
    /// The file name and what was read, for messages and metadata.
    pub source: String,
}

impl ElevationRaster {
    /// Marks the cells equal to `nodata` (and non-finite cells) missing and zeroes them.
    pub fn mask(elevation: &mut Array2<f64>, nodata: Option<f64>) -> Option<Array2<bool>> {
        let missing = elevation.mapv(|v| !v.is_finite() || nodata.is_some_and(|nd| v == nd));
        if missing.iter().any(|&m| m) {
            elevation.zip_mut_with(&missing, |v, &m| {
                if m {
                    *v = 0.0;
                }
            });
            Some(missing)
        } else {
            None
        }
    }
}
