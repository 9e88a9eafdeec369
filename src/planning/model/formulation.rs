//! The flow formulation of `formulations/README.md`, compiled to a [`LinearModel`].
//!
//! Equation numbers in comments refer to that document.

use super::linear::{Col, LinExpr, LinearModel, Sense};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;

/// How the used arcs are forced to form one walk from the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Connectivity {
    /// One flow commodity from `s` to each mandatory node (eq. 6): strong LP bound, compact.
    MultiCommodity,
    /// Cut constraints (eq. 7) added in rounds on the components of integer solutions.
    CutRounds,
    /// As `CutRounds`, first adding the cuts the LP relaxation violates (maximum flows over
    /// fractional arc values) until it satisfies them all.
    LpCutRounds,
}

impl Connectivity {
    /// Whether connectivity comes from cut constraints (added in rounds) rather than flows.
    pub fn uses_cuts(self) -> bool {
        matches!(self, Connectivity::CutRounds | Connectivity::LpCutRounds)
    }
}

/// How the full MILP's connectivity is chosen: by the mission's size, or fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ConnectivityChoice {
    /// Multi-commodity flow up to [`ConnectivityChoice::MULTI_COMMODITY_MAX_TARGETS`]
    /// mandatory nodes, cut rounds above.
    Auto,
    /// Always this one.
    Fixed(Connectivity),
}

impl ConnectivityChoice {
    /// Above this many mandatory nodes (besides the start), `Auto` uses cut rounds: the
    /// multi-commodity model grows with one commodity per target.
    pub const MULTI_COMMODITY_MAX_TARGETS: usize = 12;

    /// The connectivity used for a mission with `targets` mandatory nodes besides the start.
    pub fn resolve(self, targets: usize) -> Connectivity {
        match self {
            ConnectivityChoice::Fixed(c) => c,
            ConnectivityChoice::Auto if targets <= Self::MULTI_COMMODITY_MAX_TARGETS => {
                Connectivity::MultiCommodity
            }
            ConnectivityChoice::Auto => Connectivity::CutRounds,
        }
    }
}

/// Relative slack added to a cap taken from a previous stage's optimum, so that float
/// summation order cannot cut off that optimum.
const CAP_SLACK: f64 = 1e-9;

/// `v` raised by the cap slack (`1e-9` relative, at least `1e-9`).
pub fn with_slack(v: f64) -> f64 {
    v + CAP_SLACK * v.abs().max(1.0)
}

/// Which expression a stage minimises.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StageObjective {
    /// Minimise distance.
    Distance,
    /// Minimise preference.
    Preference,
    /// `distance + lambda * preference`.
    Weighted(f64),
}

/// An upper bound on one criterion (the epsilon-constraint of a stage).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Cap {
    /// Which criterion is capped.
    pub criterion: Criterion,
    /// Its largest value.
    pub value: f64,
}

/// The two criteria.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    /// Distance.
    Distance,
    /// Preference.
    Preference,
}

/// A compiled model with handles to its arc columns and criteria.
#[derive(Debug, Clone)]
pub struct CompiledModel {
    /// The linear model.
    pub model: LinearModel,
    /// Column of arc `a` (dense arc index, see [`crate::graph::Arc::index`]).
    pub arc_cols: Vec<Col>,
    /// Total distance of the arcs used.
    pub distance: LinExpr,
    /// Total preference of the arcs used.
    pub preference: LinExpr,
}

/// Builder of the flow MILP, in the style of good_lp: configure, then [`FlowFormulation::minimise`].
///
/// ```
/// use agvplan::planning::model::formulation::{FlowFormulation, StageObjective};
/// let g = agvplan::io::edgelist::parse("a b 1 0\nb c 1 0\n", None).unwrap();
/// let m = agvplan::mission::Mission::new(g.find("a").unwrap(), g.find("c").unwrap(), vec![]);
/// let compiled = FlowFormulation::new(&g, &m).minimise(StageObjective::Distance);
/// assert_eq!(compiled.arc_cols.len(), 4); // two edges, two directions each
/// ```
#[derive(Debug, Clone)]
pub struct FlowFormulation<'a> {
    graph: &'a Graph,
    mission: &'a Mission,
    max_passes: Option<u32>,
    connectivity: Connectivity,
    caps: Vec<Cap>,
    cuts: Vec<Vec<NodeId>>,
}

impl<'a> FlowFormulation<'a> {
    /// A builder for `mission` on `graph`: no pass limit, multi-commodity connectivity, no caps.
    pub fn new(graph: &'a Graph, mission: &'a Mission) -> Self {
        Self {
            graph,
            mission,
            max_passes: None,
            connectivity: Connectivity::MultiCommodity,
            caps: Vec::new(),
            cuts: Vec::new(),
        }
    }
    /// At most `n` passes through each node (eq. 1b); `None` is unbounded.
    pub fn max_passes(mut self, n: Option<u32>) -> Self {
        self.max_passes = n;
        self
    }
    /// How connectivity is enforced.
    pub fn connectivity(mut self, c: Connectivity) -> Self {
        self.connectivity = c;
        self
    }
    /// Adds `criterion <= value`.
    pub fn cap(mut self, criterion: Criterion, value: f64) -> Self {
        self.caps.push(Cap { criterion, value });
        self
    }
    /// Adds caps.
    pub fn caps(mut self, caps: &[Cap]) -> Self {
        self.caps.extend_from_slice(caps);
        self
    }
    /// Cut sets `S` (not containing `s`, each containing a mandatory node): at least one used
    /// arc enters `S` (eq. 7).
    pub fn cuts(mut self, cuts: &[Vec<NodeId>]) -> Self {
        self.cuts.extend(cuts.iter().cloned());
        self
    }

    /// Compiles the model with the given objective.
    pub fn minimise(&self, objective: StageObjective) -> CompiledModel {
        let g = self.graph;
        let m = self.mission;
        let (s, d) = (m.start, m.end);
        let n = g.node_count();
        let mut model = LinearModel::new("agvplan-flow");

        // Arc variables phi_a in {0, 1}.
        let arc_cols: Vec<Col> = g
            .arcs()
            .map(|a| {
                model.column(
                    format!("x_{}_{}", a.from.index(), a.to.index()),
                    0.0,
                    1.0,
                    true,
                )
            })
            .collect();
        let mut into: Vec<LinExpr> = vec![LinExpr::new(); n];
        let mut out_of: Vec<LinExpr> = vec![LinExpr::new(); n];
        let mut distance = LinExpr::new();
        let mut preference = LinExpr::new();
        for (i, a) in g.arcs().enumerate() {
            into[a.to.index()].add(arc_cols[i], 1.0);
            out_of[a.from.index()].add(arc_cols[i], 1.0);
            distance.add(arc_cols[i], g.distance(a.edge)); // eq. 4
            preference.add(arc_cols[i], g.preference(a.edge)); // eq. 5
        }

        for v in g.node_ids() {
            let vi = v.index();
            // eq. 1a / 2: in(v) - out(v) = [v = d] - [v = s].
            let balance = f64::from(u8::from(v == d)) - f64::from(u8::from(v == s));
            let name = if v == s && v != d {
                format!("start_{vi}")
            } else if v == d && v != s {
                format!("end_{vi}")
            } else {
                format!("balance_{vi}")
            };
            model.row(
                name,
                into[vi].plus_scaled(&out_of[vi], -1.0),
                Sense::Eq,
                balance,
            );
            // eq. 1b: passes(v) = in(v) + [v = s != d] <= N.
            if let Some(cap) = self.max_passes {
                let start_pass = f64::from(u8::from(v == s && s != d));
                model.row(
                    format!("passes_{vi}"),
                    into[vi].clone(),
                    Sense::Le,
                    f64::from(cap) - start_pass,
                );
            }
        }
        // eq. 3: every mandatory node other than s is entered.
        for t in m.targets() {
            model.row(
                format!("visit_{}", t.index()),
                into[t.index()].clone(),
                Sense::Ge,
                1.0,
            );
        }

        match self.connectivity {
            Connectivity::MultiCommodity => self.add_commodities(&mut model, &arc_cols),
            Connectivity::CutRounds | Connectivity::LpCutRounds => {}
        }
        for (i, set) in self.cuts.iter().enumerate() {
            let mut inside = vec![false; n];
            for v in set {
                inside[v.index()] = true;
            }
            let mut entering = LinExpr::new();
            for (ai, a) in g.arcs().enumerate() {
                if inside[a.to.index()] && !inside[a.from.index()] {
                    entering.add(arc_cols[ai], 1.0);
                }
            }
            model.row(format!("cut_{i}"), entering, Sense::Ge, 1.0);
        }

        for cap in &self.caps {
            let (name, expr) = match cap.criterion {
                Criterion::Distance => ("cap_distance", &distance),
                Criterion::Preference => ("cap_preference", &preference),
            };
            model.row(name.to_string(), expr.clone(), Sense::Le, cap.value);
        }

        let objective_expr = match objective {
            StageObjective::Distance => distance.clone(),
            StageObjective::Preference => preference.clone(),
            StageObjective::Weighted(lambda) => distance.plus_scaled(&preference, lambda),
        };
        model.set_objective(objective_expr);
        CompiledModel {
            model,
            arc_cols,
            distance: distance.normalized(),
            preference: preference.normalized(),
        }
    }

    /// eq. 6: for each mandatory node k != s, a unit flow f^k from s to k with f^k_a <= phi_a.
    /// Arcs into s and out of k are left out: a simple s-k path never uses them.
    fn add_commodities(&self, model: &mut LinearModel, arc_cols: &[Col]) {
        let g = self.graph;
        let s = self.mission.start;
        for k in self.mission.targets() {
            let ki = k.index();
            let mut net_out: Vec<LinExpr> = vec![LinExpr::new(); g.node_count()];
            for (ai, a) in g.arcs().enumerate() {
                if a.to == s || a.from == k {
                    continue;
                }
                let f = model.column(
                    format!("f_{ki}_{}_{}", a.from.index(), a.to.index()),
                    0.0,
                    f64::INFINITY, // f <= phi <= 1 bounds it
                    false,
                );
                net_out[a.from.index()].add(f, 1.0);
                net_out[a.to.index()].add(f, -1.0);
                let mut link = LinExpr::new();
                link.add(f, 1.0).add(arc_cols[ai], -1.0);
                model.row(
                    format!("link_{ki}_{}_{}", a.from.index(), a.to.index()),
                    link,
                    Sense::Le,
                    0.0,
                );
            }
            for v in g.node_ids() {
                let supply = if v == s {
                    1.0
                } else if v == k {
                    -1.0
                } else {
                    0.0
                };
                let expr = std::mem::take(&mut net_out[v.index()]);
                if expr.terms.is_empty() && supply == 0.0 {
                    continue;
                }
                model.row(format!("com_{ki}_{}", v.index()), expr, Sense::Eq, supply);
            }
        }
    }
}
