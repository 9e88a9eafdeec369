//! The teacher: the probability that one traversal of an edge needs a human, and seeded
//! traversals. A trait, so that a real simulator's logs can replace the default model.
//!
//! The default [`FailureModel`] puts the risk where it sits off road: on identifiable edges,
//! triggered by the weather. Independent mechanisms combine; an edge is feasible when none
//! fires: `p = 1 - prod(1 - p_i)`. With `r, f, w` the rain, fog and wind divided by 10 and
//! `s(x) = 1 / (1 + e^-x)`:
//!
//! - **traction** on steep slopes of loose ground, worse in rain on wet soil: the critical
//!   slope `theta_c = theta_0 - traction_loose l - traction_rain s((r - rain_soak) / 0.06)
//!   (0.5 + wetness) (rain_firm + (1 - rain_firm) l)` (the soil soaks through above a rain
//!   threshold, loose soil most), with
//!   `l = (loose - loose_from) / (1 - loose_from)` clamped to `[0, 1]`, `p = s((max_slope - theta_c) / traction_width)`;
//! - **ford**: a stream crossing is deeper the larger its catchment and after rain:
//!   `p = ford_max s((ln stream - ln(ford_catchment) + ford_rain r) / ford_width)`;
//! - **mud** on wet valley bottoms after rain:
//!   `p = mud_max s((r wetness - mud_threshold) / mud_width) min(1, d / 0.5 km)`;
//! - **perception**: fog blinds the LIDAR in dense vegetation:
//!   `p = fog_max vegetation (thicket + (1 - thicket) s((f - fog_clear) / fog_width))`, with
//!   `vegetation` the share of the edge through dense stands (in clear air the vehicle still
//!   mistakes some brush for obstacles);
//! - **wind** on exposed ridges: `p = wind_max s((w exposure - wind_threshold) / wind_width)`;
//! - **timeout** on long rough edges: speed `v = v_0 / (1 + slow_rain r + slow_fog f +
//!   roughness / 10)`, `p = s((d / v - timeout) / timeout_width)`;
//! - **glitch**: a small rate of random faults, `p = 1 - exp(-glitch_rate d)`.
//!
//! Every mechanism is non-decreasing in rain, fog and wind (a property test checks it). Most
//! are sharp thresholds in one weather variable and one terrain attribute, so the risk of an
//! edge is mostly zero or large, and routing can avoid it. Four of the attributes are hidden
//! from the paper's five features (wetness, vegetation, exposure, stream; roughness too), so
//! those features cannot explain everything. The defaults are calibrated to the design targets
//! that `agvplan calibrate` prints (PCO interventions, headroom, learnability), not to any
//! planner's or learner's result.

use super::Weather;
pub use crate::terrain::conditions::EdgeConditions;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Why a traversal needed a human.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cause {
    /// Slipping on a steep or loose slope (worse in rain).
    Traction,
    /// Swept or stalled in a stream crossing.
    Ford,
    /// Stuck in mud on a wet edge after rain.
    Mud,
    /// Lost perception in vegetation and fog.
    Perception,
    /// Blown off course on an exposed edge.
    Wind,
    /// Too slow: the traversal timed out.
    Timeout,
    /// A random fault.
    Glitch,
}

/// One traversal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Outcome {
    /// Through without a take-over.
    Feasible,
    /// A human took over, for this cause.
    Intervention(Cause),
}

impl Outcome {
    /// Whether the traversal needed no take-over.
    pub fn is_feasible(&self) -> bool {
        matches!(self, Outcome::Feasible)
    }
}

/// A source of autonomous-feasibility labels.
pub trait Teacher {
    /// The exact probability that one traversal needs a human.
    fn failure_probability(&self, edge: &EdgeConditions, weather: Weather) -> f64;
    /// One seeded stochastic traversal.
    fn traverse(
        &self,
        edge: &EdgeConditions,
        weather: Weather,
        rng: &mut dyn rand::RngCore,
    ) -> Outcome;
}

/// The default failure model; parameters and their defaults are documented on each field. A
/// file may give any subset of them (`--teacher FILE`, JSON): the rest keep their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FailureModel {
    /// Critical slope in dry weather on firm ground, degrees (default 28).
    pub theta_0: f64,
    /// Degrees of critical slope lost on the loosest ground (default 25).
    pub traction_loose: f64,
    /// Loose ground (0..1, [`crate::terrain::fields::LooseGround`]) from which the ground
    /// starts to give (default 0.765).
    pub loose_from: f64,
    /// Degrees of critical slope lost on soaked soil of wetness 0.5 (default 7).
    pub traction_rain: f64,
    /// Rain (0..1) above which the soil is soaked (default 0.53).
    pub rain_soak: f64,
    /// Share of [`FailureModel::traction_rain`] that firm ground loses too; the loosest ground
    /// loses all of it (default 0.6).
    pub rain_firm: f64,
    /// Width of the traction transition, degrees (default 0.4).
    pub traction_width: f64,
    /// Largest ford failure probability (default 0: off in the calibrated world, see the
    /// README).
    pub ford_max: f64,
    /// Catchment, km², of a stream whose ford fails half the time in dry weather (default 1.8).
    pub ford_catchment: f64,
    /// How much full rain raises a ford's depth, in `ln` km² of catchment (default 4).
    pub ford_rain: f64,
    /// Width of the ford transition, `ln` km² (default 0.4).
    pub ford_width: f64,
    /// Largest mud failure probability of an edge of 0.5 km or more (default 0.51).
    pub mud_max: f64,
    /// Rain times wetness above which the ground is mud (default 0.6).
    pub mud_threshold: f64,
    /// Width of the mud transition (default 0.03).
    pub mud_width: f64,
    /// Largest perception failure probability, on an edge all through dense vegetation
    /// (default 0.9).
    pub fog_max: f64,
    /// Share of [`FailureModel::fog_max`] that dense vegetation costs in clear air: the
    /// vehicle cannot tell brush from obstacles (default 0).
    pub thicket: f64,
    /// Fog (0..1) that blinds the LIDAR in dense vegetation (default 0.58).
    pub fog_clear: f64,
    /// Width of the perception transition (default 0.04).
    pub fog_width: f64,
    /// Largest wind failure probability (default 0.3).
    pub wind_max: f64,
    /// Wind times exposure above which corrections fail (default 0.85).
    pub wind_threshold: f64,
    /// Width of the wind transition (default 0.03).
    pub wind_width: f64,
    /// Speed in dry, clear weather on smooth ground, km per minute (default 0.2, 12 km/h).
    pub speed: f64,
    /// Slow-down per unit rain (default 1.0).
    pub slow_rain: f64,
    /// Slow-down per unit fog (default 1.5).
    pub slow_fog: f64,
    /// Time limit of one traversal, minutes (default 21).
    pub timeout: f64,
    /// Width of the timeout transition, minutes (default 0.5).
    pub timeout_width: f64,
    /// Random faults per km (default 0.005).
    pub glitch_rate: f64,
}

impl Default for FailureModel {
    fn default() -> Self {
        Self {
            theta_0: 28.0,
            traction_loose: 25.0,
            loose_from: 0.765,
            traction_rain: 7.0,
            rain_soak: 0.53,
            rain_firm: 0.6,
            traction_width: 0.4,
            ford_max: 0.0,
            ford_catchment: 1.8,
            ford_rain: 4.0,
            ford_width: 0.4,
            mud_max: 0.51,
            mud_threshold: 0.6,
            mud_width: 0.03,
            fog_max: 0.9,
            thicket: 0.0,
            fog_clear: 0.58,
            fog_width: 0.04,
            wind_max: 0.3,
            wind_threshold: 0.85,
            wind_width: 0.03,
            speed: 0.2,
            slow_rain: 1.0,
            slow_fog: 1.5,
            timeout: 21.0,
            timeout_width: 0.5,
            glitch_rate: 0.005,
        }
    }
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl FailureModel {
    /// Reads a model from a JSON file of parameters (missing ones keep their defaults).
    pub fn load(path: &std::path::Path) -> crate::Result<Self> {
        crate::io::read_json_record(path, "failure model")
    }

    /// Probability of each mechanism, in [`Cause`] order.
    pub fn mechanisms(&self, e: &EdgeConditions, weather: Weather) -> [f64; 7] {
        let (r, f, w) = (
            f64::from(weather.rain) / 10.0,
            f64::from(weather.fog) / 10.0,
            f64::from(weather.wind) / 10.0,
        );
        let km = e.distance / 1000.0;
        let traction = sigmoid(self.traction_logit(e, r, e.loose));
        let ford = self.ford_max
            * sigmoid(
                (e.stream.max(1e-6).ln() - self.ford_catchment.ln() + self.ford_rain * r)
                    / self.ford_width,
            );
        let mud = self.mud_max
            * sigmoid((r * e.wetness - self.mud_threshold) / self.mud_width)
            * (km / 0.5).min(1.0);
        let fogged = sigmoid((f - self.fog_clear) / self.fog_width);
        let perception =
            self.fog_max * e.vegetation * (self.thicket + (1.0 - self.thicket) * fogged);
        let wind =
            self.wind_max * sigmoid((w * e.exposure - self.wind_threshold) / self.wind_width);
        let speed =
            self.speed / (1.0 + self.slow_rain * r + self.slow_fog * f + e.roughness / 10.0);
        let timeout = sigmoid((km / speed - self.timeout) / self.timeout_width);
        let glitch = 1.0 - (-self.glitch_rate * km).exp();
        [traction, ford, mud, perception, wind, timeout, glitch]
    }

    /// The traction mechanism's logit on loose ground `loose`, rain `r` in `0..1`:
    /// `(max_slope - theta_c) / traction_width`.
    fn traction_logit(&self, e: &EdgeConditions, r: f64, loose: f64) -> f64 {
        let looseness = ((loose - self.loose_from) / (1.0 - self.loose_from)).clamp(0.0, 1.0);
        let soaked = sigmoid((r - self.rain_soak) / 0.06) * (0.5 + e.wetness);
        let theta_c = self.theta_0
            - self.traction_loose * looseness
            - self.traction_rain * soaked * (self.rain_firm + (1.0 - self.rain_firm) * looseness);
        (e.max_slope - theta_c) / self.traction_width
    }

    /// The mean traction probability when `loose` is uniform on `[lo, hi]` (the rest of `e`
    /// fixed), exactly: the logit is piecewise linear in `loose` (flat below
    /// [`FailureModel::loose_from`] and above 1), and the integral of the logistic function of
    /// a linear function is a softplus.
    pub fn mean_traction(&self, e: &EdgeConditions, weather: Weather, lo: f64, hi: f64) -> f64 {
        let r = f64::from(weather.rain) / 10.0;
        let at = |l: f64| sigmoid(self.traction_logit(e, r, l));
        if hi - lo < 1e-12 {
            return at(lo);
        }
        let lf = self.loose_from;
        let mut total = 0.0;
        // Flat below loose_from and above 1.
        total += (hi.min(lf) - lo).max(0.0) * at(lo.min(lf));
        total += (hi - lo.max(1.0)).max(0.0) * at(1.0);
        let (a, b) = (lo.max(lf), hi.min(1.0));
        if b > a {
            // logit = x0 + k (l - lf) on [lf, 1]; the integral of s(x) dx is softplus(x).
            let x0 = self.traction_logit(e, r, lf);
            let k = (self.traction_logit(e, r, 1.0) - x0) / (1.0 - lf);
            if k.abs() < 1e-12 {
                return at(lo);
            }
            total += (softplus(x0 + k * (b - lf)) - softplus(x0 + k * (a - lf))) / k;
        }
        total / (hi - lo)
    }

    /// The expected failure probability when `loose` is uniform on `[lo, hi]` and every other
    /// attribute is as in `e`: only traction depends on loose ground, so
    /// `1 - (1 - mean traction) prod_(other mechanisms) (1 - p_i)`.
    pub fn failure_over_loose(
        &self,
        e: &EdgeConditions,
        weather: Weather,
        lo: f64,
        hi: f64,
    ) -> f64 {
        let others: f64 = self.mechanisms(e, weather)[1..]
            .iter()
            .map(|p| 1.0 - p)
            .product();
        1.0 - (1.0 - self.mean_traction(e, weather, lo, hi)) * others
    }
}

/// `ln(1 + e^x)`, without overflow.
fn softplus(x: f64) -> f64 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
}

const CAUSES: [Cause; 7] = [
    Cause::Traction,
    Cause::Ford,
    Cause::Mud,
    Cause::Perception,
    Cause::Wind,
    Cause::Timeout,
    Cause::Glitch,
];

impl Teacher for FailureModel {
    fn failure_probability(&self, edge: &EdgeConditions, weather: Weather) -> f64 {
        1.0 - self
            .mechanisms(edge, weather)
            .iter()
            .map(|p| 1.0 - p)
            .product::<f64>()
    }

    fn traverse(
        &self,
        edge: &EdgeConditions,
        weather: Weather,
        rng: &mut dyn rand::RngCore,
    ) -> Outcome {
        // One uniform draw per mechanism, in a fixed order, so a seed replays exactly.
        let mut first = None;
        for (p, cause) in self.mechanisms(edge, weather).iter().zip(CAUSES) {
            let u: f64 = rng.random();
            if u < *p && first.is_none() {
                first = Some(cause);
            }
        }
        first.map_or(Outcome::Feasible, Outcome::Intervention)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(max_slope: f64) -> EdgeConditions {
        EdgeConditions {
            distance: 800.0,
            max_slope,
            wetness: 0.6,
            vegetation: 0.2,
            exposure: 0.7,
            roughness: 4.0,
            loose: 0.0,
            stream: 0.5,
        }
    }

    #[test]
    fn mean_traction_is_the_integral_over_loose_ground() {
        let m = FailureModel::default();
        for (slope, lo, hi, rain) in [
            (18.0, 0.5, 0.9, 0),
            (22.0, 0.7, 1.0, 6),
            (10.0, 0.0, 1.0, 9),
            (24.9, 0.89, 0.95, 3),
            (5.0, 0.2, 0.4, 0),
        ] {
            let e = edge(slope);
            let w = Weather::new(rain, 2, 2).unwrap();
            let n = 200_000;
            let numeric: f64 = (0..n)
                .map(|i| {
                    let l = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
                    m.mechanisms(&EdgeConditions { loose: l, ..e }, w)[0]
                })
                .sum::<f64>()
                / n as f64;
            let exact = m.mean_traction(&e, w, lo, hi);
            assert!(
                (exact - numeric).abs() < 1e-7,
                "{slope} {lo} {hi}: {exact} vs {numeric}"
            );
        }
        // A point range is the mechanism itself.
        let e = edge(21.0);
        let w = Weather::new(0, 0, 0).unwrap();
        let at = m.mechanisms(&EdgeConditions { loose: 0.97, ..e }, w)[0];
        assert!((m.mean_traction(&e, w, 0.97, 0.97) - at).abs() < 1e-15);
    }
}
