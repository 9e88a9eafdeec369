//! A scientific regression test of the shipped world: it fails if the default graph and teacher
//! lose their design targets (PCO interventions, headroom, random-fault share), or if PCMCO on
//! the shipped network's preferences collapses into PCO.

use agvplan::experiments::benchmark::Benchmark;
use agvplan::experiments::calibration::{
    class_figures, GLITCH_SHARE_MAX, HEADROOM_TARGETS, PAPER_PCO_INTERVENTIONS, PCO_DISTANCE_RANGE,
    PCO_TOLERANCE,
};
use agvplan::learn::costs::{apply_model, CostKind};
use agvplan::learn::model_file::ModelFile;
use agvplan::planning::{solve, Objective, Probe, SolveSettings};
use agvplan::sim::FailureModel;
use std::path::PathBuf;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

#[test]
fn the_shipped_world_meets_its_design_targets() {
    let graph = agvplan::io::read_graph(&repo("instances/jacksboro.json"), None).unwrap();
    let figures = class_figures(&graph, &FailureModel::default(), 50).unwrap();
    for (k, c) in figures.iter().enumerate() {
        let class = c.class.name();
        let [lo, hi] = PCO_DISTANCE_RANGE;
        assert!(
            (lo..=hi).contains(&c.pco_distance),
            "{class}: PCO distance {}",
            c.pco_distance
        );
        let paper = PAPER_PCO_INTERVENTIONS[k];
        assert!(
            (c.pco_interventions - paper).abs() <= PCO_TOLERANCE * paper,
            "{class}: PCO interventions {} against {paper}",
            c.pco_interventions
        );
        assert!(
            c.headroom_cut >= HEADROOM_TARGETS[k],
            "{class}: headroom {} below {}",
            c.headroom_cut,
            HEADROOM_TARGETS[k]
        );
        assert!(
            c.risky_edge_share < 0.9,
            "{class}: {} of the edges are risky: safer routes must exist",
            c.risky_edge_share
        );
    }
    assert!(figures[0].glitch_share <= GLITCH_SHARE_MAX);
}

#[test]
fn pcmco_on_the_shipped_network_does_not_collapse_into_pco() {
    let graph = agvplan::io::read_graph(&repo("instances/jacksboro.json"), None).unwrap();
    let bench = Benchmark::load(&repo("instances/benchmarks/instances.json")).unwrap();
    let nn = ModelFile::load(&repo("results/model-mlp.json")).unwrap();
    for class in ["fine", "moderate", "difficult"] {
        let (mut detours, mut n) = (0, 0);
        let (mut predicted_pco, mut predicted_pcmco) = (0.0, 0.0);
        for inst in bench.instances.iter().filter(|i| i.group == class) {
            let mission = inst.mission(&graph).unwrap();
            let mut g = graph.clone();
            apply_model(
                &mut g,
                &nn.model,
                nn.feature_set(),
                inst.weather,
                CostKind::Expected,
            )
            .unwrap();
            let pco = solve(&g, &mission, &SolveSettings::default().lp_bound(false))
                .unwrap()
                .plan
                .unwrap();
            let settings = SolveSettings::default()
                .objective(Objective::Probe)
                .probe(Probe::Ordered)
                .lp_bound(false);
            let pcmco = solve(&g, &mission, &settings).unwrap().plan.unwrap();
            n += 1;
            if pcmco.distance > pco.distance * (1.0 + 1e-9) {
                detours += 1;
            }
            // The ordered probe is never worse by the network's own preference than PCO.
            assert!(pcmco.preference <= pco.preference + 1e-9);
            predicted_pco += pco.preference;
            predicted_pcmco += pcmco.preference;
        }
        assert!(
            detours * 3 >= n,
            "{class}: NN + PCMCO leaves the shortest walk on only {detours} of {n} instances"
        );
        assert!(
            predicted_pcmco < predicted_pco,
            "{class}: no predicted gain ({predicted_pcmco} against {predicted_pco})"
        );
    }
}
