//! Charts: a Pareto front with marked points, and reliability (calibration) curves.

use super::{draw_error, register_font, write_svg, ImageFormat};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A named, coloured set of points drawn as a line with markers.
pub struct Series<'a> {
    /// The legend's text.
    pub name: &'a str,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
    /// The colour of line and markers.
    pub color: RGBColor,
    /// Join the points with a line (a front, a curve) or not (marked points).
    pub line: bool,
    /// Draw the line dashed (a bound beside measured curves, such as a ceiling).
    pub dashed: bool,
}

/// An x-y chart with a legend; `diagonal` adds the line `y = x` (for calibration curves).
pub struct Chart<'a> {
    /// The caption.
    pub title: &'a str,
    /// The x axis's label.
    pub x_label: &'a str,
    /// The y axis's label.
    pub y_label: &'a str,
    /// The series, drawn in order.
    pub series: Vec<Series<'a>>,
    /// Draw `y = x`.
    pub diagonal: bool,
}

fn draw<DB: DrawingBackend>(
    area: DrawingArea<DB, Shift>,
    chart: &Chart,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    area.fill(&WHITE)?;
    let all: Vec<(f64, f64)> = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = all.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    );
    if chart.diagonal {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        let m = ((b - a) * 0.05).max(1e-9);
        (a - m, b + m)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let mut c = ChartBuilder::on(&area)
        .caption(chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    c.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .label_style(("sans-serif", 14))
        .draw()?;
    if chart.diagonal {
        c.draw_series(LineSeries::new(
            vec![(0.0, 0.0), (1.0, 1.0)],
            BLACK.mix(0.3),
        ))?
        .label("perfect calibration")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.mix(0.3)));
    }
    for (i, s) in chart.series.iter().enumerate() {
        let color = s.color;
        // Marked points shrink in drawing order, so coinciding marks stay visible.
        let radius = if s.line {
            3
        } else {
            (11 - 2 * i as i32).max(4)
        };
        if s.line && s.dashed {
            c.draw_series(DashedLineSeries::new(
                s.points.clone(),
                8,
                6,
                color.stroke_width(2),
            ))?;
        } else if s.line {
            c.draw_series(LineSeries::new(s.points.clone(), color.stroke_width(2)))?;
        }
        c.draw_series(
            s.points
                .iter()
                .map(|&p| Circle::new(p, radius, color.filled())),
        )?
        .label(s.name)
        .legend(move |(x, y)| Circle::new((x + 9, y), 5, color.filled()));
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    area.present()?;
    Ok(())
}

/// Writes the chart as PNG or SVG (by extension; `-`: SVG on standard output), 900 x 600
/// pixels.
pub fn write_chart(path: &Path, chart: &Chart) -> Result<()> {
    register_font();
    let size = (900, 600);
    match ImageFormat::of(path)? {
        ImageFormat::Png => draw(BitMapBackend::new(path, size).into_drawing_area(), chart)
            .map_err(|e| draw_error(path, e)),
        ImageFormat::Svg => write_svg(path, size, |area| draw(area, chart)),
    }
}
