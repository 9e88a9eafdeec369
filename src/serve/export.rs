//! Downloads of the current plan (`POST /api/export/{format}`) and the graph's map
//! (`GET /api/graphs/{name}/map.svg`): the files the command line writes, from the same
//! writers (`--geojson`, `--nav2-route`, `--nav2-graph`, `agvplan report`, `solve --json`).

use super::request::{PlanJob, PlanRequest};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::io::json::GraphDocument;
use crate::mission::Mission;
use crate::planning::front::MarkedFront;
use crate::planning::report::SolveReport;
use crate::planning::settings::DEFAULT_EPS;
use crate::planning::{pareto_front_within, solve, FrontMethod, Replanner};
use crate::plot::frame::MapFrame;
use crate::plot::map::{map_svg, MapOptions};
use crate::terrain::{terrain_of, Terrain};

/// What `POST /api/export/{format}` can write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// The plan as GeoJSON (`--geojson`).
    Geojson,
    /// The walk as Nav2 route ids (`--nav2-route`).
    Nav2Route,
    /// The graph as a Nav2 route graph (`--nav2-graph`).
    Nav2Graph,
    /// The interactive HTML report of the mission (`agvplan report`).
    Report,
    /// The JSON plan (`solve --json`).
    Plan,
}

impl ExportFormat {
    /// The format named in the path.
    pub fn parse(name: &str) -> Result<Self> {
        Ok(match name {
            "geojson" => Self::Geojson,
            "nav2-route" => Self::Nav2Route,
            "nav2-graph" => Self::Nav2Graph,
            "report" => Self::Report,
            "plan" => Self::Plan,
            other => {
                return Err(Error::setting(
                    "format",
                    format!(
                        "unknown export '{}' (geojson, nav2-route, nav2-graph, report, plan)",
                        other.escape_debug()
                    ),
                ))
            }
        })
    }

    /// The file's media type and name.
    pub fn file(self) -> (&'static str, &'static str) {
        match self {
            Self::Geojson => ("application/geo+json", "agvplan-plan.geojson"),
            Self::Nav2Route => ("application/json", "agvplan-route.json"),
            Self::Nav2Graph => ("application/geo+json", "agvplan-route-graph.geojson"),
            Self::Report => ("text/html; charset=utf-8", "agvplan-report.html"),
            Self::Plan => ("application/json", "agvplan-plan.json"),
        }
    }
}

/// The request's plan (a replan if it has the replanning fields), on the graph it ends on.
fn planned(request: &PlanRequest, job: PlanJob) -> Result<(Graph, Mission, SolveReport)> {
    if !request.is_replan() {
        let report = solve(&job.graph, &job.mission, &job.settings)?;
        return Ok((job.graph, job.mission, report));
    }
    let changes = request.replan_request(&job)?;
    let mut planner = Replanner::new(job.graph, &job.settings)?;
    planner.plan(&job.mission)?;
    let (mission, report) = planner.replan(&changes)?;
    Ok((planner.graph().clone(), mission, report))
}

/// The file of `format` for `request` (checked into `job`, on the graph document `doc`).
pub fn export(
    format: ExportFormat,
    request: &PlanRequest,
    job: PlanJob,
    doc: &GraphDocument,
) -> Result<Vec<u8>> {
    if format == ExportFormat::Nav2Graph {
        return Ok(crate::io::nav2::write(doc, &job.graph).into_bytes());
    }
    let settings = job.settings;
    let (graph, mission, report) = planned(request, job)?;
    if format == ExportFormat::Plan {
        return Ok(format!("{:#}\n", report.to_json(&graph)).into_bytes());
    }
    if format == ExportFormat::Report {
        let terrain = terrain(doc)?;
        let front = pareto_front_within(
            &graph,
            &mission,
            FrontMethod::Auto,
            settings.memory_limit,
            settings.time_limit,
            settings.cancel,
        )?;
        let eps = request.eps.unwrap_or(DEFAULT_EPS);
        let marked = MarkedFront::new(&graph, &mission, front, eps, settings.probe)?;
        let html =
            crate::plot::report::report_html(&request.graph, &terrain, &graph, &mission, &marked)?;
        return Ok(html.into_bytes());
    }
    let plan = report
        .plan
        .as_ref()
        .ok_or_else(|| Error::InvalidMission(format!("no plan to export ({:?})", report.status)))?;
    Ok(match format {
        ExportFormat::Geojson => {
            let status = serde_json::json!(report.status);
            let status = status.as_str().unwrap_or("unknown");
            crate::plot::geojson::plan_geojson(doc, &graph, &mission, plan, status)?.into_bytes()
        }
        _ => {
            let route = crate::io::nav2::route(&graph, &plan.walk)?;
            format!("{route:#}\n").into_bytes()
        }
    })
}

/// The terrain a graph was built on, or an error saying it has none.
fn terrain(doc: &GraphDocument) -> Result<Terrain> {
    terrain_of(doc)?.ok_or_else(|| {
        Error::InvalidGraph("the graph does not say which DEM it was built on: no map".into())
    })
}

/// The frame of the whole graph on its terrain, 900 pixels wide, if it has a terrain.
pub fn graph_frame(doc: &GraphDocument) -> Result<Option<(Terrain, MapFrame)>> {
    let Some(t) = terrain_of(doc)? else {
        return Ok(None);
    };
    let nodes: Vec<_> = doc.graph.node_ids().collect();
    let frame = MapFrame::around(&t, &doc.graph, &nodes, 900);
    Ok(Some((t, frame)))
}

/// The graph's map (hillshade and edges, the report's drawing) as SVG.
pub fn map(doc: &GraphDocument) -> Result<String> {
    let (t, frame) = graph_frame(doc)?.ok_or_else(|| {
        Error::InvalidGraph("the graph does not say which DEM it was built on: no map".into())
    })?;
    let options = MapOptions {
        mission: None,
        risk: false,
        hide_nodes: true,
    };
    map_svg(&t, &doc.graph, &options, &frame)
}
