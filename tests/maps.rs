//! Real maps in and out: GeoTIFF and ESRI ASCII DEMs, OpenStreetMap extracts, GeoJSON output,
//! Nav2 route graphs, and the HTML report, end to end through the command line.

use agvplan::geo::Georeference;
use agvplan::io::json::GraphDocument;
use agvplan::terrain::Terrain;
use assert_cmd::Command;
use predicates::prelude::*;
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn agvplan() -> Command {
    let mut c = Command::cargo_bin("agvplan").unwrap();
    c.current_dir(repo(""));
    c
}

fn read_doc(p: &Path) -> GraphDocument {
    agvplan::io::read_graph_document(p, None).unwrap()
}

fn json_file(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The nodes and edges of a graph file, without the metadata (which names the DEM file).
fn body(p: &Path) -> String {
    let text = std::fs::read_to_string(p).unwrap();
    text.split_once("\"nodes\"").unwrap().1.to_string()
}

#[test]
fn geotiff_gives_the_same_graph_as_the_npz() {
    let dir = tempfile::tempdir().unwrap();
    let (npz, tif) = (dir.path().join("npz.json"), dir.path().join("tif.json"));
    agvplan()
        .args(["terrain", "--out"])
        .arg(&npz)
        .assert()
        .success();
    agvplan()
        .args([
            "terrain",
            "--dem",
            "instances/dem/jacksboro_fault_dem.tif",
            "--window",
            "120,140,100,120",
            "--out",
        ])
        .arg(&tif)
        .assert()
        .success();
    assert_eq!(
        body(&npz),
        body(&tif),
        "same waypoints and edges, to the last bit"
    );
    assert_eq!(
        body(&npz),
        body(&repo("instances/jacksboro.json")),
        "and the shipped graph's"
    );
    let (a, b) = (
        Terrain::from_file(&repo("instances/dem/jacksboro_fault_dem.npz")).unwrap(),
        Terrain::from_file(&repo("instances/dem/jacksboro_fault_dem.tif")).unwrap(),
    );
    assert_eq!(a.elevation, b.elevation);
    assert_eq!((a.cell_x, a.cell_y), (b.cell_x, b.cell_y));
    assert_eq!(a.georeference, b.georeference);
}

#[test]
fn geotiff_variants_tiles_float32_nodata_utm_and_transformation() {
    // Tiled, deflate, float32, UTM 16N, with nodata cells (written by GDAL).
    let t = Terrain::from_file(&repo("tests/fixtures/dem/utm16_tiled_f32.tif")).unwrap();
    assert_eq!(
        (t.rows(), t.cols(), t.cell_x, t.cell_y),
        (112, 112, 80.0, 80.0)
    );
    let missing = t
        .missing
        .as_ref()
        .expect("nodata cells")
        .iter()
        .filter(|&&m| m)
        .count();
    assert!(
        missing >= 7 * 20,
        "the hole and the border are missing: {missing}"
    );
    let g = t.georeference.unwrap();
    assert_eq!(g.crs.epsg(), 32616);
    let (lon, lat) = g.to_lon_lat(0.0, 0.0);
    assert!(
        (-84.4..-84.0).contains(&lon) && (36.4..36.8).contains(&lat),
        "{lon} {lat}"
    );
    // No waypoint on or next to a nodata cell.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("utm.json");
    agvplan()
        .args([
            "terrain",
            "--dem",
            "tests/fixtures/dem/utm16_tiled_f32.tif",
            "--waypoints",
            "120",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let doc = read_doc(&out);
    assert!(doc.graph.node_count() > 50);
    for v in doc.graph.node_ids() {
        let c = doc.graph.node(v).coords.unwrap();
        assert!(
            !t.is_missing_near(c[0], c[1]),
            "waypoint {} on nodata",
            doc.graph.label(v)
        );
    }
    assert!(doc.metadata["edges_dropped_nodata"].as_u64().unwrap() > 0);
    // int32 placed by a ModelTransformation (pixel-is-point): the same cells as the npz.
    let i = Terrain::from_file(&repo("tests/fixtures/dem/int32_transform.tif")).unwrap();
    let npz = Terrain::from_file(&repo("instances/dem/jacksboro_fault_dem.npz")).unwrap();
    assert_eq!(i.elevation, npz.window(150, 180, 40, 50).unwrap().elevation);
    let (lon_i, lat_i) = i.georeference.unwrap().to_lon_lat(0.0, 0.0);
    let (lon_n, lat_n) = npz
        .window(150, 180, 40, 50)
        .unwrap()
        .georeference
        .unwrap()
        .to_lon_lat(0.0, 0.0);
    assert!((lon_i - lon_n).abs() < 1e-9 && (lat_i - lat_n).abs() < 1e-9);
}

#[test]
fn ascii_grids_with_and_without_a_prj() {
    let t = Terrain::from_file(&repo("tests/fixtures/dem/small.asc")).unwrap();
    assert_eq!(
        t.georeference.unwrap().crs.epsg(),
        32616,
        "the .prj (ESRI WKT) is read"
    );
    assert!(t.missing.is_some());
    let local = Terrain::from_file(&repo("tests/fixtures/dem/local.asc")).unwrap();
    assert!(local.georeference.is_none());
    assert_eq!((local.rows(), local.cols(), local.cell_x), (20, 30, 25.0));
    let dir = tempfile::tempdir().unwrap();
    agvplan()
        .args([
            "terrain",
            "--dem",
            "tests/fixtures/dem/local.asc",
            "--waypoints",
            "20",
            "--out",
        ])
        .arg(dir.path().join("g.json"))
        .arg("--geojson")
        .arg(dir.path().join("g.geojson"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no geographic reference"));
}

#[test]
fn dem_errors_name_the_file_and_the_problem() {
    agvplan()
        .args([
            "terrain",
            "--dem",
            "tests/fixtures/dem/etrs_tm35fin.tif",
            "--out",
            "-",
        ])
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("etrs_tm35fin.tif")
                .and(predicate::str::contains("EPSG:3067 is not supported")),
        );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.tif");
    std::fs::write(&bad, b"II*\0garbage").unwrap();
    agvplan()
        .args(["terrain", "--dem"])
        .arg(&bad)
        .args(["--out", "-"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("broken.tif"));
    let asc = dir.path().join("short.asc");
    std::fs::write(
        &asc,
        "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2 3\n4 5\n",
    )
    .unwrap();
    agvplan()
        .args(["terrain", "--dem"])
        .arg(&asc)
        .args(["--out", "-"])
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("short.asc:7:")
                .and(predicate::str::contains("5 values for a 3 x 3 grid")),
        );
    agvplan()
        .args(["terrain", "--dem", "README.md", "--out", "-"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot tell the DEM format"));
}

/// The ways of the chosen highway types, counted by a second, independent pass over the file.
fn count_ways(pbf: &Path, types: &[&str]) -> usize {
    let reader = osmpbf::ElementReader::from_path(pbf).unwrap();
    reader
        .par_map_reduce(
            |e| match e {
                osmpbf::Element::Way(w) => {
                    usize::from(w.tags().any(|(k, v)| k == "highway" && types.contains(&v)))
                }
                _ => 0,
            },
            || 0,
            |a, b| a + b,
        )
        .unwrap()
}

#[test]
fn osm_track_graph_of_the_shipped_helsinki_extract() {
    let pbf = repo("instances/osm/helsinki.osm.pbf");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hel.json");
    agvplan()
        .args(["osm", "--pbf"])
        .arg(&pbf)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "104 nodes, 111 edges from 422 ways",
        ));
    let doc = read_doc(&out);
    let m = &doc.metadata;
    assert_eq!(
        m["ways"],
        count_ways(&pbf, &["track", "path", "service", "unclassified"])
    );
    assert_eq!((doc.graph.node_count(), doc.graph.edge_count()), (104, 111));
    assert_eq!(m["nodes_dropped_other_components"], 423);
    assert_eq!(m["components"], 70);
    // Labels are OSM node ids; positions go back to the extract's coordinates.
    let georef = Georeference::from_metadata(m).unwrap().unwrap();
    let mut coords = std::collections::HashMap::new();
    osmpbf::ElementReader::from_path(&pbf)
        .unwrap()
        .for_each(|e| {
            if let osmpbf::Element::DenseNode(n) = e {
                coords.insert(n.id(), (n.lon(), n.lat()));
            }
        })
        .unwrap();
    for v in doc.graph.node_ids() {
        let id: i64 = doc.graph.label(v).parse().unwrap();
        let c = doc.graph.node(v).coords.unwrap();
        let (lon, lat) = georef.to_lon_lat(c[0], c[1]);
        let (lon0, lat0) = coords[&id];
        assert!((lon - lon0).abs() < 1e-9 && (lat - lat0).abs() < 1e-9);
    }
    // Lengths follow the shape: never shorter than the straight line between the ends.
    for e in doc.graph.edge_ids() {
        let (a, b) = doc.graph.endpoints(e);
        let (pa, pb) = (
            doc.graph.node(a).coords.unwrap(),
            doc.graph.node(b).coords.unwrap(),
        );
        let chord = (pa[0] - pb[0]).hypot(pa[1] - pb[1]);
        assert!(
            doc.graph.edge(e).distance >= 0.995 * chord,
            "edge {}",
            e.index()
        );
    }
    assert!(
        doc.graph
            .edge_ids()
            .any(|e| !doc.graph.edge(e).geometry.is_empty()),
        "shapes kept"
    );
    // Every highway: the street graph.
    agvplan()
        .args(["osm", "--pbf"])
        .arg(&pbf)
        .args(["--highways", "all", "--out"])
        .arg(dir.path().join("all.json"))
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "3779 nodes, 5141 edges from 2650 ways",
        ));
}

#[test]
fn osm_on_a_dem_plans_and_writes_geojson() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hel.json");
    agvplan()
        .args([
            "osm",
            "--pbf",
            "instances/osm/helsinki.osm.pbf",
            "--dem",
            "tests/fixtures/dem/helsinki_synthetic.tif",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let doc = read_doc(&out);
    assert!(doc
        .graph
        .edge_ids()
        .any(|e| doc.graph.edge(e).max_slope.unwrap() > 0.5));
    assert!(doc
        .graph
        .node_ids()
        .all(|v| doc.graph.node(v).coords.unwrap()[2] > 4.0));
    // The teacher reads the OSM graph: oracle preferences and a planned walk as GeoJSON.
    let labels: Vec<String> = doc
        .graph
        .node_ids()
        .map(|v| doc.graph.label(v).to_string())
        .collect();
    let geojson = dir.path().join("walk.geojson");
    agvplan()
        .args(["solve", "--graph"])
        .arg(&out)
        .args([
            "--start",
            &labels[0],
            "--end",
            &labels[50],
            "--mandatory",
            &format!("{},{}", labels[20], labels[80]),
        ])
        .args([
            "--oracle",
            "--weather",
            "7,2,3",
            "--objective",
            "lex",
            "--eps",
            "0.2",
            "--geojson",
        ])
        .arg(&geojson)
        .assert()
        .success();
    let g = json_file(&geojson);
    let walk = &g["features"][0];
    assert_eq!(walk["geometry"]["type"], "LineString");
    let first = &walk["geometry"]["coordinates"][0];
    assert!(
        (24.93..24.96).contains(&first[0].as_f64().unwrap())
            && (60.16..60.18).contains(&first[1].as_f64().unwrap())
    );
    assert!(walk["properties"]["steps"]
        .as_array()
        .unwrap()
        .iter()
        .all(|s| s["risk"].as_f64().is_some()));
    // A DEM that does not cover the extract: the node is named.
    agvplan()
        .args([
            "osm",
            "--pbf",
            "instances/osm/helsinki.osm.pbf",
            "--dem",
            "instances/dem/jacksboro_fault_dem.tif",
            "--out",
            "-",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "the DEM has no elevation at OSM node",
        ));
}

#[test]
fn geojson_of_plans_fronts_replans_and_graphs() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let mission = [
        "--graph",
        "instances/jacksboro.json",
        "--start",
        "w0",
        "--end",
        "w12",
        "--mandatory",
        "w3,w7,w30",
    ];
    let out = agvplan()
        .arg("solve")
        .args(mission)
        .args([
            "--oracle",
            "--weather",
            "7,3,5",
            "--objective",
            "lex",
            "--eps",
            "0.1",
            "--json",
            "--geojson",
        ])
        .arg(p("plan.geojson"))
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let report: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let g = json_file(&p("plan.geojson"));
    assert_eq!(g["type"], "FeatureCollection");
    let walk = &g["features"][0];
    assert_eq!(walk["properties"]["distance"], report["distance"]);
    assert_eq!(walk["properties"]["labels"], report["walk"]);
    let roles: Vec<&str> = g["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["properties"]["role"].as_str().unwrap())
        .collect();
    assert_eq!(
        &roles[1..6],
        ["start", "end", "mandatory", "mandatory", "mandatory"]
    );
    assert_eq!(roles.iter().filter(|r| **r == "edge").count(), 1772);
    // Inside the DEM's bounds (RFC 7946: longitude first).
    for c in walk["geometry"]["coordinates"].as_array().unwrap() {
        let (lon, lat) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
        assert!((-84.41375..-84.0779).contains(&lon) && (36.44625..36.7330).contains(&lat));
    }
    // The front: one feature per point, marks on them.
    agvplan()
        .arg("pareto")
        .args(mission)
        .args(["--oracle", "--weather", "7,3,5", "--out"])
        .arg(p("front.json"))
        .arg("--geojson")
        .arg(p("front.geojson"))
        .assert()
        .success();
    let front = json_file(&p("front.json"));
    let fg = json_file(&p("front.geojson"));
    let points: Vec<&serde_json::Value> = fg["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["role"] == "front-point")
        .collect();
    assert_eq!(points.len(), front["points"].as_array().unwrap().len());
    assert!(points.iter().any(|f| f["properties"]["marks"]
        .as_array()
        .unwrap()
        .iter()
        .any(|m| m == "lex")));
    // Replan and terrain.
    agvplan()
        .args([
            "replan",
            "--graph",
            "instances/jacksboro.json",
            "--current",
            "w3",
            "--end",
            "w12",
            "--mandatory",
            "w3,w7,w30",
            "--visited",
            "w3",
            "--block",
            "w7:w52",
            "--geojson",
        ])
        .arg(p("replan.geojson"))
        .assert()
        .success();
    assert_eq!(
        json_file(&p("replan.geojson"))["features"][1]["properties"]["label"],
        "w3"
    );
    agvplan()
        .args(["terrain", "--waypoints", "40", "--out"])
        .arg(p("t.json"))
        .arg("--geojson")
        .arg(p("t.geojson"))
        .assert()
        .success();
    assert!(
        json_file(&p("t.geojson"))["features"]
            .as_array()
            .unwrap()
            .len()
            > 40
    );
    // A graph without a geographic reference.
    agvplan()
        .args([
            "solve",
            "--graph",
            "instances/tsplib/gr17.tsp",
            "--start",
            "1",
            "--end",
            "1",
            "--mandatory",
            "all",
            "--geojson",
        ])
        .arg(p("tsp.geojson"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no geographic reference"));
    assert!(!p("tsp.geojson").exists());
}

#[test]
fn nav2_route_graphs_in_and_out() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let depot = repo("tests/fixtures/nav2/depot.geojson");
    let doc = read_doc(&depot);
    assert_eq!((doc.graph.node_count(), doc.graph.edge_count()), (6, 7));
    // The bent aisle 11-14 follows its geometry: 2 x hypot(5, 7.5).
    let (a, b) = (doc.graph.find("11").unwrap(), doc.graph.find("14").unwrap());
    let e = doc.graph.find_edge(a, b).unwrap();
    assert!((doc.graph.edge(e).distance - 2.0 * 5f64.hypot(7.5)).abs() < 1e-9);
    assert_eq!(doc.graph.edge(e).attributes["nav2_cost_forward"], 3.0);
    agvplan()
        .args(["solve", "--graph"])
        .arg(&depot)
        .args([
            "--start",
            "10",
            "--end",
            "15",
            "--mandatory",
            "13",
            "--nav2-route",
        ])
        .arg(p("route.json"))
        .arg("--nav2-graph")
        .arg(p("out.geojson"))
        .assert()
        .success();
    let route = json_file(&p("route.json"));
    assert_eq!(route["nodes"], serde_json::json!([10, 13, 14, 15]));
    // The edge ids are the file's own, each going the way the walk goes.
    let file = json_file(&depot);
    for (k, id) in route["edges"].as_array().unwrap().iter().enumerate() {
        let f = file["features"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["properties"]["id"] == *id)
            .unwrap();
        assert_eq!(f["properties"]["startid"], route["nodes"][k]);
        assert_eq!(f["properties"]["endid"], route["nodes"][k + 1]);
    }
    // Written back: the same graph, the same ids.
    let back = read_doc(&p("out.geojson"));
    assert_eq!(back.graph.node_count(), 6);
    for e in doc.graph.edge_ids() {
        let (u, v) = doc.graph.endpoints(e);
        let f = back
            .graph
            .find_edge(
                back.graph.find(doc.graph.label(u)).unwrap(),
                back.graph.find(doc.graph.label(v)).unwrap(),
            )
            .unwrap();
        assert_eq!(back.graph.edge(f).distance, doc.graph.edge(e).distance);
        let (x, y) = (
            &back.graph.edge(f).attributes,
            &doc.graph.edge(e).attributes,
        );
        let ids = |a: &std::collections::BTreeMap<String, f64>| {
            let mut v = vec![a["nav2_id_forward"], a["nav2_id_backward"]];
            v.sort_by(f64::total_cmp);
            v
        };
        assert_eq!(ids(x), ids(y));
    }
    // A one-way edge is refused, by name.
    agvplan()
        .args([
            "solve",
            "--graph",
            "tests/fixtures/nav2/depot-oneway.geojson",
            "--start",
            "10",
            "--end",
            "15",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("edge 110 (13 -> 14) is one-way"));
    // A terrain graph as a Nav2 file: ids made up, the route consistent with them.
    agvplan()
        .args([
            "solve",
            "--graph",
            "instances/jacksboro.json",
            "--start",
            "w0",
            "--end",
            "w12",
            "--mandatory",
            "w3",
            "--nav2-route",
        ])
        .arg(p("r2.json"))
        .arg("--nav2-graph")
        .arg(p("g2.geojson"))
        .assert()
        .success();
    let g2 = read_doc(&p("g2.geojson"));
    assert_eq!(g2.graph.edge_count(), 1772);
    let r2 = json_file(&p("r2.json"));
    assert_eq!(r2["nodes"][0], 0, "w0 is node id 0");
}

#[test]
fn report_is_self_contained_and_refuses_graphs_without_a_dem() {
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("m.html");
    agvplan()
        .args([
            "report",
            "--graph",
            "instances/jacksboro.json",
            "--start",
            "w0",
            "--end",
            "w12",
            "--mandatory",
            "w3,w7",
        ])
        .args([
            "--model",
            "results/model-mlp.json",
            "--weather",
            "5,5,5",
            "--eps",
            "0.1",
            "--out",
        ])
        .arg(&html)
        .assert()
        .success();
    let text = std::fs::read_to_string(&html).unwrap();
    for needle in [
        "id=\"report-data\"",
        "id=\"walk\"",
        "id=\"chart\"",
        "<svg",
        "Elevation (m)",
    ] {
        assert!(text.contains(needle), "{needle}");
    }
    for remote in ["http://", "https://", "src=\"//"] {
        let outside: Vec<&str> = text.matches(remote).collect();
        // The only URLs allowed are XML namespaces.
        assert!(
            text.match_indices(remote)
                .all(|(i, _)| text[i..].starts_with("http://www.w3.org/")),
            "{remote} {}",
            outside.len()
        );
    }
    agvplan()
        .args([
            "report",
            "--graph",
            "instances/tsplib/gr17.tsp",
            "--start",
            "1",
            "--end",
            "2",
            "--out",
        ])
        .arg(dir.path().join("x.html"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--dem"));
}
