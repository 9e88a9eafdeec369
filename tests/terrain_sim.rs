//! Terrain, teacher and datasets.

mod common;

use agvplan::sim::dataset::{parse_csv, simulate, split_by_mission, write_csv, DatasetParams};
use agvplan::sim::{EdgeConditions, FailureModel, Teacher, Weather};
use agvplan::terrain::dem::Terrain;
use agvplan::terrain::waypoints::WaypointParams;
use agvplan::terrain::{build, default_dem_path, TerrainSource};
use common::at_least_500_cases;
use proptest::prelude::*;

#[test]
fn dem_reads_with_shape_extent_and_known_cell() {
    let t = Terrain::from_npz(&default_dem_path()).unwrap();
    assert_eq!((t.rows(), t.cols()), (344, 403));
    assert_eq!(t.elevation[[0, 0]], 483.0); // first cell of the file
                                            // 3 arc-seconds at 36.59 N: about 74.5 m east-west, 92.5 m north-south.
    assert!((t.cell_x - 74.5).abs() < 0.5, "{}", t.cell_x);
    assert!((t.cell_y - 92.5).abs() < 0.5, "{}", t.cell_y);
    // The north-west corner is row 0, column 0.
    let (_, h) = t.extent();
    assert_eq!(t.elevation_at(0.0, h), 483.0);
    let lo = t.elevation.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = t
        .elevation
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((lo, hi), (236.0, 1076.0));
}

fn small_graph(seed: u64) -> agvplan::graph::Graph {
    let params = WaypointParams {
        waypoints: 120,
        seed,
        ..WaypointParams::default()
    };
    build(&TerrainSource::Procedural { size: 80 }, &params)
        .unwrap()
        .1
        .graph
}

#[test]
fn waypoint_graph_is_connected_with_finite_attributes() {
    let g = small_graph(3);
    assert!(g.node_count() > 60);
    let seen = g.reachable_from(g.node_ids().next().unwrap());
    assert!(seen.iter().all(|&s| s), "connected");
    for e in g.edge_ids() {
        let c = EdgeConditions::of(g.edge(e)).unwrap();
        for v in [
            c.distance,
            c.max_slope,
            c.wetness,
            c.vegetation,
            c.exposure,
            c.roughness,
        ] {
            assert!(v.is_finite());
        }
        assert!(c.max_slope <= 25.0);
        let (u, v) = g.endpoints(e);
        let (a, b) = (g.node(u).coords.unwrap(), g.node(v).coords.unwrap());
        assert!(
            c.distance >= (a[0] - b[0]).hypot(a[1] - b[1]) - 1e-6,
            "3-D length >= plan length"
        );
    }
}

#[test]
fn simulation_is_deterministic_byte_for_byte() {
    let g = small_graph(5);
    let params = DatasetParams {
        missions: 200,
        seed: 9,
        ..DatasetParams::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    write_csv(
        &a,
        &simulate(&g, &FailureModel::default(), &params).unwrap(),
    )
    .unwrap();
    write_csv(
        &b,
        &simulate(&g, &FailureModel::default(), &params).unwrap(),
    )
    .unwrap();
    let (ta, tb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_eq!(ta, tb);
    let other = DatasetParams { seed: 10, ..params };
    write_csv(&b, &simulate(&g, &FailureModel::default(), &other).unwrap()).unwrap();
    assert_ne!(ta, std::fs::read(&b).unwrap());
    // CSV round trip.
    let rows = agvplan::sim::dataset::read_csv(&a).unwrap();
    assert_eq!(
        rows,
        simulate(&g, &FailureModel::default(), &params).unwrap()
    );
    // Splits by mission: disjoint, covering.
    let splits = split_by_mission(&rows, [0.7, 0.15], 1);
    assert_eq!(splits.iter().map(Vec::len).sum::<usize>(), rows.len());
    let missions = |s: &Vec<usize>| {
        s.iter()
            .map(|&i| rows[i].mission)
            .collect::<std::collections::BTreeSet<_>>()
    };
    assert!(missions(&splits[0]).is_disjoint(&missions(&splits[1])));
    assert!(missions(&splits[0]).is_disjoint(&missions(&splits[2])));
    assert!(missions(&splits[1]).is_disjoint(&missions(&splits[2])));
}

#[test]
fn bad_dataset_rows_are_reported_with_line_numbers() {
    let header = "rain,fog,wind,max_slope,distance,label,mission,edge,weather_class\n";
    let text = format!(
        "{header}1,2,3,4.5,100,1,0,0,fine\n11,2,3,4.5,100,1,0,0,fine\n1,x,3,4.5,100,1,0,0,fine\n1,2,3,4.5,100,2,0,0,fine\n1,2,3,4.5,100\n"
    );
    let err = parse_csv(&text, None).unwrap_err().to_string();
    for needle in [
        "line 3: rain 11 is outside 0..10",
        "line 4: fog 'x'",
        "line 5: label '2'",
        "line 6",
    ] {
        assert!(err.contains(needle), "{needle} in {err}");
    }
    let missing = parse_csv("rain,fog\n1,2\n", None).unwrap_err().to_string();
    assert!(missing.contains("missing column 'wind'"), "{missing}");
}

proptest! {
    #![proptest_config(at_least_500_cases())]
    #[test]
    fn failure_probability_is_monotone_in_weather(
        distance in 10.0f64..2000.0, max_slope in 0.0f64..25.0, wetness in 0.0f64..1.0,
        vegetation in 0.0f64..1.0, exposure in 0.0f64..1.0, roughness in 0.0f64..15.0,
        loose in 0.0f64..1.0, stream in 0.0f64..50.0,
        r in 0i64..10, f in 0i64..10, w in 0i64..10, which in 0usize..3,
    ) {
        let c = EdgeConditions { distance, max_slope, wetness, vegetation, exposure, roughness, loose, stream };
        let m = FailureModel::default();
        let base = Weather::new(r, f, w).unwrap();
        let more = match which {
            0 => Weather::new(r + 1, f, w),
            1 => Weather::new(r, f + 1, w),
            _ => Weather::new(r, f, w + 1),
        }.unwrap();
        let (p0, p1) = (m.failure_probability(&c, base), m.failure_probability(&c, more));
        prop_assert!((0.0..=1.0).contains(&p0));
        prop_assert!(p1 >= p0, "{p1} < {p0}");
    }
}
