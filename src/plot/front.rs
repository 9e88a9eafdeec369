//! The picture of a marked Pareto front: the front as a line, and the distance-only, lex and
//! probe points marked on it (`agvplan pareto --plot`).

use super::chart::{write_chart, Chart, Series};
use crate::error::Result;
use crate::planning::front::{FrontPoint, MarkedFront};
use plotters::style::RGBColor;
use std::path::Path;

/// Writes the chart of `marked` as PNG or SVG (by extension; `-`: SVG on standard output).
pub fn write_front_chart(path: &Path, marked: &MarkedFront) -> Result<()> {
    let km = |p: &FrontPoint| (p.distance / 1000.0, p.preference);
    let lex_name = format!("lex, eps = {}", marked.eps);
    let probe_name = format!("PCMCO, {} probe", marked.probe.name());
    let marker = |name, p: &FrontPoint, color| Series {
        name,
        points: vec![km(p)],
        color,
        line: false,
        dashed: false,
    };
    let chart = Chart {
        title: "Pareto front: distance vs preference",
        x_label: "distance / 1000 (km on terrain graphs)",
        y_label: "preference",
        series: vec![
            Series {
                name: "Pareto front",
                points: marked.front.points.iter().map(km).collect(),
                color: RGBColor(60, 60, 60),
                line: true,
                dashed: false,
            },
            marker(
                "distance only (PCO)",
                marked.shortest(),
                RGBColor(200, 40, 40),
            ),
            marker(&lex_name, marked.lex(), RGBColor(40, 100, 200)),
            marker(&probe_name, marked.probe(), RGBColor(30, 150, 60)),
        ],
        diagonal: false,
    };
    write_chart(path, &chart)
}
