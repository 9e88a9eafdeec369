//! The experiment pipeline end to end on a tiny benchmark: runs are deterministic, shards merge
//! into the single run byte for byte, and the tables come out.

use agvplan::experiments::benchmark::generate;
use agvplan::experiments::runs::{
    merge, methods, read_rows, run, write_rows, Learner, Learners, Shard,
};
use agvplan::experiments::tables::{table1, table2};
use agvplan::experiments::tradeoff;
use agvplan::learn::data::FeatureSet;
use agvplan::learn::logistic::LogisticParams;
use agvplan::learn::mlp::MlpParams;
use agvplan::learn::{Fit, Samples};
use agvplan::sim::dataset::{simulate, split_by_mission, DatasetParams};
use agvplan::sim::FailureModel;
use agvplan::terrain::waypoints::WaypointParams;
use agvplan::terrain::{build, TerrainSource};

#[test]
fn tiny_benchmark_shards_merge_to_the_single_run() {
    let params = WaypointParams {
        waypoints: 120,
        seed: 4,
        ..WaypointParams::default()
    };
    let graph = build(&TerrainSource::Procedural { size: 80 }, &params)
        .unwrap()
        .1
        .graph;
    let rows = simulate(
        &graph,
        &FailureModel::default(),
        &DatasetParams {
            missions: 300,
            ..DatasetParams::default()
        },
    )
    .unwrap();
    let [tr, va, _] = split_by_mission(&rows, [0.7, 0.15], 1);
    let (train, valid) = (
        Samples::from_rows(&rows, &tr, FeatureSet::Paper).unwrap(),
        Samples::from_rows(&rows, &va, FeatureSet::Paper).unwrap(),
    );
    let mlp = MlpParams {
        max_epochs: 10,
        ..MlpParams::default()
    };
    let (nn, _) = mlp
        .check()
        .unwrap()
        .fit(&train, &valid, &mut |_, _, _| {})
        .unwrap();
    let (lr, _) = LogisticParams::default()
        .check()
        .unwrap()
        .fit(&train, &valid, &mut |_, _, _| {})
        .unwrap();
    let learner = |name: &str, model| Learner {
        name: name.into(),
        model,
        features: FeatureSet::Paper,
    };
    let learners = Learners {
        list: vec![learner("NN", &nn), learner("LR", &lr)],
        teacher: agvplan::sim::FailureModel::default(),
    };
    let methods = methods(&learners);
    let bench = generate(&graph, "procedural", 2, 5);
    assert_eq!(bench.instances.len(), 8);

    let dir = tempfile::tempdir().unwrap();
    let (single, _) = run(&graph, &bench, &learners, Shard::ALL, &|| {}).unwrap();
    assert_eq!(single.len(), 8 * methods.len());
    assert!(single.iter().all(|r| r.status == "optimal"));
    let single_path = dir.path().join("single.csv");
    write_rows(&single_path, &single).unwrap();
    // Same seeds, same runs.
    let (again, _) = run(&graph, &bench, &learners, Shard::ALL, &|| {}).unwrap();
    assert_eq!(again, single);

    let mut parts = Vec::new();
    for i in 1..=3 {
        let (rows, _) = run(
            &graph,
            &bench,
            &learners,
            Shard::parse(&format!("{i}/3")).unwrap(),
            &|| {},
        )
        .unwrap();
        let p = dir.path().join(format!("shard{i}.csv"));
        write_rows(&p, &rows).unwrap();
        parts.push(read_rows(&p).unwrap());
    }
    let merged = merge(parts.clone()).unwrap();
    let merged_path = dir.path().join("merged.csv");
    write_rows(&merged_path, &merged).unwrap();
    assert_eq!(
        std::fs::read(&merged_path).unwrap(),
        std::fs::read(&single_path).unwrap()
    );
    // The trade-off curves merge the same way.
    let single_curves = tradeoff::run(&graph, &bench, &learners, Shard::ALL).unwrap();
    assert_eq!(
        single_curves.len(),
        8 * 3 * tradeoff::BUDGETS.len(),
        "NN, LR and the oracle"
    );
    let curve_parts = (1..=3)
        .map(|i| {
            tradeoff::run(
                &graph,
                &bench,
                &learners,
                Shard::parse(&format!("{i}/3")).unwrap(),
            )
            .unwrap()
        })
        .collect();
    assert_eq!(tradeoff::merge(curve_parts), single_curves);
    // More budget never costs the oracle interventions (expected counts, exact fronts).
    for w in single_curves.windows(2) {
        if w[0].learner == "Oracle" && w[1].learner == "Oracle" && w[0].instance == w[1].instance {
            assert!(w[1].interventions_expected <= w[0].interventions_expected + 1e-9);
            assert!(w[1].distance >= w[0].distance - 1e-9);
        }
    }
    let (md, _) = tradeoff::tables(
        &single_curves,
        &agvplan::experiments::bootstrap::Bootstrap::default(),
    );
    assert!(md.contains("| Oracle | +50 % |"), "{md}");
    // A shard given twice is refused.
    let mut twice = parts.clone();
    twice.push(parts[0].clone());
    assert!(merge(twice)
        .unwrap_err()
        .to_string()
        .contains("two shard files"));

    let (_, t1) = table1(&merged, &Default::default());
    assert!(t1.starts_with("weather,method,instances,distance_mean,distance_median,distance_std,interventions_mean,interventions_median,interventions_std"));
    assert_eq!(t1.lines().count(), 1 + 5 * methods.len());
    let (t2, _) = table2(&merged);
    assert!(t2.contains("| all | NN + PCMCO | 8 |"));
    let probes = agvplan::experiments::tables::probes_md(&merged, &Default::default());
    assert!(
        probes.contains("| all | NN + PCMCO (greedy probe) | 8 |"),
        "{probes}"
    );
    assert!(
        Shard::parse("0/3").is_err() && Shard::parse("4/3").is_err() && Shard::parse("x").is_err()
    );
}

fn repo(path: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

#[test]
fn worlds_run_one_task_a_world_merge_to_the_single_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let agvplan = || {
        let mut c = assert_cmd::Command::cargo_bin("agvplan").unwrap();
        c.current_dir(repo("."));
        c
    };
    let one = dir.path().join("one");
    let two = dir.path().join("two");
    agvplan()
        .args([
            "experiment",
            "--worlds",
            "2",
            "--worlds-per-group",
            "1",
            "--out-dir",
        ])
        .arg(&one)
        .assert()
        .success();
    // The worlds in the other order, as an array job may finish them.
    for k in ["2", "1"] {
        agvplan()
            .args(["experiment", "--worlds", "2", "--world", k])
            .args(["--worlds-per-group", "1", "--out-dir"])
            .arg(&two)
            .assert()
            .success();
    }
    let world = |k: usize| two.join(format!("worlds/tradeoff-world-{k}-of-2.csv"));
    agvplan()
        .args(["merge", "--worlds"])
        .arg(world(2))
        .arg(world(1))
        .arg("--out-dir")
        .arg(&two)
        .assert()
        .success();
    let read = |d: &std::path::Path| std::fs::read(d.join("worlds.md")).unwrap();
    assert_eq!(read(&one), read(&two));
    // A world missing, or one outside the count, is refused by name.
    agvplan()
        .args(["merge", "--worlds"])
        .arg(world(2))
        .arg("--out-dir")
        .arg(dir.path().join("three"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("names no file of world 1 of 2"));
    agvplan()
        .args(["experiment", "--worlds", "2", "--world", "3", "--out-dir"])
        .arg(dir.path().join("four"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--world must be 1..=2, got 3"));
}

#[test]
fn the_ceiling_error_measures_every_neighbour_count_and_resample_the_same_way_twice() {
    use agvplan::experiments::ceiling_error::{
        ceiling_error_md, run_ceiling_error, CeilingErrorSettings,
    };
    let doc = agvplan::io::read_graph_document(&repo("instances/jacksboro.json"), None).unwrap();
    let loose = agvplan::experiments::world::loose_ground_of(&doc).unwrap();
    let bench = generate(&doc.graph, "jacksboro", 2, 1);
    let settings = CeilingErrorSettings {
        resamples: 3,
        seed: 0,
    };
    let rows = run_ceiling_error(&doc.graph, &bench, loose, &settings).unwrap();
    let mut names: Vec<&str> = Vec::new();
    for r in &rows {
        if !names.contains(&r.learner.as_str()) {
            names.push(&r.learner);
        }
    }
    assert_eq!(
        names,
        [
            "Ceiling k16",
            "Ceiling k64",
            "Ceiling k256",
            "Ceiling r1",
            "Ceiling r2",
            "Ceiling r3",
            "Oracle"
        ]
    );
    let md = ceiling_error_md(&rows, &settings);
    for class in ["| fine |", "| moderate |", "| difficult |"] {
        assert!(md.contains(class), "{md}");
    }
    let again = run_ceiling_error(&doc.graph, &bench, loose, &settings).unwrap();
    assert_eq!(ceiling_error_md(&again, &settings), md);
    let too_many = CeilingErrorSettings {
        resamples: 201,
        seed: 0,
    };
    let err = run_ceiling_error(&doc.graph, &bench, loose, &too_many).unwrap_err();
    assert!(err.to_string().contains("at most 200"), "{err}");
    let population = [doc.graph.clone()];
    let teacher = FailureModel::default();
    use agvplan::experiments::ceilings::PaperCeiling;
    for k in [0, 1_000_000] {
        let err = PaperCeiling::with_neighbours(teacher, loose, &population, k).unwrap_err();
        assert!(err.to_string().contains("neighbours"), "{err}");
    }
}
