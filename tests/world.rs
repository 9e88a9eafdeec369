//! A scientific regression test of the shipped world: it fails if the default graph and teacher
//! lose their design targets (PCO interventions, headroom, random-fault share, the information
//! ceilings of both feature sets on a new map, the hidden residual's gap), or if PCMCO on the
//! shipped network's preferences collapses into PCO. And a world whose loose ground is all
//! hidden residual misses the ceilings: the ceiling targets can fail.

use agvplan::experiments::benchmark::Benchmark;
use agvplan::experiments::calibration::{
    calibrate, ceiling_figures, CEILING_BUDGET, PAPER_CEILING_TARGETS,
};
use agvplan::experiments::calibration::{
    GLITCH_SHARE_MAX, HEADROOM_TARGETS, PAPER_PCO_INTERVENTIONS, PCO_DISTANCE_RANGE, PCO_TOLERANCE,
};
use agvplan::experiments::ceilings::Ceilings;
use agvplan::experiments::tradeoff::BUDGETS;
use agvplan::experiments::world::loose_ground_of;
use agvplan::learn::costs::{apply_model, CostKind};
use agvplan::learn::model_file::ModelFile;
use agvplan::planning::{solve, Objective, Probe, SolveSettings};
use agvplan::sim::FailureModel;
use agvplan::terrain::fields::LooseGround;
use agvplan::terrain::waypoints::WaypointParams;
use agvplan::terrain::TerrainSource;
use std::path::PathBuf;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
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
            let pco = solve(
                &g,
                &mission,
                &SolveSettings::default().lp_bound(agvplan::planning::LpBound::Never),
            )
            .unwrap()
            .plan
            .unwrap();
            let settings = SolveSettings::default()
                .objective(Objective::Probe)
                .probe(Probe::Ordered)
                .lp_bound(agvplan::planning::LpBound::Never);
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

#[test]
fn the_shipped_world_meets_its_design_targets() {
    let doc = agvplan::io::read_graph_document(&repo("instances/jacksboro.json"), None).unwrap();
    let loose = loose_ground_of(&doc).unwrap();
    assert_eq!(
        loose,
        LooseGround::default(),
        "the shipped graph is the default world"
    );
    let c = calibrate(&doc.graph, loose, &FailureModel::default(), false).unwrap();
    let missed: Vec<String> = c
        .checks
        .iter()
        .filter(|k| !k.met)
        .map(|k| format!("{}: {} (wanted {})", k.name, k.measured, k.target))
        .collect();
    assert!(missed.is_empty(), "missed: {missed:#?}");
    // The per-class targets once more from the figures themselves, and one the checks leave
    // out: safer routes must exist.
    for (k, f) in c.classes.iter().enumerate() {
        let class = f.class.name();
        let [lo, hi] = PCO_DISTANCE_RANGE;
        assert!(
            (lo..=hi).contains(&f.pco_distance),
            "{class}: PCO distance {}",
            f.pco_distance
        );
        let paper = PAPER_PCO_INTERVENTIONS[k];
        assert!(
            (f.pco_interventions - paper).abs() <= PCO_TOLERANCE * paper,
            "{class}: PCO interventions {} against {paper}",
            f.pco_interventions
        );
        assert!(
            f.headroom_cut >= HEADROOM_TARGETS[k],
            "{class}: headroom {} below {}",
            f.headroom_cut,
            HEADROOM_TARGETS[k]
        );
        assert!(
            f.risky_edge_share < 0.9,
            "{class}: {} of the edges are risky: safer routes must exist",
            f.risky_edge_share
        );
    }
    assert!(c.classes[0].glitch_share <= GLITCH_SHARE_MAX);
    // The ceilings are the world's: more features, more of the oracle's cut, at every budget
    // where the oracle cuts anything.
    for class in &c.ceilings {
        for (p, e) in class.paper.iter().zip(&class.extended).skip(1) {
            let (p, e) = (p.unwrap(), e.unwrap());
            assert!(
                e + 0.05 >= p,
                "{}: extended {e} far below paper {p}",
                class.class.name()
            );
            assert!(
                e <= 1.0 + 1e-9,
                "{}: a ceiling above the oracle",
                class.class.name()
            );
        }
    }
}

#[test]
fn a_world_whose_loose_ground_is_all_hidden_misses_its_ceilings() {
    let hidden = LooseGround {
        hidden_share: 1.0,
        ..LooseGround::default()
    };
    let params = WaypointParams {
        loose_ground: hidden,
        ..WaypointParams::default()
    };
    let source = TerrainSource::dem(None, None).unwrap();
    let (_, doc) = agvplan::terrain::build(&source, &params).unwrap();
    let ceilings = Ceilings::of_world(FailureModel::default(), hidden).unwrap();
    let figures = ceiling_figures(&doc.graph, &ceilings, 20).unwrap();
    let k = BUDGETS.iter().position(|b| *b == CEILING_BUDGET).unwrap();
    let fine = figures[0].paper[k].unwrap();
    assert!(
        fine < PAPER_CEILING_TARGETS[0],
        "with loose ground all hidden, the paper features still capture {fine} in fine weather"
    );
}
