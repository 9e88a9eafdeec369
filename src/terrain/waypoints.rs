//! Waypoint graphs on a terrain: Poisson-disc waypoints, Delaunay edges (spade), filtered by the
//! vehicle's slope limit and a length bound, restricted to the largest connected component, with
//! each edge's visible features and hidden attributes computed from its terrain profile.

use super::conditions::{EdgeConditions, HIDDEN_ATTRIBUTES};
use super::fields::{HiddenFields, LooseGround};
use super::Terrain;
use crate::error::{Error, Result};
use crate::graph::{Edge, Graph, GraphBuilder};
use crate::io::json::GraphDocument;
use petgraph::unionfind::UnionFind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spade::{DelaunayTriangulation, Point2, Triangulation};

/// Parameters of the waypoint graph. Defaults: 300 waypoints, Delaunay edges at most 2.5 times
/// the waypoint spacing and every pair within 2.6 spacings, slope limit 25 degrees, seed 1.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WaypointParams {
    /// Waypoints sampled.
    pub waypoints: usize,
    /// Longest Delaunay edge, as a multiple of the waypoint spacing.
    pub max_edge_factor: f64,
    /// Every pair of waypoints closer than this multiple of the spacing is joined too, besides
    /// the Delaunay edges: alternative routes around a hazard.
    pub link_factor: f64,
    /// Edges whose profile is steeper than this (degrees) are impassable and dropped.
    pub max_slope: f64,
    /// Seed of the sampling and of the hidden fields.
    pub seed: u64,
    /// How loose ground depends on the observable terrain (default [`LooseGround::default`]).
    pub loose_ground: LooseGround,
}

impl Default for WaypointParams {
    fn default() -> Self {
        Self {
            waypoints: 300,
            max_edge_factor: 2.5,
            link_factor: 2.6,
            max_slope: 25.0,
            seed: 1,
            loose_ground: LooseGround::default(),
        }
    }
}

/// Every pair `(i, j)`, `i < j`, of points closer than `radius` (a bucket grid of `radius`
/// cells: `O(n)` for points spread as a Poisson disc sample).
fn pairs_within(pts: &[[f64; 2]], radius: f64) -> Vec<(usize, usize)> {
    if radius <= 0.0 || pts.is_empty() {
        return Vec::new();
    }
    let key = |p: &[f64; 2]| {
        (
            (p[0] / radius).floor() as i64,
            (p[1] / radius).floor() as i64,
        )
    };
    let mut buckets: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    for (i, p) in pts.iter().enumerate() {
        buckets.entry(key(p)).or_default().push(i);
    }
    let mut out = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        let (kx, ky) = key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &j in buckets.get(&(kx + dx, ky + dy)).into_iter().flatten() {
                    if j > i && (pts[j][0] - p[0]).hypot(pts[j][1] - p[1]) < radius {
                        out.push((i, j));
                    }
                }
            }
        }
    }
    out
}

/// Poisson-disc sampling by dart throwing: uniform candidates, kept when `allowed` and at
/// least `radius` from every kept point, until `count` points or 20,000 consecutive
/// rejections.
pub fn poisson_disc(
    width: f64,
    height: f64,
    radius: f64,
    count: usize,
    seed: u64,
    allowed: impl Fn([f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cell = radius / std::f64::consts::SQRT_2;
    let (gw, gh) = (
        (width / cell).ceil() as usize + 1,
        (height / cell).ceil() as usize + 1,
    );
    let mut grid: Vec<Option<usize>> = vec![None; gw * gh];
    let mut pts: Vec<[f64; 2]> = Vec::new();
    let mut misses = 0;
    while pts.len() < count && misses < 20_000 {
        let p = [rng.random::<f64>() * width, rng.random::<f64>() * height];
        let (gx, gy) = ((p[0] / cell) as usize, (p[1] / cell) as usize);
        let mut ok = allowed(p);
        'scan: for y in gy.saturating_sub(2)..=(gy + 2).min(gh - 1) {
            for x in gx.saturating_sub(2)..=(gx + 2).min(gw - 1) {
                if let Some(i) = grid[y * gw + x] {
                    if (pts[i][0] - p[0]).hypot(pts[i][1] - p[1]) < radius {
                        ok = false;
                        break 'scan;
                    }
                }
            }
        }
        if ok {
            grid[gy * gw + gx] = Some(pts.len());
            pts.push(p);
            misses = 0;
        } else {
            misses += 1;
        }
    }
    pts
}

/// Vegetation density (0..1) from which a stand counts as dense: it blocks the LIDAR in fog.
pub const DENSE_VEGETATION: f64 = 0.7;

/// Largest catchment, km², at a waypoint: none sits in a stream channel.
pub const FIRM_CATCHMENT: f64 = 0.3;

/// Largest exposure (percentile) at a waypoint: none sits on a crest.
pub const OPEN_EXPOSURE: f64 = 0.9;

/// Percentile of the loose-ground residual field from which no waypoint is placed (a tenth of
/// the area, in spots of a few tens of metres): waypoints sit where the vehicle has stood.
pub const LOOSE_GROUND: f64 = 0.9;

/// Whether the segment `a -> b`, sampled every half cell, passes by a cell without data.
fn crosses_missing(t: &Terrain, a: [f64; 2], b: [f64; 2]) -> bool {
    if t.missing.is_none() {
        return false;
    }
    let flat = (b[0] - a[0]).hypot(b[1] - a[1]);
    let n = ((flat / (0.5 * t.cell_x.min(t.cell_y))).ceil() as usize).max(1);
    (0..=n).any(|i| {
        let f = i as f64 / n as f64;
        t.is_missing_near(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
    })
}

/// Samples the terrain along `a -> b` every half cell (bilinear interpolation; the largest
/// stream crossed from the cells around each sample).
pub fn profile(t: &Terrain, fields: &HiddenFields, a: [f64; 2], b: [f64; 2]) -> EdgeConditions {
    let flat = (b[0] - a[0]).hypot(b[1] - a[1]);
    let step = 0.5 * t.cell_x.min(t.cell_y);
    let n = ((flat / step).ceil() as usize).max(1);
    let at = |i: usize| {
        let f = i as f64 / n as f64;
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    };
    let (mut distance, mut max_slope) = (0.0, 0.0f64);
    let mut slopes = Vec::with_capacity(n);
    let (mut wet, mut dense, mut exposure, mut stream) = (0.0, 0usize, 0.0f64, 0.0f64);
    // The hidden residual of loose ground where the edge is steepest (see `fields`); the first
    // segment always sets it.
    let mut residual = 0.0;
    let mut prev = at(0);
    let mut prev_z = t.elevation_at(prev[0], prev[1]);
    for i in 0..=n {
        let p = at(i);
        wet += t.sample(&fields.wetness, p[0], p[1]);
        if t.sample(&fields.vegetation, p[0], p[1]) >= DENSE_VEGETATION {
            dense += 1;
        }
        stream = stream.max(t.sample_max(&fields.catchment, p[0], p[1]));
        exposure = exposure.max(t.sample(&fields.exposure, p[0], p[1]));
        if i > 0 {
            let z = t.elevation_at(p[0], p[1]);
            let run = (p[0] - prev[0]).hypot(p[1] - prev[1]);
            let rise = z - prev_z;
            distance += run.hypot(rise);
            let s = rise.abs().atan2(run).to_degrees();
            if s > max_slope || i == 1 {
                let mid = [0.5 * (p[0] + prev[0]), 0.5 * (p[1] + prev[1])];
                residual = t.sample(&fields.loose_residual, mid[0], mid[1]);
            }
            max_slope = max_slope.max(s);
            slopes.push(s);
            prev = p;
            prev_z = z;
        }
    }
    let mean = slopes.iter().sum::<f64>() / slopes.len() as f64;
    let var = slopes.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / slopes.len() as f64;
    let roughness = var.sqrt();
    let model = &fields.loose_ground;
    let loose = model.compose(model.susceptibility(max_slope, roughness, stream), residual);
    EdgeConditions {
        distance,
        max_slope,
        wetness: wet / (n + 1) as f64,
        vegetation: dense as f64 / (n + 1) as f64,
        exposure,
        roughness,
        loose,
        stream,
    }
}

/// Builds the waypoint graph of a terrain. Labels are `w0, w1, ...`; coordinates are metres
/// (`x` east, `y` north, `z` elevation).
pub fn waypoint_graph(
    t: &Terrain,
    fields: &HiddenFields,
    params: &WaypointParams,
) -> Result<GraphDocument> {
    if params.waypoints < 3 {
        return Err(Error::setting(
            "waypoints",
            "at least 3 waypoints are needed",
        ));
    }
    if !(params.max_slope > 0.0 && params.max_edge_factor > 0.0) {
        return Err(Error::setting(
            "max_slope",
            "the max slope and the edge factor must be positive",
        ));
    }
    let (w, h) = t.extent();
    let spacing = (w * h / params.waypoints as f64).sqrt();
    // Waypoints on firm, open ground, as a mission planner places them: not on loose ground,
    // in a dense stand, in a stream channel or on a crest. Edges still cross such ground.
    let firm = |p: [f64; 2]| {
        !t.is_missing_near(p[0], p[1])
            && t.sample(&fields.loose_residual, p[0], p[1]) < LOOSE_GROUND
            && t.sample(&fields.vegetation, p[0], p[1]) < DENSE_VEGETATION
            && t.sample_max(&fields.catchment, p[0], p[1]) < FIRM_CATCHMENT
            && t.sample(&fields.exposure, p[0], p[1]) < OPEN_EXPOSURE
    };
    let pts = poisson_disc(w, h, 0.75 * spacing, params.waypoints, params.seed, firm);
    let mut tri: DelaunayTriangulation<Point2<f64>> = DelaunayTriangulation::new();
    let mut index_of_vertex = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        let handle = tri
            .insert(Point2::new(p[0], p[1]))
            .map_err(|e| Error::Internal(format!("Delaunay insertion failed: {e:?}")))?;
        if handle.index() >= index_of_vertex.len() {
            index_of_vertex.resize(handle.index() + 1, usize::MAX);
        }
        index_of_vertex[handle.index()] = i;
    }
    let max_len = params.max_edge_factor * spacing;
    let mut candidates: Vec<(usize, usize)> = tri
        .undirected_edges()
        .map(|e| {
            let [va, vb] = e.vertices();
            let (i, j) = (
                index_of_vertex[va.fix().index()],
                index_of_vertex[vb.fix().index()],
            );
            (i.min(j), i.max(j))
        })
        .collect();
    candidates.extend(pairs_within(&pts, params.link_factor * spacing));
    candidates.sort_unstable();
    candidates.dedup();
    let mut pairs: Vec<(usize, usize, EdgeConditions)> = Vec::new();
    let (mut too_long, mut too_steep, mut no_data) = (0usize, 0usize, 0usize);
    for (i, j) in candidates {
        let (a, b) = (pts[i], pts[j]);
        if (b[0] - a[0]).hypot(b[1] - a[1]) > max_len {
            too_long += 1;
            continue;
        }
        if crosses_missing(t, a, b) {
            no_data += 1;
            continue;
        }
        let prof = profile(t, fields, a, b);
        if prof.max_slope > params.max_slope {
            too_steep += 1;
            continue;
        }
        pairs.push((i, j, prof));
    }
    pairs.sort_by_key(|p| (p.0, p.1));
    // Largest connected component.
    let mut sets = UnionFind::<usize>::new(pts.len());
    for &(i, j, _) in &pairs {
        sets.union(i, j);
    }
    let mut size = vec![0usize; pts.len()];
    let mut smallest = vec![usize::MAX; pts.len()];
    for v in 0..pts.len() {
        let r = sets.find_mut(v);
        size[r] += 1;
        smallest[r] = smallest[r].min(v);
    }
    // Largest component; ties go to the one with the smallest waypoint index.
    let root = (0..pts.len())
        .filter(|&r| size[r] > 0)
        .max_by_key(|&r| (size[r], std::cmp::Reverse(smallest[r])))
        .expect("points");
    let keep: Vec<bool> = (0..pts.len()).map(|v| sets.find_mut(v) == root).collect();
    let mut b = GraphBuilder::new();
    let mut id = vec![None; pts.len()];
    for (v, p) in pts.iter().enumerate() {
        if keep[v] {
            let label = format!("w{}", b.build_len());
            let z = t.elevation_at(p[0], p[1]);
            id[v] = Some(
                b.add_node(&label, Some([p[0], p[1], z]))
                    .map_err(Error::InvalidGraph)?,
            );
        }
    }
    for (i, j, p) in pairs {
        let (Some(u), Some(v)) = (id[i], id[j]) else {
            continue;
        };
        let mut edge = Edge::default();
        p.write_to(&mut edge);
        b.add_edge(u, v, edge).map_err(Error::InvalidGraph)?;
    }
    let graph: Graph = b.build();
    let dropped = pts.len() - graph.node_count();
    let mut doc = GraphDocument {
        name: Some("waypoint graph".into()),
        graph,
        ..GraphDocument::default()
    };
    let meta = serde_json::json!({
        "terrain": t.source,
        "cell_x_m": t.cell_x,
        "cell_y_m": t.cell_y,
        "extent_m": [w, h],
        "params": params,
        "waypoint_spacing_m": spacing,
        "waypoints_sampled": pts.len(),
        "waypoints_outside_largest_component": dropped,
        "edges_dropped_too_long": too_long,
        "edges_dropped_too_steep": too_steep,
        "hidden_attributes": HIDDEN_ATTRIBUTES,
    });
    if let serde_json::Value::Object(m) = meta {
        doc.metadata = m.into_iter().collect();
    }
    if t.missing.is_some() {
        doc.metadata
            .insert("edges_dropped_nodata".into(), no_data.into());
    }
    if let Some(g) = &t.georeference {
        g.write_metadata(&mut doc.metadata);
    }
    Ok(doc)
}
