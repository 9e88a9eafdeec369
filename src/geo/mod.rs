//! Geographic reference: the coordinate reference systems agvplan reads (WGS84 longitude and
//! latitude, and UTM zones in metres) and the link between a graph's local metric frame and
//! longitude/latitude, for GeoJSON output and for sampling a DEM under OpenStreetMap tracks.

pub mod utm;

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Metadata key under which a graph file carries its [`Georeference`].
pub const METADATA_KEY: &str = "georeference";

/// A coordinate reference system agvplan can turn into longitude and latitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Crs {
    /// Longitude and latitude in degrees (EPSG:4326, WGS84; NAD83 (EPSG:4269) and ETRS89
    /// (EPSG:4258) are read as WGS84: they differ by about a metre).
    Geographic {
        /// The EPSG code as read.
        epsg: u32,
    },
    /// Universal Transverse Mercator, metres (EPSG:326zz north and 327zz south on WGS84,
    /// 269zz on NAD83, 258zz on ETRS89).
    Utm {
        /// The EPSG code as read.
        epsg: u32,
        /// Zone 1..60.
        zone: u8,
        /// Northern hemisphere.
        north: bool,
    },
}

impl Crs {
    /// The CRS of an EPSG code, or an error naming the code as unsupported.
    ///
    /// ```
    /// use agvplan::geo::Crs;
    /// assert_eq!(Crs::from_epsg(32635).unwrap(), Crs::Utm { epsg: 32635, zone: 35, north: true });
    /// assert!(Crs::from_epsg(3067).is_err()); // ETRS-TM35FIN: not supported
    /// ```
    pub fn from_epsg(code: u32) -> Result<Crs> {
        let utm = |zone: u32, north: bool| {
            if (1..=60).contains(&zone) {
                Some(Crs::Utm {
                    epsg: code,
                    zone: zone as u8,
                    north,
                })
            } else {
                None
            }
        };
        let crs = match code {
            4326 | 4269 | 4258 => Some(Crs::Geographic { epsg: code }),
            32601..=32660 => utm(code - 32600, true),
            32701..=32760 => utm(code - 32700, false),
            26901..=26923 => utm(code - 26900, true),
            25828..=25838 => utm(code - 25800, true),
            _ => None,
        };
        crs.ok_or_else(|| {
            Error::setting(
                "crs",
                format!(
                    "EPSG:{code} is not supported: agvplan reads geographic WGS84/NAD83/ETRS89 \
                     (EPSG:4326, 4269, 4258) and UTM zones (EPSG:326zz, 327zz, 269zz, 258zz); \
                     reproject the file first (e.g. gdalwarp -t_srs EPSG:4326)"
                ),
            )
        })
    }

    /// The EPSG code.
    pub fn epsg(&self) -> u32 {
        match *self {
            Crs::Geographic { epsg } | Crs::Utm { epsg, .. } => epsg,
        }
    }

    /// Longitude and latitude (degrees) of a point in this CRS.
    pub fn to_lon_lat(&self, x: f64, y: f64) -> (f64, f64) {
        match *self {
            Crs::Geographic { .. } => (x, y),
            Crs::Utm { zone, north, .. } => utm::inverse(zone, north, x, y),
        }
    }

    /// A point of this CRS from longitude and latitude (degrees).
    pub fn from_lon_lat(&self, lon: f64, lat: f64) -> (f64, f64) {
        match *self {
            Crs::Geographic { .. } => (lon, lat),
            Crs::Utm { zone, north, .. } => utm::forward(zone, north, lon, lat),
        }
    }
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

/// How a graph's or terrain's local frame (`x` metres east, `y` metres north of an origin)
/// maps to a CRS: `crs = origin + units_per_metre * (x, y)`. For a geographic CRS the scale is
/// the degrees per metre at the area's mid latitude (an equirectangular frame, as the DEM's
/// cell sizes are converted); for UTM it is 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Georeference {
    /// The CRS.
    pub crs: Crs,
    /// CRS coordinates of the local origin `(0, 0)`.
    pub origin: [f64; 2],
    /// CRS units per local metre, east and north.
    pub units_per_metre: [f64; 2],
}

impl Georeference {
    /// CRS coordinates of a local point.
    pub fn to_crs(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.origin[0] + self.units_per_metre[0] * x,
            self.origin[1] + self.units_per_metre[1] * y,
        )
    }

    /// The local point of CRS coordinates.
    pub fn from_crs(&self, cx: f64, cy: f64) -> (f64, f64) {
        (
            (cx - self.origin[0]) / self.units_per_metre[0],
            (cy - self.origin[1]) / self.units_per_metre[1],
        )
    }

    /// Longitude and latitude of a local point.
    pub fn to_lon_lat(&self, x: f64, y: f64) -> (f64, f64) {
        let (cx, cy) = self.to_crs(x, y);
        self.crs.to_lon_lat(cx, cy)
    }

    /// The local point of a longitude and latitude.
    pub fn from_lon_lat(&self, lon: f64, lat: f64) -> (f64, f64) {
        let (cx, cy) = self.crs.from_lon_lat(lon, lat);
        self.from_crs(cx, cy)
    }

    /// The same reference with its origin moved to local point `(dx, dy)`.
    pub fn shifted(&self, dx: f64, dy: f64) -> Georeference {
        let (ox, oy) = self.to_crs(dx, dy);
        Georeference {
            origin: [ox, oy],
            ..*self
        }
    }

    /// The reference a graph file carries in its metadata, if any.
    pub fn from_metadata(metadata: &BTreeMap<String, serde_json::Value>) -> Result<Option<Self>> {
        match metadata.get(METADATA_KEY) {
            None => Ok(None),
            Some(v) => serde_json::from_value(v.clone()).map(Some).map_err(|e| {
                Error::InvalidGraph(format!("the graph's '{METADATA_KEY}' metadata: {e}"))
            }),
        }
    }

    /// Writes the reference into graph metadata.
    pub fn write_metadata(&self, metadata: &mut BTreeMap<String, serde_json::Value>) {
        metadata.insert(
            METADATA_KEY.to_string(),
            serde_json::to_value(self).expect("georeference serialises"),
        );
    }
}
