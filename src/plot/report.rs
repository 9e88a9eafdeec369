//! The interactive mission report: one self-contained HTML file (no network, no library) with
//! the map (the same drawing as the static maps: hillshade, risk-coloured edges, the mission's
//! marks, scale bar, elevation key), the exact Pareto front as a chart with the distance-only,
//! lex and probe points marked, and the walk of the selected point drawn on the map with its
//! numbers. Click a point, or use the arrow keys, to select another.

use super::frame::MapFrame;
use super::map::{map_svg, MapOptions};
use crate::error::Result;
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::front::MarkedFront;
use crate::terrain::Terrain;
use serde_json::json;

/// The report's script: the front chart (shared with the planner page) and the report's own.
pub const SCRIPT: &str = concat!(
    include_str!("../../assets/report/front_chart.js"),
    include_str!("../../assets/report/report.js")
);
/// The front chart alone (`frontChart(svg, points, select)`), for the planner page.
pub const FRONT_CHART_SCRIPT: &str = include_str!("../../assets/report/front_chart.js");

/// The report's HTML.
pub fn report_html(
    title: &str,
    terrain: &Terrain,
    graph: &Graph,
    mission: &Mission,
    marked: &MarkedFront,
) -> Result<String> {
    let mut nodes: Vec<NodeId> = vec![mission.start, mission.end];
    nodes.extend(&mission.mandatory);
    for p in &marked.front.points {
        nodes.extend(&p.walk);
    }
    let frame = MapFrame::around(terrain, graph, &nodes, 600);
    let risk = graph.edge_ids().all(|e| {
        graph
            .edge(e)
            .preference
            .is_some_and(|p| (0.0..=1.0).contains(&p))
    });
    let options = MapOptions {
        mission: Some(mission),
        risk,
        hide_nodes: true,
    };
    let map = map_svg(terrain, graph, &options, &frame)?;
    let (shortest, lex, probe) = (marked.shortest(), marked.lex(), marked.probe());
    let mut initial = 0;
    let points: Vec<serde_json::Value> = marked
        .front
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let marks: Vec<&str> = [("shortest", shortest), ("lex", lex), ("probe", probe)]
                .into_iter()
                .filter(|(_, q)| std::ptr::eq(*q, p))
                .map(|(n, _)| n)
                .collect();
            if std::ptr::eq(lex, p) {
                initial = i;
            }
            json!({
                "distance": p.distance,
                "preference": p.preference,
                "marks": marks,
                "labels": graph.walk_labels(&p.walk),
                "path": walk_pixels(graph, &p.walk, &frame),
            })
        })
        .collect();
    let data = json!({ "points": points, "initial": initial, "eps": marked.eps });
    let data = data.to_string().replace("</", "<\\/");
    let (w, h) = frame.size();
    // Labels and the title come from the user's files: text, never markup.
    let title = super::escape::html(title);
    let stops = super::escape::html(&format!(
        "start {}, end {}, mandatory {}",
        graph.label(mission.start),
        graph.label(mission.end),
        mission
            .mandatory
            .iter()
            .map(|&v| graph.label(v))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    // Only the report's own script runs, and nothing is fetched: the policy allows the inline
    // script by its hash, inline styles and the map's data: image, and nothing else.
    let csp = format!(
        "default-src 'none'; script-src 'sha256-{}'; style-src 'unsafe-inline'; img-src data:",
        script_hash()
    );
    Ok(format!(
        r##"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{csp}">
<title>{title}</title>
<style>
body {{ font-family: "DejaVu Sans", Arial, sans-serif; margin: 16px; color: #222; }}
h1 {{ font-size: 20px; margin: 0 0 4px 0; }}
.row {{ display: flex; gap: 20px; align-items: flex-start; flex-wrap: wrap; }}
.map {{ position: relative; width: {w}px; height: {h}px; border: 1px solid #ccc; }}
.map svg {{ position: absolute; left: 0; top: 0; }}
#walk {{ fill: none; stroke: #0050ff; stroke-width: 4; stroke-linejoin: round; opacity: 0.9; }}
.pt {{ fill: #555; cursor: pointer; }}
.pt.selected {{ fill: #0050ff; stroke: #000; stroke-width: 2; }}
.tick {{ font-size: 11px; }}
table {{ border-collapse: collapse; margin-top: 8px; }}
td {{ padding: 2px 10px 2px 0; }}
#sel-walk {{ font-size: 11px; color: #555; max-width: 460px; word-wrap: break-word; }}
.key span {{ display: inline-block; width: 12px; height: 12px; border-radius: 6px; border: 2px solid; margin: 0 4px 0 10px; vertical-align: middle; }}
</style></head>
<body>
<h1>{title}</h1>
<p>{stops}. The exact Pareto front of distance and preference; the lex point (within {eps_pct}% of the shortest distance) is selected first.
Click a point or use the arrow keys.</p>
<div class="row">
<div class="map" id="map">{map}<svg width="{w}" height="{h}" viewBox="0 0 {w} {h}"><path id="walk" d=""/></svg></div>
<div>
<svg id="chart" width="460" height="340" viewBox="0 0 460 340"></svg>
<div class="key"><span style="border-color:#d62728"></span>distance only (PCO)<span style="border-color:#1f77b4"></span>lex<span style="border-color:#9467bd"></span>probe (PCMCO)</div>
<table>
<tr><td>point</td><td id="sel-index"></td></tr>
<tr><td>distance</td><td id="sel-distance"></td></tr>
<tr><td>preference</td><td id="sel-preference"></td></tr>
<tr><td>marks</td><td id="sel-marks"></td></tr>
<tr><td>walk</td><td id="sel-steps"></td></tr>
</table>
<p id="sel-walk"></p>
</div></div>
<script id="report-data" type="application/json">{data}</script>
<script>{SCRIPT}</script>
</body></html>
"##,
        eps_pct = marked.eps * 100.0,
    ))
}

/// The base64 SHA-256 of the report's script, as a Content-Security-Policy source.
fn script_hash() -> String {
    use base64::Engine;
    use sha2::Digest;
    base64::engine::general_purpose::STANDARD.encode(sha2::Sha256::digest(SCRIPT.as_bytes()))
}

/// The pixel path of a walk on the map, through each edge's shape, to a tenth of a pixel.
fn walk_pixels(graph: &Graph, walk: &[NodeId], frame: &MapFrame) -> Vec<[f64; 2]> {
    let at = |x: f64, y: f64| {
        let (a, b) = frame.px(x, y);
        [(a * 10.0).round() / 10.0, (b * 10.0).round() / 10.0]
    };
    let node = |v: NodeId| {
        let c = graph.node(v).coords.unwrap_or([0.0; 3]);
        at(c[0], c[1])
    };
    let mut out = vec![node(walk[0])];
    for w in walk.windows(2) {
        if let Some(e) = graph.find_edge(w[0], w[1]) {
            let mut shape: Vec<[f64; 2]> = graph
                .edge(e)
                .geometry
                .iter()
                .map(|p| at(p[0], p[1]))
                .collect();
            if graph.endpoints(e).0 != w[0] {
                shape.reverse();
            }
            out.extend(shape);
        }
        out.push(node(w[1]));
    }
    out
}
