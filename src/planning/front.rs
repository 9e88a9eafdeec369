//! The exact Pareto front of a mission: the result type and the points read off it (the
//! distance-only, lexicographic, probe-capped and weighted optima).
//!
//! The front is computed by the Pareto DP (`engines/pareto_dp.rs`) or, above its target limit,
//! by the epsilon-constraint method on the reduced model (`engines/epsilon_constraint.rs`); see
//! [`crate::planning::pareto_front`].

use crate::display::number;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use crate::planning::engines::probe::probe_stage;
use crate::planning::model::formulation::with_slack;
use crate::planning::settings::Probe;

/// One non-dominated point with a walk that attains it.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPoint {
    /// Total distance of the walk.
    pub distance: f64,
    /// Total preference of the walk.
    pub preference: f64,
    /// The walk, start to end.
    pub walk: Vec<NodeId>,
}

/// The Pareto front, by increasing distance (so strictly decreasing preference).
#[derive(Debug, Clone, PartialEq)]
pub struct Front {
    /// The non-dominated points, by increasing distance.
    pub points: Vec<FrontPoint>,
    /// Seconds spent on the Pareto searches between terminals.
    pub reduction_seconds: f64,
    /// Seconds spent on the DP over the terminals (or on the reduced MILPs).
    pub dp_seconds: f64,
    /// Pareto pieces between terminal pairs (the terminal multigraph's arcs).
    pub pieces: usize,
    /// Whether the front is complete.
    pub status: FrontStatus,
}

/// Whether a front holds every non-dominated point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrontStatus {
    /// Every non-dominated point (within the bounds asked).
    #[default]
    Complete,
    /// The time limit ended the search: the points are those proven by then (each exact and
    /// non-dominated: the DP's supported points, or the epsilon-constraint loop's points from
    /// the least-preference end); others may be missing.
    TimeLimit,
    /// The memory budget ran out: in the DP, the points are the supported ones (each exact and
    /// non-dominated) and any missing point lies strictly inside the box between two
    /// neighbours (see [`Front::gaps`]); in the epsilon-constraint loop (its branch and cut
    /// stopped), the points proven by then, as for [`FrontStatus::TimeLimit`].
    MemoryLimit,
}

/// Upper bounds on the points sought; `Bounds::NONE` asks for the whole front.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Largest distance of a point sought.
    pub distance: f64,
    /// Largest preference of a point sought.
    pub preference: f64,
}

impl Bounds {
    /// No bound: the whole front.
    pub const NONE: Bounds = Bounds {
        distance: f64::INFINITY,
        preference: f64::INFINITY,
    };
}

impl Front {
    /// Where missing points may lie when the front is not complete: for each pair of
    /// neighbours `(a, b)`, the box of distances `a.distance..b.distance` and preferences
    /// `b.preference..a.preference` (open); empty for a complete front.
    pub fn gaps(&self) -> Vec<[f64; 4]> {
        if self.status == FrontStatus::Complete {
            return Vec::new();
        }
        self.points
            .windows(2)
            .map(|w| {
                [
                    w[0].distance,
                    w[1].distance,
                    w[1].preference,
                    w[0].preference,
                ]
            })
            .collect()
    }

    /// Least distance, then least preference: the lexicographic optimum with `eps = 0`.
    pub fn shortest(&self) -> Option<&FrontPoint> {
        self.points.first()
    }

    /// Least preference among points within `(1 + eps)` of the shortest distance (then the
    /// least distance at that preference: the point is on the front).
    pub fn lex(&self, eps: f64) -> Option<&FrontPoint> {
        let cap = with_slack((1.0 + eps) * self.shortest()?.distance);
        self.points.iter().rev().find(|p| p.distance <= cap)
    }

    /// Least distance among points with preference at most `cap` (then least preference).
    pub fn within_preference(&self, cap: f64) -> Option<&FrontPoint> {
        let cap = with_slack(cap);
        self.points.iter().find(|p| p.preference <= cap)
    }

    /// Least `distance + lambda * preference` (ties: least distance).
    pub fn weighted(&self, lambda: f64) -> Option<&FrontPoint> {
        self.points.iter().min_by(|a, b| {
            (a.distance + lambda * a.preference)
                .total_cmp(&(b.distance + lambda * b.preference))
                .then(a.distance.total_cmp(&b.distance))
        })
    }
}

/// A front with the points a planner compares marked on it: distance only (the paper's PCO),
/// the lexicographic point within `(1 + eps)` of the shortest distance, and the probe-capped
/// point (PCMCO: least distance with preference at most the probe walk's `P0`).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkedFront {
    /// The front itself.
    pub front: Front,
    /// The lexicographic point's distance slack.
    pub eps: f64,
    /// The probe used for the PCMCO point.
    pub probe: Probe,
    /// The preference `P0` of its probe walk.
    pub probe_preference: f64,
    shortest: usize,
    lex: usize,
    pcmco: usize,
}

impl MarkedFront {
    /// Marks the points of `front`, the exact front of `mission` on `graph`; the PCMCO point
    /// with `probe` (the ordered probe follows the front's shortest walk).
    pub fn new(
        graph: &Graph,
        mission: &Mission,
        front: Front,
        eps: f64,
        probe: Probe,
    ) -> Result<Self> {
        if !(eps.is_finite() && eps >= 0.0) {
            return Err(Error::setting(
                "eps",
                format!("must be finite and >= 0, got {eps}"),
            ));
        }
        let missing = |what: &str| Error::Internal(format!("the exact front has no {what} point"));
        let index = |p: Option<&FrontPoint>, what: &str| {
            p.map(|p| p as *const FrontPoint)
                .and_then(|p| front.points.iter().position(|q| std::ptr::eq(q, p)))
                .ok_or_else(|| missing(what))
        };
        let shortest = index(front.shortest(), "shortest")?;
        let reference = front.points[shortest].walk.clone();
        let (costs, _) = probe_stage(graph, mission, probe, Some(&reference))?;
        let probe_preference = costs.preference;
        let lex = index(front.lex(eps), "lexicographic")?;
        let pcmco = index(front.within_preference(probe_preference), "probe-capped")?;
        Ok(Self {
            front,
            eps,
            probe,
            probe_preference,
            shortest,
            lex,
            pcmco,
        })
    }

    /// The distance-only point (PCO).
    pub fn shortest(&self) -> &FrontPoint {
        &self.front.points[self.shortest]
    }

    /// The lexicographic point at `eps`.
    pub fn lex(&self) -> &FrontPoint {
        &self.front.points[self.lex]
    }

    /// The probe-capped point (PCMCO).
    pub fn probe(&self) -> &FrontPoint {
        &self.front.points[self.pcmco]
    }

    /// The JSON document of `agvplan pareto`: its status (`complete`, or `memory-limit` with the
    /// `gaps` where missing points may lie, as `[d_from, d_to, p_from, p_to]`), every point with
    /// its walk (labels), the marked points, and the reduction's figures. Full precision.
    pub fn to_json(&self, graph: &Graph) -> serde_json::Value {
        let point = |p: &FrontPoint| {
            serde_json::json!({
                "distance": p.distance,
                "preference": p.preference,
                "walk": graph.walk_labels(&p.walk),
            })
        };
        serde_json::json!({
            "status": self.front.status,
            "gaps": self.front.gaps(),
            "points": self.front.points.iter().map(point).collect::<Vec<_>>(),
            "distance_only": point(self.shortest()),
            "lex": { "eps": self.eps, "point": point(self.lex()) },
            "probe": { "kind": self.probe, "probe_preference": self.probe_preference, "point": point(self.probe()) },
            "pieces": self.front.pieces,
            "reduction_seconds": self.front.reduction_seconds,
            "dp_seconds": self.front.dp_seconds,
        })
    }

    /// One CSV line per point: `distance,preference,steps`. Full precision.
    pub fn to_csv(&self) -> String {
        let mut text = String::from("distance,preference,steps\n");
        for p in &self.front.points {
            text.push_str(&format!(
                "{},{},{}\n",
                p.distance,
                p.preference,
                p.walk.len() - 1
            ));
        }
        text
    }

    /// A one-line summary for people (numbers rounded).
    pub fn summary(&self) -> String {
        let (first, last) = (
            self.shortest(),
            &self.front.points[self.front.points.len() - 1],
        );
        let partial = match self.front.status {
            FrontStatus::Complete => "",
            FrontStatus::TimeLimit => "time limit: the search stopped; only the points below are proven (each exact), others may be missing. ",
            FrontStatus::MemoryLimit => "memory limit: the search stopped; only the points below are proven (each exact), others may be missing (after the DP, only in the gaps between neighbours). ",
        };
        partial.to_string() + &format!(
            "{} non-dominated points (distance {} .. {}, preference {} .. {}); {} Pareto pieces; reduction {:.3} s, DP {:.3} s",
            self.front.points.len(),
            number(first.distance),
            number(last.distance),
            number(first.preference),
            number(last.preference),
            self.front.pieces,
            self.front.reduction_seconds,
            self.front.dp_seconds
        )
    }
}
