//! Parallel edges (issue 42): a multigraph plans as the input gives it. Checked against an
//! exhaustive bi-criteria search on the multigraph itself, and against the same graph with
//! each parallel edge subdivided by hand (split in halves, not as the builder splits it).

use agvplan::graph::Graph;
use agvplan::mission::Mission;
use agvplan::planning::{pareto_front, solve, Engine, Objective, SolveSettings, SolveStatus};
use rand::{Rng, SeedableRng};
use std::collections::{HashMap, VecDeque};

/// An edge of the multigraph: endpoints, distance, preference.
type MultiEdge = (usize, usize, f64, f64);

/// Every Pareto-optimal `(distance, preference)` of walks from `s` to `d` through every node
/// of `mandatory`, by label correcting on (node, visited set) over the multigraph's edges,
/// each parallel edge on its own. Exact: costs are non-negative, labels dominated at their
/// state are dropped.
fn exhaustive_front(
    n: usize,
    edges: &[MultiEdge],
    s: usize,
    d: usize,
    mandatory: &[usize],
) -> Vec<(f64, f64)> {
    let bit = |v: usize| {
        mandatory
            .iter()
            .position(|&m| m == v)
            .map_or(0, |i| 1u32 << i)
    };
    let full = (1u32 << mandatory.len()) - 1;
    let mut adj = vec![Vec::new(); n];
    for &(a, b, dist, pref) in edges {
        adj[a].push((b, dist, pref));
        adj[b].push((a, dist, pref));
    }
    let mut labels: HashMap<(usize, u32), Vec<(f64, f64)>> = HashMap::new();
    let start = (s, bit(s));
    labels.insert(start, vec![(0.0, 0.0)]);
    let mut queue = VecDeque::from([(start, (0.0, 0.0))]);
    while let Some(((v, mask), (dv, pv))) = queue.pop_front() {
        if !labels[&(v, mask)].contains(&(dv, pv)) {
            continue; // dominated since it was queued
        }
        for &(w, dist, pref) in &adj[v] {
            let state = (w, mask | bit(w));
            let label = (dv + dist, pv + pref);
            let at = labels.entry(state).or_default();
            if at.iter().any(|&(a, b)| a <= label.0 && b <= label.1) {
                continue;
            }
            at.retain(|&(a, b)| !(label.0 <= a && label.1 <= b));
            at.push(label);
            queue.push_back((state, label));
        }
    }
    let mut front = labels.remove(&(d, full)).unwrap_or_default();
    front.sort_by(|a, b| a.partial_cmp(b).unwrap());
    front
}

/// The edge list of a multigraph, nodes `n0..`.
fn edge_list(edges: &[MultiEdge]) -> String {
    edges
        .iter()
        .map(|&(a, b, d, p)| format!("n{a} n{b} {d} {p}\n"))
        .collect()
}

/// The same graph with every second and later parallel edge subdivided by hand at a node
/// `h<i>`, its costs split in halves.
fn subdivided_by_hand(edges: &[MultiEdge]) -> String {
    let mut seen = std::collections::HashSet::new();
    let mut out = String::new();
    for (i, &(a, b, d, p)) in edges.iter().enumerate() {
        if seen.insert((a.min(b), a.max(b))) {
            out.push_str(&format!("n{a} n{b} {d} {p}\n"));
        } else {
            out.push_str(&format!("n{a} h{i} {} {}\n", d / 2.0, p / 2.0));
            out.push_str(&format!("h{i} n{b} {} {}\n", d / 2.0, p / 2.0));
        }
    }
    out
}

fn mission(g: &Graph, s: usize, d: usize, mandatory: &[usize]) -> Mission {
    let id = |v: usize| g.find(&format!("n{v}")).expect("node exists");
    Mission::new(id(s), id(d), mandatory.iter().map(|&v| id(v)).collect())
}

/// A seeded connected multigraph on `n` nodes: a path, then random edges, a third of them
/// repeating a pair already joined (with other costs).
fn random_multigraph(rng: &mut impl Rng, n: usize) -> Vec<MultiEdge> {
    let cost = |rng: &mut dyn rand::RngCore| f64::from(rng.random_range(1..20u32));
    let mut edges: Vec<MultiEdge> = (1..n).map(|v| (v - 1, v, cost(rng), cost(rng))).collect();
    for _ in 0..n {
        if rng.random_bool(1.0 / 3.0) {
            let (a, b, _, _) = edges[rng.random_range(0..edges.len())];
            edges.push((b, a, cost(rng), cost(rng)));
        } else {
            let a = rng.random_range(0..n);
            let b = rng.random_range(0..n);
            if a != b {
                edges.push((a, b, cost(rng), cost(rng)));
            }
        }
    }
    edges
}

fn points(front: &agvplan::planning::front::Front) -> Vec<(f64, f64)> {
    front
        .points
        .iter()
        .map(|p| (p.distance, p.preference))
        .collect()
}

#[test]
fn the_short_steep_track_and_the_long_safe_one_are_both_kept() {
    let g = agvplan::io::edgelist::parse("s a 1 5\na s 2 0\na d 1 0\n", None).unwrap();
    assert_eq!(g.input_edges().len(), 3);
    let m = Mission::new(g.find("s").unwrap(), g.find("d").unwrap(), vec![]);
    let fast = solve(
        &g,
        &m,
        &SolveSettings::default().objective(Objective::Distance),
    )
    .unwrap();
    let plan = fast.plan.as_ref().unwrap();
    assert_eq!((plan.distance, plan.preference), (2.0, 5.0));
    assert_eq!(plan.labels(&g), ["s", "a", "d"]);
    let safe = solve(
        &g,
        &m,
        &SolveSettings::default().objective(Objective::Lex { eps: 1.0 }),
    )
    .unwrap();
    let plan = safe.plan.as_ref().unwrap();
    assert_eq!((plan.distance, plan.preference), (3.0, 0.0));
    // The walk prints as the input names it; `via` says which of the two tracks it took.
    assert_eq!(plan.labels(&g), ["s", "a", "d"]);
    assert_eq!(safe.to_json(&g)["via"], serde_json::json!(["a~s~2"]));
    assert_eq!(
        points(&pareto_front(&g, &m).unwrap()),
        [(2.0, 5.0), (3.0, 0.0)]
    );
}

#[test]
fn multigraphs_plan_as_exhaustive_search_and_the_hand_subdivided_graph_say() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    for case in 0..40 {
        let n = rng.random_range(4..7);
        let edges = random_multigraph(&mut rng, n);
        let (s, d) = (0, rng.random_range(0..n));
        let mandatory: Vec<usize> = (1..n).filter(|_| rng.random_bool(0.5)).take(3).collect();
        let want = exhaustive_front(n, &edges, s, d, &mandatory);
        let multi = agvplan::io::edgelist::parse(&edge_list(&edges), None).unwrap();
        let hand = agvplan::io::edgelist::parse(&subdivided_by_hand(&edges), None).unwrap();
        let (mm, mh) = (
            mission(&multi, s, d, &mandatory),
            mission(&hand, s, d, &mandatory),
        );
        let got = points(&pareto_front(&multi, &mm).unwrap());
        assert_eq!(got, want, "case {case}: front of {edges:?}");
        assert_eq!(
            got,
            points(&pareto_front(&hand, &mh).unwrap()),
            "case {case}"
        );
        for engine in [Engine::Dp, Engine::Reduced, Engine::Full] {
            for objective in [Objective::Distance, Objective::Lex { eps: 0.25 }] {
                let settings = SolveSettings::default().objective(objective).engine(engine);
                let a = solve(&multi, &mm, &settings).unwrap();
                let b = solve(&hand, &mh, &settings).unwrap();
                assert_eq!(a.status, SolveStatus::Optimal, "case {case} {engine:?}");
                let (pa, pb) = (a.plan.unwrap(), b.plan.unwrap());
                // Distance alone leaves the preference of tied walks open.
                let key = |p: &agvplan::planning::Plan| match objective {
                    Objective::Distance => (p.distance, 0.0),
                    _ => (p.distance, p.preference),
                };
                assert_eq!(key(&pa), key(&pb), "case {case} {engine:?} {objective:?}");
                if matches!(objective, Objective::Distance) {
                    assert_eq!(pa.distance, want[0].0, "case {case}: the shortest walk");
                } else {
                    let cap = 1.25 * want[0].0 + 1e-9;
                    let least = want.iter().filter(|w| w.0 <= cap).map(|w| w.1);
                    assert_eq!(
                        Some(pa.preference),
                        least.reduce(f64::min),
                        "case {case}: lex"
                    );
                }
                let labels = pa.labels(&multi);
                assert!(labels.iter().all(|l| !l.contains('~')), "{labels:?}");
            }
        }
    }
}

#[test]
fn a_parallel_edge_round_trips_through_the_json_format() {
    let g = agvplan::io::edgelist::parse("a b 1 5\na b 2 0\nb a 3 1\nb c 1 1\n", None).unwrap();
    assert_eq!((g.node_count(), g.edge_count()), (5, 6));
    let doc = agvplan::io::json::GraphDocument {
        graph: g,
        ..Default::default()
    };
    let text = agvplan::io::json::write(&doc);
    assert_eq!(text.matches("\"u\":").count(), 4, "{text}");
    assert!(!text.contains('~'), "{text}");
    let back = agvplan::io::json::parse(&text, None).unwrap();
    assert_eq!(
        agvplan::io::json::write(&agvplan::io::json::GraphDocument {
            graph: back,
            ..Default::default()
        }),
        text
    );
}

#[test]
fn a_subdividing_label_taken_by_a_node_is_an_error() {
    let e = agvplan::io::edgelist::parse("a b 1\na~b~2 c 1\na b 2\n", None).unwrap_err();
    assert!(
        e.to_string().contains("'a~b~2' would repeat a node label"),
        "{e}"
    );
}

#[test]
fn a_nav2_file_with_two_tracks_between_the_same_nodes_plans_and_routes_by_its_own_ids() {
    let node = |id: i64, x: f64| {
        format!(
            r#"{{"type": "Feature", "properties": {{"id": {id}, "frame": "map"}}, "geometry": {{"type": "Point", "coordinates": [{x}, 0.0]}}}}"#
        )
    };
    let edge = |id: i64, from: i64, to: i64, cost: f64| {
        format!(
            r#"{{"type": "Feature", "properties": {{"id": {id}, "startid": {from}, "endid": {to}, "cost": {cost}}}, "geometry": {{"type": "MultiLineString", "coordinates": []}}}}"#
        )
    };
    let features = [
        node(1, 0.0),
        node(2, 10.0),
        node(3, 20.0),
        edge(10, 1, 2, 10.0),
        edge(11, 2, 1, 10.0),
        edge(12, 1, 2, 25.0), // a second, longer track between 1 and 2
        edge(13, 2, 1, 25.0),
        edge(14, 2, 3, 10.0),
        edge(15, 3, 2, 10.0),
    ];
    let text = format!(
        r#"{{"type": "FeatureCollection", "features": [{}]}}"#,
        features.join(", ")
    );
    let doc = agvplan::io::nav2::parse(&text, None).unwrap();
    let g = &doc.graph;
    assert_eq!(g.input_edges().len(), 3);
    let (a, c) = (g.find("1").unwrap(), g.find("3").unwrap());
    let plan = solve(
        g,
        &Mission::new(a, c, vec![]),
        &SolveSettings::default().objective(Objective::Distance),
    )
    .unwrap()
    .plan
    .unwrap();
    assert_eq!(plan.labels(g), ["1", "2", "3"]);
    let route = agvplan::io::nav2::route(g, &plan.walk).unwrap();
    assert_eq!(route["nodes"], serde_json::json!([1, 2, 3]));
    assert_eq!(route["edges"], serde_json::json!([10, 14]));
    // The long track taken on purpose (its subdividing node mandatory) routes by ids 12 / 13.
    let s = g.find("1~2~2").unwrap();
    let plan = solve(
        g,
        &Mission::new(c, a, vec![s]),
        &SolveSettings::default().objective(Objective::Distance),
    )
    .unwrap()
    .plan
    .unwrap();
    let route = agvplan::io::nav2::route(g, &plan.walk).unwrap();
    assert_eq!(route["edges"], serde_json::json!([15, 13]), "{route}");
    // Written back, the file has its own three nodes and six arcs, and reads as it did.
    let written = agvplan::io::nav2::write(&doc, g);
    assert_eq!(written.matches("\"startid\"").count(), 6, "{written}");
    assert!(!written.contains('~'), "{written}");
    let again = agvplan::io::nav2::parse(&written, None).unwrap();
    assert_eq!(again.graph.input_edges().len(), 3);
    assert_eq!(again.graph.edge_count(), g.edge_count());
    // One arc of a pair left without its reverse is still a one-way edge, named.
    let one_way = text.replace(&format!(", {}", edge(13, 2, 1, 25.0)), "");
    let e = agvplan::io::nav2::parse(&one_way, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("edge 12 (1 -> 2) is one-way"), "{e}");
}
