//! The teacher: the probability that one traversal of an edge needs a human, and seeded
//! traversals. A trait, so that a real simulator's logs can replace the default model.
//!
//! The default [`FailureModel`] combines independent mechanisms; an edge is feasible when none
//! fires: `p = 1 - prod(1 - p_i)`. With `r, f, w` the rain, fog and wind divided by 10:
//!
//! - **traction**: the vehicle slips above a critical slope that falls with rain, more on wet
//!   soil: `theta_c = theta_0 (1 - traction_rain r^2 (0.4 + wetness))`,
//!   `p = sigmoid((max_slope - theta_c) / traction_width)`;
//! - **mud**: the vehicle bogs down once rain has soaked wet ground:
//!   `p = mud_max sigmoid((r (0.5 + wetness) - mud_threshold) / 0.05) min(1, d / 0.5 km)`,
//!   with `d` the distance;
//! - **perception**: fog blinds the LIDAR once it is thicker than what the vegetation allows:
//!   `p = fog_max sigmoid((f - (fog_clear - 0.3 vegetation)) / fog_width) min(1, d / 0.8 km)`;
//! - **wind**: corrections on exposed ridges: `p = wind_max sigmoid((w exposure - wind_threshold) / wind_width)`;
//! - **timeout**: speed `v = v_0 / (1 + slow_rain r + slow_fog f + roughness / 10)`; the
//!   traversal times out when `d / v` exceeds `timeout` minutes: `p = sigmoid((t - timeout) / timeout_width)`;
//! - **glitch**: a small rate of random faults, `p = 1 - exp(-glitch_rate d)`.
//!
//! Every mechanism is non-decreasing in rain, fog and wind, so more of any never makes an edge
//! easier. Most are sharp thresholds, each driven mainly by one weather variable: the failure
//! region is an OR of thresholds, which a linear model of the features cannot follow. The hidden attributes (wetness, vegetation, exposure, roughness) matter, so the five
//! visible features cannot explain the outcome fully.

use super::Weather;
pub use crate::terrain::conditions::EdgeConditions;
use rand::Rng;
use serde::Serialize;

/// Why a traversal needed a human.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cause {
    /// Slipping on a steep slope (worse in rain).
    Traction,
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

/// The default failure model; parameters and their defaults are documented on each field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FailureModel {
    /// Critical slope in dry weather, degrees (default 29).
    pub theta_0: f64,
    /// Fraction of the critical slope lost at full rain on soil of wetness 0.6 (default 0.45).
    pub traction_rain: f64,
    /// Width of the traction transition, degrees (default 1.5).
    pub traction_width: f64,
    /// Largest mud failure probability of an edge of 0.5 km or more (default 0.7).
    pub mud_max: f64,
    /// Rain times (0.5 + wetness) above which the ground is mud (default 0.85).
    pub mud_threshold: f64,
    /// Largest perception failure probability of an edge of 0.8 km or more (default 0.8).
    pub fog_max: f64,
    /// Fog (0..1) that blinds the LIDAR in open terrain (default 0.85).
    pub fog_clear: f64,
    /// Width of the perception transition (default 0.04).
    pub fog_width: f64,
    /// Largest wind failure probability (default 0.5).
    pub wind_max: f64,
    /// Wind times exposure above which corrections fail (default 0.7).
    pub wind_threshold: f64,
    /// Width of the wind transition (default 0.06).
    pub wind_width: f64,
    /// Speed in dry, clear weather on smooth ground, km per minute (default 0.2, 12 km/h).
    pub speed: f64,
    /// Slow-down per unit rain (default 1.0) and fog (default 1.5).
    pub slow_rain: f64,
    /// Slow-down per unit fog (default 1.5).
    pub slow_fog: f64,
    /// Time limit of one traversal, minutes (default 11).
    pub timeout: f64,
    /// Width of the timeout transition, minutes (default 0.5).
    pub timeout_width: f64,
    /// Random faults per km (default 0.2).
    pub glitch_rate: f64,
}

impl Default for FailureModel {
    fn default() -> Self {
        Self {
            theta_0: 29.0,
            traction_rain: 0.45,
            traction_width: 1.5,
            mud_max: 0.7,
            mud_threshold: 0.85,
            fog_max: 0.8,
            fog_clear: 0.85,
            fog_width: 0.04,
            wind_max: 0.5,
            wind_threshold: 0.7,
            wind_width: 0.06,
            speed: 0.2,
            slow_rain: 1.0,
            slow_fog: 1.5,
            timeout: 11.0,
            timeout_width: 0.5,
            glitch_rate: 0.2,
        }
    }
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl FailureModel {
    /// Probability of each mechanism, in [`Cause`] order.
    pub fn mechanisms(&self, e: &EdgeConditions, weather: Weather) -> [f64; 6] {
        let (r, f, w) = (
            f64::from(weather.rain) / 10.0,
            f64::from(weather.fog) / 10.0,
            f64::from(weather.wind) / 10.0,
        );
        let km = e.distance / 1000.0;
        let theta_c = self.theta_0 * (1.0 - self.traction_rain * r * r * (0.4 + e.wetness));
        let traction = sigmoid((e.max_slope - theta_c) / self.traction_width);
        let mud = self.mud_max
            * sigmoid((r * (0.5 + e.wetness) - self.mud_threshold) / 0.05)
            * (km / 0.5).min(1.0);
        let perception = self.fog_max
            * sigmoid((f - (self.fog_clear - 0.3 * e.vegetation)) / self.fog_width)
            * (km / 0.8).min(1.0);
        let wind =
            self.wind_max * sigmoid((w * e.exposure - self.wind_threshold) / self.wind_width);
        let speed =
            self.speed / (1.0 + self.slow_rain * r + self.slow_fog * f + e.roughness / 10.0);
        let timeout = sigmoid((km / speed - self.timeout) / self.timeout_width);
        let glitch = 1.0 - (-self.glitch_rate * km).exp();
        [traction, mud, perception, wind, timeout, glitch]
    }
}

const CAUSES: [Cause; 6] = [
    Cause::Traction,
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
