//! The independent validator: every plan the library returns passes through it.
//!
//! It looks only at the graph, the mission and the walk's node sequence, and recomputes the
//! costs itself; it shares no code with the solvers.

use crate::graph::{Graph, NodeId};
use crate::mission::Mission;

/// What a walk must satisfy beyond being a walk of the mission.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Requirements {
    /// At most this many passes through a node.
    pub max_passes: Option<u32>,
    /// Largest total distance.
    pub distance_cap: Option<f64>,
    /// Largest total preference.
    pub preference_cap: Option<f64>,
}

/// Costs recomputed from the walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recomputed {
    /// Total distance, recomputed.
    pub distance: f64,
    /// Total preference, recomputed.
    pub preference: f64,
}

/// Relative tolerance for comparing reported and recomputed costs, and for caps (the MILP's
/// feasibility tolerance).
pub const COST_TOLERANCE: f64 = 1e-6;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= COST_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// Number of passes through each node: a pass is a stay at the node; the start of an open walk
/// is one pass, and a closed walk's start and end are the same pass.
pub fn passes(graph: &Graph, walk: &[NodeId]) -> Vec<u32> {
    let mut count = vec![0u32; graph.node_count()];
    for v in walk {
        count[v.index()] += 1;
    }
    if walk.len() > 1 && walk.first() == walk.last() {
        count[walk[0].index()] -= 1;
    }
    count
}

/// Checks the walk and, if given, the reported `(distance, preference)`.
pub fn validate(
    graph: &Graph,
    mission: &Mission,
    walk: &[NodeId],
    reported: Option<(f64, f64)>,
    req: &Requirements,
) -> Result<Recomputed, String> {
    let label = |v: NodeId| graph.label(v).to_string();
    let (&first, &last) = match (walk.first(), walk.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => return Err("the walk is empty".into()),
    };
    if first != mission.start {
        return Err(format!(
            "the walk starts at '{}', not at the start '{}'",
            label(first),
            label(mission.start)
        ));
    }
    if last != mission.end {
        return Err(format!(
            "the walk ends at '{}', not at the end '{}'",
            label(last),
            label(mission.end)
        ));
    }
    let (mut distance, mut preference) = (0.0, 0.0);
    for pair in walk.windows(2) {
        let Some(e) = graph.find_edge(pair[0], pair[1]) else {
            return Err(format!(
                "step '{}' -> '{}' is not an edge of the graph",
                label(pair[0]),
                label(pair[1])
            ));
        };
        distance += graph.distance(e);
        preference += graph.preference(e);
    }
    let mut seen = vec![false; graph.node_count()];
    for v in walk {
        seen[v.index()] = true;
    }
    if let Some(&m) = mission.mandatory.iter().find(|m| !seen[m.index()]) {
        return Err(format!("mandatory node '{}' is not visited", label(m)));
    }
    if let Some(n) = req.max_passes {
        let p = passes(graph, walk);
        if let Some(v) = graph.node_ids().find(|v| p[v.index()] > n) {
            return Err(format!(
                "node '{}' is passed {} times, more than the limit {n}",
                label(v),
                p[v.index()]
            ));
        }
    }
    if let Some((d, p)) = reported {
        if !close(d, distance) {
            return Err(format!(
                "reported distance {d} but the walk's is {distance}"
            ));
        }
        if !close(p, preference) {
            return Err(format!(
                "reported preference {p} but the walk's is {preference}"
            ));
        }
    }
    let over = |value: f64, cap: f64| value > cap + COST_TOLERANCE * cap.abs().max(1.0);
    if let Some(cap) = req.distance_cap {
        if over(distance, cap) {
            return Err(format!("distance {distance} exceeds the cap {cap}"));
        }
    }
    if let Some(cap) = req.preference_cap {
        if over(preference, cap) {
            return Err(format!("preference {preference} exceeds the cap {cap}"));
        }
    }
    Ok(Recomputed {
        distance,
        preference,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Graph, Mission) {
        let g = crate::io::edgelist::parse("s a 1 1\na d 2 1\ns d 5 0\nd e 1 0\n", None).unwrap();
        let m = Mission::new(
            g.find("s").unwrap(),
            g.find("d").unwrap(),
            vec![g.find("a").unwrap()],
        );
        (g, m)
    }

    #[test]
    fn accepts_a_valid_walk_and_recomputes_costs() {
        let (g, m) = setup();
        let w: Vec<_> = ["s", "a", "d"].iter().map(|l| g.find(l).unwrap()).collect();
        let c = validate(&g, &m, &w, Some((3.0, 2.0)), &Requirements::default()).unwrap();
        assert_eq!((c.distance, c.preference), (3.0, 2.0));
    }

    #[test]
    fn rejects_each_kind_of_bad_walk() {
        let (g, m) = setup();
        let ids = |ls: &[&str]| ls.iter().map(|l| g.find(l).unwrap()).collect::<Vec<_>>();
        let none = Requirements::default();
        type BadWalk<'a> = (Vec<NodeId>, Option<(f64, f64)>, Requirements, &'a str);
        let cases: Vec<BadWalk> = vec![
            (vec![], None, none, "empty"),
            (ids(&["a", "d"]), None, none, "starts at"),
            (ids(&["s", "a"]), None, none, "ends at"),
            (ids(&["s", "d"]), None, none, "not visited"),
            (ids(&["s", "a", "e", "d"]), None, none, "is not an edge"),
            (
                ids(&["s", "a", "d"]),
                Some((4.0, 2.0)),
                none,
                "reported distance",
            ),
            (
                ids(&["s", "a", "d"]),
                Some((3.0, 1.0)),
                none,
                "reported preference",
            ),
            (
                ids(&["s", "a", "d"]),
                None,
                Requirements {
                    distance_cap: Some(2.5),
                    ..none
                },
                "exceeds the cap",
            ),
            (
                ids(&["s", "a", "d", "a", "d"]),
                None,
                Requirements {
                    max_passes: Some(1),
                    ..none
                },
                "passed 2 times",
            ),
        ];
        for (walk, reported, req, needle) in cases {
            let err = validate(&g, &m, &walk, reported, &req).unwrap_err();
            assert!(err.contains(needle), "{needle}: {err}");
        }
    }

    #[test]
    fn closed_walk_start_is_one_pass() {
        let g = crate::io::edgelist::parse("c x 1\n", None).unwrap();
        let w: Vec<_> = ["x", "c", "x"].iter().map(|l| g.find(l).unwrap()).collect();
        let p = passes(&g, &w);
        assert_eq!(p[g.find("x").unwrap().index()], 1);
        assert_eq!(p[g.find("c").unwrap().index()], 1);
    }
}
