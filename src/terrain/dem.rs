//! Elevation grids in metres, read from `.npz` DEMs, with bilinear interpolation.
//!
//! Coordinates: `x` metres east of the west edge (column 0), `y` metres north of the south
//! edge (the last row); row 0 is the north edge, as in the DEM files.

use crate::error::{Error, Result};
use ndarray::{Array0, Array2};
use ndarray_npy::NpzReader;
use std::path::Path;

/// A regular elevation grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    /// Elevation in metres, `[row, column]`, row 0 north.
    pub elevation: Array2<f64>,
    /// Metres between columns (east-west).
    pub cell_x: f64,
    /// Metres between rows (north-south).
    pub cell_y: f64,
    /// Where the grid came from (file and extent, or procedural seed).
    pub source: String,
}

/// Metres per degree of latitude and longitude at latitude `lat` (degrees), on the WGS84
/// ellipsoid (the usual series expansion, accurate to centimetres).
pub fn metres_per_degree(lat: f64) -> (f64, f64) {
    let p = lat.to_radians();
    let per_lat =
        111_132.92 - 559.82 * (2.0 * p).cos() + 1.175 * (4.0 * p).cos() - 0.0023 * (6.0 * p).cos();
    let per_lon = 111_412.84 * p.cos() - 93.5 * (3.0 * p).cos() + 0.118 * (5.0 * p).cos();
    (per_lat, per_lon)
}

impl Terrain {
    /// Grid rows (north to south).
    pub fn rows(&self) -> usize {
        self.elevation.nrows()
    }
    /// Grid columns (west to east).
    pub fn cols(&self) -> usize {
        self.elevation.ncols()
    }
    /// Extent in metres: `(width, height)`.
    pub fn extent(&self) -> (f64, f64) {
        (
            (self.cols() - 1) as f64 * self.cell_x,
            (self.rows() - 1) as f64 * self.cell_y,
        )
    }

    /// Reads a DEM `.npz` with an `elevation` grid (any numeric type), `dx`/`dy` cell sizes in
    /// degrees and `xmin`, `xmax`, `ymin`, `ymax`: longitudes of the first and last column and
    /// latitudes of the first (north) and last row.
    pub fn from_npz(path: &Path) -> Result<Terrain> {
        let io_err = |e: std::io::Error| Error::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let bad = |what: String| Error::Parse {
            location: crate::error::Location::new(Some(path.to_path_buf()), None),
            message: what,
        };
        let file = std::fs::File::open(path).map_err(io_err)?;
        let mut npz = NpzReader::new(file).map_err(|e| bad(format!("not an npz archive: {e}")))?;
        let elevation: Array2<f64> = if let Ok(a) =
            npz.by_name::<ndarray::OwnedRepr<i16>, ndarray::Ix2>("elevation")
        {
            a.mapv(f64::from)
        } else if let Ok(a) = npz.by_name::<ndarray::OwnedRepr<f32>, ndarray::Ix2>("elevation") {
            a.mapv(f64::from)
        } else {
            npz.by_name::<ndarray::OwnedRepr<f64>, ndarray::Ix2>("elevation")
                .map_err(|e| bad(format!("no 2-D numeric 'elevation' array: {e}")))?
        };
        let mut scalar = |name: &str| -> Result<f64> {
            let a: Array0<f64> = npz
                .by_name(name)
                .map_err(|e| bad(format!("no scalar float64 '{name}': {e}")))?;
            let v = a.into_scalar();
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!("'{name}' is not finite")))
            }
        };
        let (dx, dy) = (scalar("dx")?, scalar("dy")?);
        let (xmin, xmax) = (scalar("xmin")?, scalar("xmax")?);
        let (lat_first, lat_last) = (scalar("ymin")?, scalar("ymax")?);
        if elevation.nrows() < 2 || elevation.ncols() < 2 {
            return Err(bad("the elevation grid needs at least 2 x 2 cells".into()));
        }
        if let Some(v) = elevation.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!(
                "the elevation grid has a non-finite value {v}"
            )));
        }
        if !(dx > 0.0 && dy > 0.0) {
            return Err(bad(format!(
                "cell sizes must be positive, got dx {dx}, dy {dy}"
            )));
        }
        let (per_lat, per_lon) = metres_per_degree(0.5 * (lat_first + lat_last));
        Ok(Terrain {
            elevation,
            cell_x: dx * per_lon,
            cell_y: dy * per_lat,
            source: format!(
                "{} (longitude {xmin}..{xmax}, latitude {lat_last}..{lat_first})",
                path.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            ),
        })
    }

    /// Row and column (fractional) of a point.
    fn grid_position(&self, x: f64, y: f64) -> (f64, f64) {
        let col = (x / self.cell_x).clamp(0.0, (self.cols() - 1) as f64);
        let row = ((self.rows() - 1) as f64 - y / self.cell_y).clamp(0.0, (self.rows() - 1) as f64);
        (row, col)
    }

    /// Bilinear interpolation of any grid `field` (same shape as the elevation) at `(x, y)`.
    pub fn sample(&self, field: &Array2<f64>, x: f64, y: f64) -> f64 {
        let (r, c) = self.grid_position(x, y);
        let (r0, c0) = (r.floor() as usize, c.floor() as usize);
        let (r1, c1) = ((r0 + 1).min(self.rows() - 1), (c0 + 1).min(self.cols() - 1));
        let (fr, fc) = (r - r0 as f64, c - c0 as f64);
        let top = field[[r0, c0]] * (1.0 - fc) + field[[r0, c1]] * fc;
        let bottom = field[[r1, c0]] * (1.0 - fc) + field[[r1, c1]] * fc;
        top * (1.0 - fr) + bottom * fr
    }

    /// The largest value of `field` among the four cells around `(x, y)`: a line sampled every
    /// half cell meets every 8-connected chain of cells it crosses (a stream channel).
    pub fn sample_max(&self, field: &Array2<f64>, x: f64, y: f64) -> f64 {
        let (r, c) = self.grid_position(x, y);
        let (r0, c0) = (r.floor() as usize, c.floor() as usize);
        let (r1, c1) = ((r0 + 1).min(self.rows() - 1), (c0 + 1).min(self.cols() - 1));
        [
            field[[r0, c0]],
            field[[r0, c1]],
            field[[r1, c0]],
            field[[r1, c1]],
        ]
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Elevation at `(x, y)` in metres.
    pub fn elevation_at(&self, x: f64, y: f64) -> f64 {
        self.sample(&self.elevation, x, y)
    }

    /// A rectangular window `[row0, row0 + rows) x [col0, col0 + cols)`.
    pub fn window(&self, row0: usize, col0: usize, rows: usize, cols: usize) -> Result<Terrain> {
        if rows < 2 || cols < 2 || row0 + rows > self.rows() || col0 + cols > self.cols() {
            return Err(Error::setting(
                "window",
                format!(
                    "{rows}x{cols} at ({row0}, {col0}) does not fit the {}x{} grid",
                    self.rows(),
                    self.cols()
                ),
            ));
        }
        Ok(Terrain {
            elevation: self
                .elevation
                .slice(ndarray::s![row0..row0 + rows, col0..col0 + cols])
                .to_owned(),
            cell_x: self.cell_x,
            cell_y: self.cell_y,
            source: format!(
                "{}, window rows {row0}..{} cols {col0}..{}",
                self.source,
                row0 + rows,
                col0 + cols
            ),
        })
    }
}
