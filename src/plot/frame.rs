//! The frame of a map: which part of the terrain it shows (the mission's extent with a margin,
//! or everything) and how terrain metres become pixels. The static maps and the HTML report
//! share it, so the report's walk lies exactly on its map.

use crate::graph::{Graph, NodeId};
use crate::terrain::Terrain;
use serde::Serialize;

/// Width of the side panel (elevation key and legend), pixels.
pub const PANEL_WIDTH: u32 = 190;

/// A rectangle of the terrain `[x0, x1] x [y0, y1]` (metres) drawn `scale` pixels a metre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapFrame {
    /// West edge, metres.
    pub x0: f64,
    /// South edge, metres.
    pub y0: f64,
    /// East edge, metres.
    pub x1: f64,
    /// North edge, metres.
    pub y1: f64,
    /// Pixels per metre.
    pub scale: f64,
    /// Width of the map area, pixels.
    pub width: u32,
    /// Height of the map area, pixels.
    pub height: u32,
}

impl MapFrame {
    /// The whole terrain, `width` pixels wide.
    pub fn whole(t: &Terrain, width: u32) -> Self {
        let (w, h) = t.extent();
        Self::of(0.0, 0.0, w, h, width)
    }

    /// The box around `nodes` of `graph` with a margin of a sixth of its size (at least
    /// 400 m), kept inside the terrain, `width` pixels wide.
    pub fn around(t: &Terrain, graph: &Graph, nodes: &[NodeId], width: u32) -> Self {
        let (w, h) = t.extent();
        let pts: Vec<[f64; 3]> = nodes.iter().filter_map(|&v| graph.node(v).coords).collect();
        if pts.is_empty() {
            return Self::whole(t, width);
        }
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for p in &pts {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
        let margin = ((x1 - x0).max(y1 - y0) / 6.0).max(400.0);
        Self::of(
            (x0 - margin).max(0.0),
            (y0 - margin).max(0.0),
            (x1 + margin).min(w),
            (y1 + margin).min(h),
            width,
        )
    }

    fn of(x0: f64, y0: f64, x1: f64, y1: f64, width: u32) -> Self {
        let span_x = (x1 - x0).max(1e-9);
        let scale = f64::from(width) / span_x;
        Self {
            x0,
            y0,
            x1,
            y1,
            scale,
            width,
            height: ((y1 - y0) * scale).round().max(1.0) as u32,
        }
    }

    /// Pixel position of a terrain point (y grows downwards).
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        ((x - self.x0) * self.scale, (self.y1 - y) * self.scale)
    }

    /// Whole-pixel position, for plotters.
    pub fn pixel(&self, x: f64, y: f64) -> (i32, i32) {
        let (a, b) = self.px(x, y);
        (a.round() as i32, b.round() as i32)
    }

    /// The picture's size: the map area and the side panel.
    pub fn size(&self) -> (u32, u32) {
        (self.width + PANEL_WIDTH, self.height.max(360))
    }

    /// A scale bar length: a round number of metres near a fifth of the width.
    pub fn scale_bar_metres(&self) -> f64 {
        let target = (self.x1 - self.x0) / 5.0;
        let magnitude = 10f64.powf(target.log10().floor());
        [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|k| k * magnitude)
            .filter(|&m| m <= target)
            .fold(magnitude, f64::max)
    }
}

/// Colour of an elevation, `e` in `[0, 1]` from the lowest to the highest: green lowlands to
/// brown heights.
pub fn elevation_colour(e: f64) -> [f64; 3] {
    let e = e.clamp(0.0, 1.0);
    [
        90.0 + 110.0 * e,
        140.0 + 40.0 * e - 60.0 * e * e,
        80.0 + 40.0 * e,
    ]
}

/// The shaded colour of a cell: its elevation colour darkened by the hillshade `s`.
pub fn shaded(e: f64, s: f64) -> [u8; 3] {
    let k = 0.45 + 0.55 * s;
    let c = elevation_colour(e);
    [(c[0] * k) as u8, (c[1] * k) as u8, (c[2] * k) as u8]
}

/// Colour of a risk `r` in `[0, 1]`: green (none) through yellow to red (certain).
pub fn risk_colour(r: f64) -> [u8; 3] {
    let r = r.clamp(0.0, 1.0);
    if r < 0.5 {
        [(60.0 + 390.0 * r) as u8, 170, 60]
    } else {
        [230, (170.0 - 300.0 * (r - 0.5)) as u8, 40]
    }
}
