//! The compiled model itself: clarabel's LP bound against HiGHS's LP relaxation, exported files
//! read back by HiGHS, and the JSON graph format's round trip.

mod common;

use agvplan::graph::generate::{random_geometric, random_nodes};
use agvplan::io::json::{parse_document, write, GraphDocument};
use agvplan::mission::Mission;
use agvplan::planning::model::export::{write_model, ModelFormat};
use agvplan::planning::model::formulation::{
    Connectivity, Criterion, FlowFormulation, StageObjective,
};
use agvplan::planning::solvers::clarabel::{lp_relaxation, LpOutcome};
use agvplan::planning::solvers::highs::{self, MilpSettings, MilpStatus};
use std::ffi::CString;

fn instance(n: usize, k: usize, seed: u64) -> (agvplan::graph::Graph, Mission) {
    let g = random_geometric(n, 5.0, 1000.0, seed);
    let picks = random_nodes(&g, k + 2, seed + 7);
    let m = Mission::new(picks[0], picks[1], picks[2..].to_vec());
    (g, m)
}

const NO_LIMIT: MilpSettings = MilpSettings {
    time_limit: None,
    threads: None,
};

#[test]
fn clarabel_lp_bound_equals_highs_lp_relaxation() {
    for seed in 0..6u64 {
        let (g, m) = instance(25, 4, seed);
        for (objective, cap) in [
            (StageObjective::Distance, None),
            (StageObjective::Preference, Some(1.3)),
        ] {
            let mut f = FlowFormulation::new(&g, &m);
            if let Some(factor) = cap {
                let d = highs::solve(&f.minimise(StageObjective::Distance).model, &NO_LIMIT)
                    .unwrap()
                    .objective
                    .unwrap();
                f = f.cap(Criterion::Distance, factor * d);
            }
            let model = f.minimise(objective).model;
            let highs_lp = highs::solve(&model.relaxed(), &NO_LIMIT).unwrap();
            assert_eq!(highs_lp.status, MilpStatus::Optimal);
            let h = highs_lp.objective.unwrap();
            let LpOutcome::Solved(c) = lp_relaxation(&model, None).unwrap() else {
                panic!("clarabel did not solve the LP");
            };
            let rel = (c.value - h).abs() / h.abs().max(1e-9);
            assert!(
                rel <= 1e-6,
                "seed {seed} {objective:?}: clarabel {} vs HiGHS {h}",
                c.value
            );
            let mip = highs::solve(&model, &NO_LIMIT).unwrap().objective.unwrap();
            assert!(c.value <= mip + 1e-6 * mip.abs().max(1.0));
        }
    }
}

/// Reads a model file with HiGHS itself and returns the optimum it finds.
fn highs_solves_file(path: &std::path::Path) -> f64 {
    use highs_sys::*;
    let file = CString::new(path.to_str().unwrap()).unwrap();
    unsafe {
        let h = Highs_create();
        let flag = CString::new("output_flag").unwrap();
        Highs_setBoolOptionValue(h, flag.as_ptr(), 0);
        assert_eq!(
            Highs_readModel(h, file.as_ptr()),
            0,
            "HiGHS reads {}",
            path.display()
        );
        assert_eq!(Highs_run(h), 0);
        let obj = Highs_getObjectiveValue(h);
        Highs_destroy(h);
        obj
    }
}

#[test]
fn exported_models_solve_to_the_same_optimum_in_highs() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 0..3u64 {
        let (g, m) = instance(20, 3, seed);
        for conn in [Connectivity::MultiCommodity, Connectivity::CutRounds] {
            let model = FlowFormulation::new(&g, &m)
                .connectivity(conn)
                .minimise(StageObjective::Distance)
                .model;
            let ours = highs::solve(&model, &NO_LIMIT).unwrap().objective.unwrap();
            for format in [ModelFormat::Lp, ModelFormat::Mps] {
                let ext = if format == ModelFormat::Lp {
                    "lp"
                } else {
                    "mps"
                };
                let path = dir.path().join(format!("m{seed}.{ext}"));
                std::fs::write(&path, write_model(&model, format, "test")).unwrap();
                let theirs = highs_solves_file(&path);
                assert!(
                    (ours - theirs).abs() <= 1e-6 * ours.max(1.0),
                    "{ext}: {ours} vs {theirs}"
                );
            }
        }
    }
}

#[test]
fn json_graph_round_trip_is_exact() {
    let mut g = random_geometric(40, 5.0, 1000.0, 3);
    let ids: Vec<_> = g.edge_ids().collect();
    for (i, e) in ids.into_iter().enumerate() {
        let edge = g.edge_mut(e);
        edge.max_slope = Some(i as f64 * 0.1 + 1.0 / 3.0);
        edge.attributes.insert("wetness".into(), 0.1 * i as f64);
    }
    let mut doc = GraphDocument {
        name: Some("round \"trip\"".into()),
        graph: g,
        ..GraphDocument::default()
    };
    doc.metadata.insert("seed".into(), serde_json::json!(3));
    let text = write(&doc);
    let back = parse_document(&text, None).unwrap();
    assert_eq!(write(&back), text);
    for v in doc.graph.node_ids() {
        assert_eq!(doc.graph.node(v), back.graph.node(v));
    }
    for e in doc.graph.edge_ids() {
        assert_eq!(doc.graph.edge(e), back.graph.edge(e));
        assert_eq!(doc.graph.endpoints(e), back.graph.endpoints(e));
    }
}
