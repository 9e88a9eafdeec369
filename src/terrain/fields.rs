//! Hidden terrain fields, computed on the grid. The learner never sees them; the simulator does.
//!
//! - `wetness` in `[0, 1]`: the topographic wetness index `ln(a / tan β)` (Beven and Kirkby,
//!   1979) with `a` the D8 upslope area per unit contour width and `β` the local slope, ranked
//!   to its percentile. Valleys and flats are wet.
//! - `exposure` in `[0, 1]`: the topographic position index (elevation minus the mean within
//!   about 400 m), ranked to its percentile. Ridges and summits are exposed to wind.
//! - `vegetation` in `[0, 1]`: seeded fractal noise (stands of a few hundred metres), denser where it is wet and sparser on
//!   exposed ridges.
//! - `slope` in degrees (central differences), used for roughness along edges.
//! - `loose_residual` in `[0, 1]`: seeded fine-grained noise (spots of a few tens of metres),
//!   ranked to its percentile: the part of loose ground that nothing observable announces.
//! - `catchment` in km²: the D8 upslope area draining through each cell. Stream channels are
//!   the cells of large catchment; a ford is deeper the larger the stream it crosses.
//!
//! # Loose ground: drawn conditionally on what can be seen
//!
//! Loose ground is where a slope gives way sooner (the teacher's traction mechanism). In the
//! field it is not spread at random: scree collects on and below steep, broken slopes, and sand
//! and gravel lie in stream channels. [`LooseGround`] models that. Each edge gets
//!
//! `loose = (1 - h) S + h u`,
//!
//! - `S` in `[0, 1]`, the *susceptibility*, a function of the edge's observable terrain only:
//!   `S = 1 - (1 - scree)(1 - channel)`, with `scree = s((max_slope - scree_slope) / scree_width
//!   + (roughness - scree_roughness) / roughness_width)` (steep *and* broken ground) and
//!   `channel = s((ln stream - ln channel_catchment) / channel_width)` (the edge crosses a
//!   channel large enough to carry gravel), `s` the logistic function;
//! - `u` in `[0, 1]`, the *hidden residual*: `loose_residual` sampled at the edge's steepest
//!   point. It is a percentile of seeded noise, independent of the terrain, so over the edges
//!   of a world it is uniform on `[0, 1]` and independent of every observable attribute;
//! - `h` = [`LooseGround::hidden_share`], the share of loose ground that is hidden. At `h = 0`
//!   loose ground is a function of the observable terrain; at `h = 1` it is pure noise (the
//!   world before this model), which a learner can only memorise, edge by edge, on the map it
//!   was trained on.
//!
//! Because `u` is uniform and independent of the observables, the expected failure probability
//! of an edge given its observable attributes integrates `loose` over `[(1 - h) S, (1 - h) S +
//! h]`; `crate::experiments::ceilings` computes the information ceilings that way.

use super::procedural::fractal_noise_from;
use super::Terrain;
use ndarray::Array2;
use serde::{Deserialize, Serialize};

/// The generative model of loose ground (see the module documentation): observable
/// susceptibility plus a hidden residual of share [`LooseGround::hidden_share`]. A file may give
/// any subset of the parameters (`agvplan terrain --loose-ground FILE`, JSON); the rest keep
/// their defaults. The defaults are calibrated to the design targets `agvplan calibrate` prints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LooseGround {
    /// Share `h` of loose ground that nothing observable announces, 0..1 (default 0.19).
    pub hidden_share: f64,
    /// Steepest slope, degrees, at which broken ground of [`LooseGround::scree_roughness`] is
    /// scree half the time (default 19).
    pub scree_slope: f64,
    /// Width of the scree transition in slope, degrees (default 2.5).
    pub scree_width: f64,
    /// Roughness (standard deviation of segment slopes, degrees) of broken ground (default 5).
    pub scree_roughness: f64,
    /// Width of the scree transition in roughness, degrees (default 1.5).
    pub roughness_width: f64,
    /// Catchment, km², of a channel that carries gravel half the time (default 1.5).
    pub channel_catchment: f64,
    /// Width of the channel transition, `ln` km² (default 0.5).
    pub channel_width: f64,
}

impl Default for LooseGround {
    fn default() -> Self {
        Self {
            hidden_share: 0.19,
            scree_slope: 19.0,
            scree_width: 2.5,
            scree_roughness: 5.0,
            roughness_width: 1.5,
            channel_catchment: 1.5,
            channel_width: 0.5,
        }
    }
}

fn logistic(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl LooseGround {
    /// Reads a model from a JSON file of parameters (missing ones keep their defaults); the
    /// hidden share must lie in `[0, 1]` and the widths be positive.
    pub fn load(path: &std::path::Path) -> crate::Result<Self> {
        let model: Self = crate::io::read_json_record(path, "loose-ground model")?;
        model.check()?;
        Ok(model)
    }

    /// Checks the parameters: `hidden_share` in `[0, 1]`, positive widths and catchment.
    pub fn check(&self) -> crate::Result<()> {
        if !(0.0..=1.0).contains(&self.hidden_share) {
            return Err(crate::Error::setting(
                "hidden_share",
                format!("{} is not in [0, 1]", self.hidden_share),
            ));
        }
        let positive = [
            ("scree_width", self.scree_width),
            ("roughness_width", self.roughness_width),
            ("channel_catchment", self.channel_catchment),
            ("channel_width", self.channel_width),
        ];
        for (name, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(crate::Error::setting(name, format!("{v} must be positive")));
            }
        }
        Ok(())
    }

    /// The susceptibility `S` of an edge, 0..1, from its observable terrain.
    pub fn susceptibility(&self, max_slope: f64, roughness: f64, stream: f64) -> f64 {
        let scree = logistic(
            (max_slope - self.scree_slope) / self.scree_width
                + (roughness - self.scree_roughness) / self.roughness_width,
        );
        let channel =
            logistic((stream.max(1e-9).ln() - self.channel_catchment.ln()) / self.channel_width);
        1.0 - (1.0 - scree) * (1.0 - channel)
    }

    /// The range `[lo, hi]` of `loose` over the hidden residual, for susceptibility `s`.
    pub fn range(&self, s: f64) -> [f64; 2] {
        let lo = (1.0 - self.hidden_share) * s;
        [lo, lo + self.hidden_share]
    }

    /// `loose = (1 - h) S + h u` for susceptibility `s` and hidden residual `u`.
    pub fn compose(&self, s: f64, residual: f64) -> f64 {
        (1.0 - self.hidden_share) * s + self.hidden_share * residual
    }
}

/// The hidden fields of a terrain.
#[derive(Debug, Clone)]
pub struct HiddenFields {
    /// Slope, degrees, per cell.
    pub slope: Array2<f64>,
    /// Topographic wetness, 0..1, per cell.
    pub wetness: Array2<f64>,
    /// Exposure, 0..1, per cell.
    pub exposure: Array2<f64>,
    /// Vegetation density, 0..1, per cell.
    pub vegetation: Array2<f64>,
    /// The hidden residual of loose ground, 0..1 (percentile), per cell.
    pub loose_residual: Array2<f64>,
    /// How loose ground is composed from the observable terrain and the residual.
    pub loose_ground: LooseGround,
    /// Upslope area draining through each cell, km².
    pub catchment: Array2<f64>,
}

/// Slope in degrees at each cell (central differences, one-sided at the border).
pub fn slope_degrees(t: &Terrain) -> Array2<f64> {
    let (rows, cols) = (t.rows(), t.cols());
    let z = &t.elevation;
    Array2::from_shape_fn((rows, cols), |(r, c)| {
        let (r0, r1) = (r.saturating_sub(1), (r + 1).min(rows - 1));
        let (c0, c1) = (c.saturating_sub(1), (c + 1).min(cols - 1));
        let dzdx = (z[[r, c1]] - z[[r, c0]]) / ((c1 - c0) as f64 * t.cell_x);
        let dzdy = (z[[r1, c]] - z[[r0, c]]) / ((r1 - r0) as f64 * t.cell_y);
        (dzdx.hypot(dzdy)).atan().to_degrees()
    })
}

/// Replaces each value by its rank percentile in `[0, 1]` (ties broken by position).
fn percentile(field: &Array2<f64>) -> Array2<f64> {
    let mut order: Vec<usize> = (0..field.len()).collect();
    let flat: Vec<f64> = field.iter().copied().collect();
    order.sort_by(|&a, &b| flat[a].total_cmp(&flat[b]).then(a.cmp(&b)));
    let mut out = vec![0.0; flat.len()];
    let denom = (flat.len() - 1).max(1) as f64;
    for (rank, &i) in order.iter().enumerate() {
        out[i] = rank as f64 / denom;
    }
    Array2::from_shape_vec(field.raw_dim(), out).expect("same shape")
}

/// D8 flow accumulation: each cell drains to its steepest lower neighbour; returns the number
/// of cells draining through each cell (itself included).
pub fn flow_accumulation(t: &Terrain) -> Array2<f64> {
    let (rows, cols) = (t.rows(), t.cols());
    let z = &t.elevation;
    let mut order: Vec<(usize, usize)> = (0..rows)
        .flat_map(|r| (0..cols).map(move |c| (r, c)))
        .collect();
    // Highest first, so every cell is processed before the cells it drains into.
    order.sort_by(|a, b| z[[b.0, b.1]].total_cmp(&z[[a.0, a.1]]).then(a.cmp(b)));
    let mut acc = Array2::<f64>::ones((rows, cols));
    for &(r, c) in &order {
        let mut best: Option<((usize, usize), f64)> = None;
        for dr in -1i64..=1 {
            for dc in -1i64..=1 {
                if dr == 0 && dc == 0 {
                    continue;
                }
                let (nr, nc) = (r as i64 + dr, c as i64 + dc);
                if nr < 0 || nc < 0 || nr >= rows as i64 || nc >= cols as i64 {
                    continue;
                }
                let (nr, nc) = (nr as usize, nc as usize);
                let run = ((dr as f64 * t.cell_y).powi(2) + (dc as f64 * t.cell_x).powi(2)).sqrt();
                let drop = (z[[r, c]] - z[[nr, nc]]) / run;
                if drop > 0.0 && best.is_none_or(|(_, d)| drop > d) {
                    best = Some(((nr, nc), drop));
                }
            }
        }
        if let Some(((nr, nc), _)) = best {
            let a = acc[[r, c]];
            acc[[nr, nc]] += a;
        }
    }
    acc
}

/// Computes every hidden field; `seed` drives the vegetation and loose-ground noise.
pub fn hidden_fields(t: &Terrain, seed: u64, loose_ground: LooseGround) -> HiddenFields {
    let slope = slope_degrees(t);
    let acc = flow_accumulation(t);
    let width = t.cell_x.min(t.cell_y);
    let twi = Array2::from_shape_fn(slope.raw_dim(), |(r, c)| {
        let area = acc[[r, c]] * t.cell_x * t.cell_y / width;
        let tan_b = slope[[r, c]].to_radians().tan().max(1e-3);
        (area / tan_b).ln()
    });
    let wetness = percentile(&twi);
    // TPI over a square window of about 400 m.
    let (rows, cols) = (t.rows(), t.cols());
    let kr = ((400.0 / t.cell_y).round() as usize).max(1);
    let kc = ((400.0 / t.cell_x).round() as usize).max(1);
    let tpi = Array2::from_shape_fn((rows, cols), |(r, c)| {
        let (r0, r1) = (r.saturating_sub(kr), (r + kr).min(rows - 1));
        let (c0, c1) = (c.saturating_sub(kc), (c + kc).min(cols - 1));
        let w = t.elevation.slice(ndarray::s![r0..=r1, c0..=c1]);
        t.elevation[[r, c]] - w.mean().expect("non-empty window")
    });
    let exposure = percentile(&tpi);
    let noise = percentile(&fractal_noise_from(rows, cols, 16, 3, seed ^ 0x7665_6765));
    let vegetation = Array2::from_shape_fn((rows, cols), |(r, c)| {
        (0.6 * noise[[r, c]] + 0.3 * wetness[[r, c]] + 0.1 * (1.0 - exposure[[r, c]]))
            .clamp(0.0, 1.0)
    });
    let loose_residual = percentile(&fractal_noise_from(rows, cols, 64, 3, seed ^ 0x6c6f_6f73));
    let cell_km2 = t.cell_x * t.cell_y / 1e6;
    let catchment = acc.mapv(|a| a * cell_km2);
    HiddenFields {
        slope,
        wetness,
        exposure,
        vegetation,
        loose_residual,
        loose_ground,
        catchment,
    }
}
