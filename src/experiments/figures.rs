//! The experiment's pictures: Pareto fronts per learner, maps with walks, and the learners'
//! calibration curves. Each is written as SVG and PNG.

use super::benchmark::Instance;
use super::runs::{graph_for, Learners, Source, TABLE_PROBE};
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::learn::metrics::ReliabilityBin;
use crate::planning::{pareto_front, solve, Objective, SolveSettings};
use crate::plot::chart::{write_chart, Chart, Series};
use crate::plot::map::{write_map_with, MapOptions, WalkLayer};
use crate::terrain::Terrain;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

const FORMATS: [&str; 2] = ["svg", "png"];

/// Curve colours, one per learner, then the oracle's.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(40, 100, 200),
    RGBColor(230, 140, 20),
    RGBColor(120, 60, 170),
    RGBColor(200, 60, 120),
    RGBColor(30, 150, 60),
    RGBColor(90, 90, 90),
    RGBColor(20, 170, 190),
    RGBColor(160, 120, 40),
];

fn both(dir: &Path, stem: &str) -> Vec<PathBuf> {
    FORMATS
        .iter()
        .map(|e| dir.join(format!("{stem}.{e}")))
        .collect()
}

/// Pareto fronts of one instance under the network's, logistic regression's and the oracle's
/// preferences (distance in km against expected interventions as each source predicts them).
pub fn pareto_fronts(
    dir: &Path,
    graph: &Graph,
    instance: &Instance,
    learners: &Learners,
) -> Result<Vec<PathBuf>> {
    let mission = instance.mission(graph)?;
    let w = instance.weather;
    let mut series = Vec::new();
    let curves: Vec<(String, Source)> = learners
        .with_oracle("oracle (true probabilities)")
        .into_iter()
        .map(|(name, s)| match s {
            Source::Learner(_) => (format!("{name} (as it predicts)"), s),
            _ => (name, s),
        })
        .collect();
    for (k, (name, source)) in curves.iter().enumerate() {
        let source = *source;
        let g = graph_for(graph, source, learners, w)?;
        let front = pareto_front(&g, &mission)?;
        series.push(Series {
            name,
            points: front
                .points
                .iter()
                .map(|p| (p.distance / 1000.0, p.preference))
                .collect(),
            color: PALETTE[k % PALETTE.len()],
            line: true,
            dashed: false,
        });
    }
    let title = format!(
        "Instance {} ({}, weather {},{},{}, {} mandatory)",
        instance.id,
        instance.group,
        w.rain,
        w.fog,
        w.wind,
        instance.mandatory.len()
    );
    let chart = Chart {
        title: &title,
        x_label: "distance (km)",
        y_label: "expected interventions (as predicted)",
        series,
        diagonal: false,
    };
    let paths = both(dir, &format!("pareto-instance-{}", instance.id));
    for p in &paths {
        write_chart(p, &chart)?;
    }
    Ok(paths)
}

/// A map of the terrain with the PCO walk (red) and the NN + PCMCO walk (blue) of an instance.
pub fn walk_map(
    dir: &Path,
    terrain: &Terrain,
    graph: &Graph,
    instance: &Instance,
    learners: &Learners,
) -> Result<Vec<PathBuf>> {
    let mission = instance.mission(graph)?;
    let pco = solve(
        graph,
        &mission,
        &SolveSettings::default().lp_bound(crate::planning::LpBound::Never),
    )?;
    let g = graph_for(graph, Source::Learner(0), learners, instance.weather)?;
    let nn = solve(
        &g,
        &mission,
        &SolveSettings::default()
            .objective(Objective::Probe)
            .probe(TABLE_PROBE)
            .lp_bound(crate::planning::LpBound::Never),
    )?;
    let (Some(a), Some(b)) = (pco.plan, nn.plan) else {
        return Err(Error::Internal(format!(
            "instance {}: no walk to draw",
            instance.id
        )));
    };
    let layers = [
        WalkLayer {
            walk: &a.walk,
            color: RGBColor(210, 30, 30),
            name: "PCO (distance)".into(),
        },
        WalkLayer {
            walk: &b.walk,
            color: RGBColor(30, 80, 220),
            name: format!("PCMCO ({})", learners.list[0].name),
        },
    ];
    let paths = both(dir, &format!("map-instance-{}", instance.id));
    let options = MapOptions {
        mission: Some(&mission),
        ..MapOptions::default()
    };
    for p in &paths {
        write_map_with(p, terrain, graph, &layers, &options)?;
    }
    Ok(paths)
}

/// Reliability curves of both learners on their test split.
pub fn calibration(
    dir: &Path,
    network: &[ReliabilityBin],
    logistic: &[ReliabilityBin],
) -> Result<Vec<PathBuf>> {
    let pts = |bins: &[ReliabilityBin]| {
        bins.iter()
            .filter(|b| b.count > 0)
            .map(|b| (b.mean_predicted, b.observed_rate))
            .collect::<Vec<_>>()
    };
    let chart = Chart {
        title: "Calibration on the test split",
        x_label: "predicted probability of feasible",
        y_label: "observed feasible rate",
        series: vec![
            Series {
                name: "network (MLP)",
                points: pts(network),
                color: RGBColor(40, 100, 200),
                line: true,
                dashed: false,
            },
            Series {
                name: "logistic regression",
                points: pts(logistic),
                color: RGBColor(230, 140, 20),
                line: true,
                dashed: false,
            },
        ],
        diagonal: true,
    };
    let paths = both(dir, "reliability");
    for p in &paths {
        write_chart(p, &chart)?;
    }
    Ok(paths)
}
