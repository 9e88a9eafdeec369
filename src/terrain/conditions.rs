//! The conditions of a terrain edge, as written on the graph and read by the teacher.

use crate::error::{Error, Result};
use crate::graph::Edge;
use serde::Serialize;

/// Names of the hidden attributes written on each edge.
pub const HIDDEN_ATTRIBUTES: [&str; 6] = [
    "wetness",
    "vegetation",
    "exposure",
    "roughness",
    "loose",
    "stream",
];

/// What an edge crosses: its visible features (`distance`, `max_slope`) and hidden attributes.
/// The waypoint builder writes them on each edge; the teacher reads them back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EdgeConditions {
    /// Length along the surface (3-D), metres.
    pub distance: f64,
    /// Steepest segment, degrees.
    pub max_slope: f64,
    /// Topographic wetness, 0..1.
    pub wetness: f64,
    /// Share of the edge's length through dense vegetation (density at least
    /// [`crate::terrain::waypoints::DENSE_VEGETATION`]), 0..1.
    pub vegetation: f64,
    /// Exposure (topographic position), 0..1.
    pub exposure: f64,
    /// Standard deviation of segment slopes, degrees.
    pub roughness: f64,
    /// Loose ground where the edge is steepest, 0..1: on a terrain graph, its observable
    /// susceptibility plus a hidden residual ([`crate::terrain::fields::LooseGround`]).
    pub loose: f64,
    /// Largest upslope area of a stream the edge crosses, km² (0.007 km², one cell, where it
    /// crosses none).
    pub stream: f64,
}

impl EdgeConditions {
    /// Reads the conditions from an edge of a terrain graph; a missing attribute is an error.
    pub fn of(edge: &Edge) -> Result<Self> {
        let attr = |k: &str| {
            edge.attributes.get(k).copied().ok_or_else(|| {
                Error::InvalidGraph(format!(
                    "edge has no '{k}' attribute: not a terrain graph (see agvplan terrain)"
                ))
            })
        };
        Ok(Self {
            distance: edge.distance,
            max_slope: edge.max_slope.ok_or_else(|| {
                Error::InvalidGraph("edge has no max_slope: not a terrain graph".into())
            })?,
            wetness: attr("wetness")?,
            vegetation: attr("vegetation")?,
            exposure: attr("exposure")?,
            roughness: attr("roughness")?,
            loose: attr("loose")?,
            stream: attr("stream")?,
        })
    }

    /// Writes the conditions on an edge: distance, max slope and the [`HIDDEN_ATTRIBUTES`].
    pub fn write_to(&self, edge: &mut Edge) {
        edge.distance = self.distance;
        edge.max_slope = Some(self.max_slope);
        for (k, v) in HIDDEN_ATTRIBUTES.iter().zip([
            self.wetness,
            self.vegetation,
            self.exposure,
            self.roughness,
            self.loose,
            self.stream,
        ]) {
            edge.attributes.insert((*k).to_string(), v);
        }
    }
}
