//! Elevation grids in metres, read from DEM files (`.npz`, GeoTIFF, ESRI ASCII grid), with
//! bilinear interpolation.
//!
//! Coordinates: `x` metres east of the centre of column 0, `y` metres north of the centre of the
//! last row; row 0 is the north edge, as in the DEM files.

use crate::error::{Error, Result};
use crate::geo::{Crs, Georeference};
use crate::io::raster::ElevationRaster;
use ndarray::{Array0, Array2};
use ndarray_npy::NpzReader;
use std::path::Path;

pub use crate::geo::metres_per_degree;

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
    /// Where the local frame lies on Earth, if the DEM says.
    pub georeference: Option<Georeference>,
    /// Cells the DEM has no value for (filled from the nearest valid cell so the derived
    /// fields stay defined; no waypoint or edge is placed on them).
    pub missing: Option<Array2<bool>>,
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

    /// Reads a DEM file, by extension: `.npz` ([`Terrain::from_npz`]), `.tif`/`.tiff`
    /// (GeoTIFF, [`crate::io::geotiff`]) or `.asc` (ESRI ASCII grid, [`crate::io::ascii_grid`]).
    pub fn from_file(path: &Path) -> Result<Terrain> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("npz") => Terrain::from_npz(path),
            Some("tif" | "tiff") => Terrain::from_raster(crate::io::geotiff::read(path)?, path),
            Some("asc") => Terrain::from_raster(crate::io::ascii_grid::read(path)?, path),
            _ => Err(Error::setting(
                "dem",
                format!(
                    "cannot tell the DEM format of {} from its extension: use .npz, .tif/.tiff (GeoTIFF) or .asc (ESRI ASCII grid)",
                    path.display()
                ),
            )),
        }
    }

    /// A terrain from a raster: cell sizes in metres (degrees turned into metres at the grid's
    /// mid latitude for a geographic CRS), missing cells filled from their nearest valid cell.
    pub fn from_raster(raster: ElevationRaster, path: &Path) -> Result<Terrain> {
        let ElevationRaster {
            mut elevation,
            missing,
            crs,
            north_west,
            cell,
            source,
        } = raster;
        let bad = |what: String| {
            Error::parse(
                crate::error::Location::new(Some(path.to_path_buf()), None),
                what,
            )
        };
        let (rows, cols) = elevation.dim();
        if rows < 2 || cols < 2 {
            return Err(bad("the elevation grid needs at least 2 x 2 cells".into()));
        }
        if let Some(m) = &missing {
            let valid = m.iter().filter(|&&x| !x).count();
            if valid < 4 {
                return Err(bad(format!(
                    "only {valid} of {} cells have a value (the rest are nodata)",
                    rows * cols
                )));
            }
            fill_from_nearest(&mut elevation, m);
        }
        if let Some(v) = elevation.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!(
                "the elevation grid has a non-finite value {v}"
            )));
        }
        let south = north_west[1] - rows as f64 * cell[1];
        let (cell_x, cell_y) = match crs {
            Some(Crs::Geographic { .. }) => {
                if !(-90.0..=90.0).contains(&south) || !(-90.0..=90.0).contains(&north_west[1]) {
                    return Err(bad(format!(
                        "latitudes {south}..{} are outside -90..90: is the CRS right?",
                        north_west[1]
                    )));
                }
                let (per_lat, per_lon) = metres_per_degree(0.5 * (north_west[1] + south));
                (cell[0] * per_lon, cell[1] * per_lat)
            }
            _ => (cell[0], cell[1]),
        };
        let georeference = crs.map(|crs| Georeference {
            crs,
            origin: [north_west[0] + 0.5 * cell[0], south + 0.5 * cell[1]],
            units_per_metre: [cell[0] / cell_x, cell[1] / cell_y],
        });
        Ok(Terrain {
            elevation,
            cell_x,
            cell_y,
            source,
            georeference,
            missing,
        })
    }

    /// Reads a DEM `.npz` with an `elevation` grid (int16, float32 or float64), `dx`/`dy` cell
    /// sizes in degrees (WGS84) and the grid's outer edges: `xmin`, `xmax` the west and east
    /// longitudes, `ymin` the north and `ymax` the south latitude (row 0 is north; matplotlib's
    /// sample DEM names them so).
    pub fn from_npz(path: &Path) -> Result<Terrain> {
        let io_err = |e: std::io::Error| Error::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let bad = |what: String| Error::Parse {
            location: crate::error::Location::new(Some(path.to_path_buf()), None),
            message: what,
        };
        crate::io::npz_check::check_npz(path)?;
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
        let source = format!(
            "{} (longitude {xmin}..{xmax}, latitude {lat_last}..{lat_first})",
            path.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        );
        let mut elevation = elevation;
        let missing = ElevationRaster::mask(&mut elevation, None);
        let raster = ElevationRaster {
            elevation,
            missing,
            crs: Some(Crs::Geographic { epsg: 4326 }),
            north_west: [xmin, lat_first],
            cell: [dx, dy],
            source,
        };
        Terrain::from_raster(raster, path)
    }

    /// Whether any of the four cells around `(x, y)` has no value in the DEM.
    pub fn is_missing_near(&self, x: f64, y: f64) -> bool {
        let Some(m) = &self.missing else {
            return false;
        };
        let (r, c) = self.grid_position(x, y);
        let (r0, c0) = (r.floor() as usize, c.floor() as usize);
        let (r1, c1) = ((r0 + 1).min(self.rows() - 1), (c0 + 1).min(self.cols() - 1));
        m[[r0, c0]] || m[[r0, c1]] || m[[r1, c0]] || m[[r1, c1]]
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
        let cut = ndarray::s![row0..row0 + rows, col0..col0 + cols];
        // The new origin: the centre of the window's south-west cell.
        let (dx, dy) = (
            col0 as f64 * self.cell_x,
            (self.rows() - row0 - rows) as f64 * self.cell_y,
        );
        Ok(Terrain {
            elevation: self.elevation.slice(cut).to_owned(),
            cell_x: self.cell_x,
            cell_y: self.cell_y,
            georeference: self.georeference.map(|g| g.shifted(dx, dy)),
            missing: self
                .missing
                .as_ref()
                .map(|m| m.slice(cut).to_owned())
                .filter(|m| m.iter().any(|&x| x)),
            source: format!(
                "{}, window rows {row0}..{} cols {col0}..{}",
                self.source,
                row0 + rows,
                col0 + cols
            ),
        })
    }
}

/// Fills each missing cell with the value of its nearest valid cell (breadth-first over the
/// 4-neighbourhood, ties to the first reached), so slopes and derived fields stay finite.
fn fill_from_nearest(elevation: &mut Array2<f64>, missing: &Array2<bool>) {
    let (rows, cols) = elevation.dim();
    let mut done = missing.mapv(|m| !m);
    let mut queue: std::collections::VecDeque<(usize, usize)> = done
        .indexed_iter()
        .filter(|(_, &d)| d)
        .map(|(i, _)| i)
        .collect();
    while let Some((r, c)) = queue.pop_front() {
        let v = elevation[[r, c]];
        let around = [
            (r.wrapping_sub(1), c),
            (r + 1, c),
            (r, c.wrapping_sub(1)),
            (r, c + 1),
        ];
        for (nr, nc) in around {
            if nr < rows && nc < cols && !done[[nr, nc]] {
                done[[nr, nc]] = true;
                elevation[[nr, nc]] = v;
                queue.push_back((nr, nc));
            }
        }
    }
}
