//! A terrain map: hillshade, the graph's edges and waypoints, and optional walks on top.

use super::{draw_error, write_svg, ImageFormat};
use crate::error::Result;
use crate::graph::{Graph, NodeId};
use crate::terrain::Terrain;
use plotters::prelude::*;
use std::path::Path;

/// Hillshade in `[0, 1]` (sun from the north-west at 45 degrees).
pub fn hillshade(t: &Terrain) -> ndarray::Array2<f64> {
    let (rows, cols) = (t.rows(), t.cols());
    let z = &t.elevation;
    let (az, alt) = (315f64.to_radians(), 45f64.to_radians());
    ndarray::Array2::from_shape_fn((rows, cols), |(r, c)| {
        let (r0, r1) = (r.saturating_sub(1), (r + 1).min(rows - 1));
        let (c0, c1) = (c.saturating_sub(1), (c + 1).min(cols - 1));
        let dzdx = (z[[r, c1]] - z[[r, c0]]) / ((c1 - c0) as f64 * t.cell_x);
        // Rows grow southward; north is -row.
        let dzdy = (z[[r0, c]] - z[[r1, c]]) / ((r1 - r0) as f64 * t.cell_y);
        let slope = dzdx.hypot(dzdy).atan();
        let aspect = dzdy.atan2(-dzdx);
        let shade = alt.sin() * slope.cos() + alt.cos() * slope.sin() * (az - aspect).cos();
        shade.clamp(0.0, 1.0)
    })
}

/// A walk to draw, with its colour.
pub struct WalkLayer<'a> {
    /// The walk's nodes.
    pub walk: &'a [NodeId],
    /// Its colour.
    pub color: RGBColor,
}

fn draw<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    t: &Terrain,
    graph: &Graph,
    walks: &[WalkLayer],
    scale: f64,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    area.fill(&WHITE)?;
    let shade = hillshade(t);
    let (zmin, zmax) = t
        .elevation
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let px = |x: f64, y: f64| -> (i32, i32) {
        let (_, h) = t.extent();
        (
            (x / t.cell_x * scale) as i32,
            ((h - y) / t.cell_y * scale) as i32,
        )
    };
    let cell = scale.ceil() as i32;
    for r in 0..t.rows() {
        for c in 0..t.cols() {
            let e = (t.elevation[[r, c]] - zmin) / (zmax - zmin).max(1e-9);
            let s = shade[[r, c]];
            // Green lowlands to brown heights, shaded.
            let base = [
                (90.0 + 110.0 * e),
                (140.0 + 40.0 * e - 60.0 * e * e),
                (80.0 + 40.0 * e),
            ];
            let k = 0.45 + 0.55 * s;
            let color = RGBColor(
                (base[0] * k) as u8,
                (base[1] * k) as u8,
                (base[2] * k) as u8,
            );
            let (x0, y0) = ((c as f64 * scale) as i32, (r as f64 * scale) as i32);
            area.draw(&Rectangle::new(
                [(x0, y0), (x0 + cell, y0 + cell)],
                color.filled(),
            ))?;
        }
    }
    let pos = |v: NodeId| {
        let p = graph.node(v).coords.unwrap_or([0.0; 3]);
        px(p[0], p[1])
    };
    for e in graph.edge_ids() {
        let (u, v) = graph.endpoints(e);
        area.draw(&PathElement::new(
            vec![pos(u), pos(v)],
            RGBColor(40, 40, 40).mix(0.55),
        ))?;
    }
    for v in graph.node_ids() {
        area.draw(&Circle::new(pos(v), 2, RGBColor(20, 20, 20).filled()))?;
    }
    for layer in walks {
        let pts: Vec<(i32, i32)> = layer.walk.iter().map(|&v| pos(v)).collect();
        area.draw(&PathElement::new(pts, layer.color.stroke_width(3)))?;
    }
    area.present()?;
    Ok(())
}

/// Writes a map of the terrain and graph (PNG or SVG by extension), about 900 pixels wide.
pub fn write_map(path: &Path, t: &Terrain, graph: &Graph, walks: &[WalkLayer]) -> Result<()> {
    let scale = (900.0 / t.cols() as f64).max(1.0);
    let size = (
        (t.cols() as f64 * scale) as u32,
        (t.rows() as f64 * scale) as u32,
    );
    match ImageFormat::of(path)? {
        ImageFormat::Png => draw(
            BitMapBackend::new(path, size).into_drawing_area(),
            t,
            graph,
            walks,
            scale,
        )
        .map_err(|e| draw_error(path, e)),
        ImageFormat::Svg => write_svg(path, size, |area| draw(area, t, graph, walks, scale)),
    }
}
