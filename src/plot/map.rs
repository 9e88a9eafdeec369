//! Terrain maps a planner can read: hillshade coloured by elevation, the graph's edges (plain
//! or coloured by risk), walks, the mission's start, end and mandatory nodes (as the paper's
//! Figure 1 marks them), a legend, a scale bar and an elevation key, framed on the mission with
//! a margin ([`MapFrame`]).

use super::frame::{risk_colour, shaded, MapFrame};
use super::{draw_error, register_font, write_svg, ImageFormat};
use crate::error::Result;
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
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

/// A walk to draw, with its colour and legend name.
pub struct WalkLayer<'a> {
    /// The walk's nodes.
    pub walk: &'a [NodeId],
    /// Its colour.
    pub color: RGBColor,
    /// Its name in the legend.
    pub name: String,
}

/// What a map shows besides the terrain and the graph.
#[derive(Clone, Copy, Default)]
pub struct MapOptions<'a> {
    /// The mission whose start, end and mandatory nodes are marked (and framed).
    pub mission: Option<&'a Mission>,
    /// Colour edges by their preference as a risk in `[0, 1]` (e.g. predicted take-over
    /// probabilities) instead of plain grey.
    pub risk: bool,
    /// Leave out the waypoints (dots), as the report does.
    pub hide_nodes: bool,
}

/// The frame a map of this mission and these walks uses: around their nodes, or the whole
/// terrain without a mission.
pub fn frame_for(
    t: &Terrain,
    graph: &Graph,
    walks: &[WalkLayer],
    options: &MapOptions,
) -> MapFrame {
    let width = 760;
    match options.mission {
        None => MapFrame::whole(t, width),
        Some(m) => {
            let mut nodes = vec![m.start, m.end];
            nodes.extend(&m.mandatory);
            for l in walks {
                nodes.extend(l.walk);
            }
            MapFrame::around(t, graph, &nodes, width)
        }
    }
}

type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draws the map on `area` in `frame`.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    t: &Terrain,
    graph: &Graph,
    walks: &[WalkLayer],
    options: &MapOptions,
    frame: &MapFrame,
) -> DrawResult<DB> {
    area.fill(&WHITE)?;
    // The map on the left (drawing clipped to it), the key and legend on the right.
    let (map_area, panel) = area.split_horizontally(frame.width);
    let area = &map_area;
    let shade = hillshade(t);
    let (zmin, zmax) = t
        .elevation
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let zspan = (zmax - zmin).max(1e-9);
    // The cells inside the frame, one rectangle each.
    let (rows, cols) = (t.rows(), t.cols());
    let col_range = ((frame.x0 / t.cell_x).floor() as usize).min(cols - 1)
        ..=((frame.x1 / t.cell_x).ceil() as usize).min(cols - 1);
    let row_of = |y: f64| (rows - 1) as f64 - y / t.cell_y;
    let row_range = (row_of(frame.y1).floor().max(0.0) as usize).min(rows - 1)
        ..=(row_of(frame.y0).ceil().max(0.0) as usize).min(rows - 1);
    let (hx, hy) = (0.5 * t.cell_x, 0.5 * t.cell_y);
    for r in row_range {
        for c in col_range.clone() {
            let (x, y) = (c as f64 * t.cell_x, (rows - 1 - r) as f64 * t.cell_y);
            let rgb = shaded((t.elevation[[r, c]] - zmin) / zspan, shade[[r, c]]);
            let rgb = if t.missing.as_ref().is_some_and(|m| m[[r, c]]) {
                [255, 255, 255]
            } else {
                rgb
            };
            let a = frame.pixel((x - hx).max(frame.x0), (y + hy).min(frame.y1));
            let b = frame.pixel((x + hx).min(frame.x1), (y - hy).max(frame.y0));
            area.draw(&Rectangle::new(
                [a, b],
                RGBColor(rgb[0], rgb[1], rgb[2]).filled(),
            ))?;
        }
    }
    let pos = |v: NodeId| {
        let p = graph.node(v).coords.unwrap_or([0.0; 3]);
        frame.pixel(p[0], p[1])
    };
    let line = |e: crate::graph::EdgeId| {
        let (u, v) = graph.endpoints(e);
        let mut pts = vec![pos(u)];
        pts.extend(
            graph
                .edge(e)
                .geometry
                .iter()
                .map(|p| frame.pixel(p[0], p[1])),
        );
        pts.push(pos(v));
        pts
    };
    for e in graph.edge_ids() {
        let style = match (options.risk, graph.edge(e).preference) {
            (true, Some(p)) => {
                let c = risk_colour(p);
                RGBColor(c[0], c[1], c[2]).mix(0.75).stroke_width(2)
            }
            _ => RGBColor(40, 40, 40).mix(0.5).stroke_width(1),
        };
        area.draw(&PathElement::new(line(e), style))?;
    }
    if !options.hide_nodes {
        for v in graph.node_ids() {
            area.draw(&Circle::new(pos(v), 2, RGBColor(20, 20, 20).filled()))?;
        }
    }
    // Earlier walks drawn wider, so a later one on the same edges leaves them visible.
    for (k, layer) in walks.iter().enumerate() {
        let width = 3 + 3 * (walks.len() - 1 - k) as u32;
        let mut pts = vec![];
        for w in layer.walk.windows(2) {
            if let Some(e) = graph.find_edge(w[0], w[1]) {
                let mut l = line(e);
                if graph.endpoints(e).0 != w[0] {
                    l.reverse();
                }
                pts.extend(l);
            }
        }
        area.draw(&PathElement::new(pts, layer.color.stroke_width(width)))?;
    }
    if let Some(m) = options.mission {
        draw_stops(area, m, &pos)?;
    }
    draw_scale_bar(area, frame)?;
    draw_panel(&panel, zmin, zmax, walks, options)?;
    map_area.present()?;
    panel.present()?;
    Ok(())
}

/// Start: a green triangle; end: a red square; mandatory: orange circles, outlined in black.
fn draw_stops<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    m: &Mission,
    pos: &dyn Fn(NodeId) -> (i32, i32),
) -> DrawResult<DB> {
    for &v in &m.mandatory {
        area.draw(&Circle::new(pos(v), 6, ORANGE_STOP.filled()))?;
        area.draw(&Circle::new(pos(v), 6, BLACK.stroke_width(1)))?;
    }
    let (ex, ey) = pos(m.end);
    area.draw(&Rectangle::new(
        [(ex - 7, ey - 7), (ex + 7, ey + 7)],
        END_RED.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(ex - 7, ey - 7), (ex + 7, ey + 7)],
        BLACK.stroke_width(1),
    ))?;
    let (sx, sy) = pos(m.start);
    let tri = vec![(sx, sy - 9), (sx - 8, sy + 6), (sx + 8, sy + 6)];
    area.draw(&Polygon::new(tri.clone(), START_GREEN.filled()))?;
    area.draw(&PathElement::new(
        tri.into_iter()
            .chain(std::iter::once((sx, sy - 9)))
            .collect::<Vec<_>>(),
        BLACK.stroke_width(1),
    ))?;
    Ok(())
}

const START_GREEN: RGBColor = RGBColor(40, 190, 70);
const END_RED: RGBColor = RGBColor(220, 40, 40);
const ORANGE_STOP: RGBColor = RGBColor(250, 160, 20);

fn draw_scale_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    frame: &MapFrame,
) -> DrawResult<DB> {
    let metres = frame.scale_bar_metres();
    let len = (metres * frame.scale).round() as i32;
    let (x, y) = (16, frame.height as i32 - 22);
    area.draw(&Rectangle::new(
        [(x - 6, y - 20), (x + len + 8, y + 10)],
        WHITE.mix(0.8).filled(),
    ))?;
    area.draw(&Rectangle::new([(x, y), (x + len, y + 5)], BLACK.filled()))?;
    area.draw(&Rectangle::new(
        [(x + len / 2, y), (x + len, y + 5)],
        WHITE.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x, y), (x + len, y + 5)],
        BLACK.stroke_width(1),
    ))?;
    let label = if metres >= 1000.0 {
        format!("{} km", metres / 1000.0)
    } else {
        format!("{metres} m")
    };
    area.draw(&Text::new(
        label,
        (x, y - 17),
        ("sans-serif", 13).into_font(),
    ))?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    zmin: f64,
    zmax: f64,
    walks: &[WalkLayer],
    options: &MapOptions,
) -> DrawResult<DB> {
    let x = 14;
    let font = ("sans-serif", 13).into_font();
    area.draw(&Text::new("Elevation (m)", (x, 10), font.clone()))?;
    let (top, height) = (32, 120);
    for i in 0..height {
        let e = 1.0 - f64::from(i) / f64::from(height - 1);
        let c = shaded(e, 0.8);
        area.draw(&Rectangle::new(
            [(x, top + i), (x + 18, top + i + 1)],
            RGBColor(c[0], c[1], c[2]).filled(),
        ))?;
    }
    area.draw(&Rectangle::new(
        [(x, top), (x + 18, top + height)],
        BLACK.stroke_width(1),
    ))?;
    area.draw(&Text::new(
        format!("{zmax:.0}"),
        (x + 24, top - 6),
        font.clone(),
    ))?;
    area.draw(&Text::new(
        format!("{:.0}", 0.5 * (zmin + zmax)),
        (x + 24, top + height / 2 - 6),
        font.clone(),
    ))?;
    area.draw(&Text::new(
        format!("{zmin:.0}"),
        (x + 24, top + height - 8),
        font.clone(),
    ))?;
    let mut y = top + height + 24;
    let entry = |area: &DrawingArea<DB, plotters::coord::Shift>, name: &str, y: i32| {
        area.draw(&Text::new(name.to_string(), (x + 26, y - 7), font.clone()))
    };
    if options.mission.is_some() {
        let (sx, sy) = (x + 9, y);
        area.draw(&Polygon::new(
            vec![(sx, sy - 8), (sx - 7, sy + 5), (sx + 7, sy + 5)],
            START_GREEN.filled(),
        ))?;
        entry(area, "start", y)?;
        y += 22;
        area.draw(&Rectangle::new(
            [(x + 3, y - 6), (x + 15, y + 6)],
            END_RED.filled(),
        ))?;
        entry(area, "end", y)?;
        y += 22;
        area.draw(&Circle::new((x + 9, y), 6, ORANGE_STOP.filled()))?;
        entry(area, "mandatory", y)?;
        y += 22;
    }
    for l in walks {
        area.draw(&PathElement::new(
            vec![(x, y), (x + 18, y)],
            l.color.stroke_width(3),
        ))?;
        entry(area, &l.name, y)?;
        y += 22;
    }
    if options.risk {
        area.draw(&Text::new("Edge risk", (x, y - 6), font.clone()))?;
        y += 16;
        for i in 0..120 {
            let c = risk_colour(f64::from(i) / 119.0);
            area.draw(&Rectangle::new(
                [(x + i, y), (x + i + 1, y + 10)],
                RGBColor(c[0], c[1], c[2]).filled(),
            ))?;
        }
        area.draw(&Text::new("0", (x, y + 12), font.clone()))?;
        area.draw(&Text::new("1", (x + 114, y + 12), font.clone()))?;
    } else {
        area.draw(&PathElement::new(
            vec![(x, y), (x + 18, y)],
            RGBColor(40, 40, 40).mix(0.5).stroke_width(1),
        ))?;
        entry(area, "graph edge", y)?;
    }
    Ok(())
}

/// Writes a map (PNG or SVG by extension).
pub fn write_map(path: &Path, t: &Terrain, graph: &Graph, walks: &[WalkLayer]) -> Result<()> {
    write_map_with(path, t, graph, walks, &MapOptions::default())
}

/// Writes a map with options (mission marks, risk colours), framed by [`frame_for`].
pub fn write_map_with(
    path: &Path,
    t: &Terrain,
    graph: &Graph,
    walks: &[WalkLayer],
    options: &MapOptions,
) -> Result<()> {
    register_font();
    let frame = frame_for(t, graph, walks, options);
    let size = frame.size();
    match ImageFormat::of(path)? {
        ImageFormat::Png => {
            let area = BitMapBackend::new(path, size).into_drawing_area();
            draw(&area, t, graph, walks, options, &frame).map_err(|e| draw_error(path, e))
        }
        ImageFormat::Svg => write_svg(path, size, |area| {
            draw(&area, t, graph, walks, options, &frame)
        }),
    }
}

/// The map as an SVG string (for the HTML report), and its frame.
pub fn map_svg(
    t: &Terrain,
    graph: &Graph,
    options: &MapOptions,
    frame: &MapFrame,
) -> Result<String> {
    register_font();
    let mut text = String::new();
    {
        let area =
            plotters::backend::SVGBackend::with_string(&mut text, frame.size()).into_drawing_area();
        draw(&area, t, graph, &[], options, frame)
            .map_err(|e| crate::error::Error::Internal(format!("drawing the map: {e}")))?;
    }
    Ok(text)
}
