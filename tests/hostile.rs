//! Hostile input (issue 29; every reader: TSPLIB, edge lists, JSON, Nav2 GeoJSON, ASCII grids,
//! `.npz`, GeoTIFF, OpenStreetMap; ONNX tensors in `tests/onnx.rs`): a file whose header
//! promises more than its body holds or than `--memory-limit` allows, or that nests without
//! end, ends with exit code 2 and a message naming the file (and line), in a child process
//! under a 512 MB address-space limit (so an allocation from the header alone would fail the
//! test instead of the machine) and a 20 s guard.

#![cfg(unix)]

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const ADDRESS_SPACE: u64 = 512 << 20;

/// Runs agvplan with `args` under the limits; its exit code and standard error. A refusal
/// (exit code 2) must take under a second and 100 MB resident.
// The child is reaped by wait4, which also gives its peak memory.
#[allow(clippy::zombie_processes)]
fn run_limited(args: &[&str], dir: &std::path::Path) -> (Option<i32>, String) {
    let mut cmd = Command::new(assert_cmd::cargo::cargo_bin("agvplan"));
    cmd.args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; the closure touches nothing else.
    unsafe {
        cmd.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: ADDRESS_SPACE,
                rlim_max: ADDRESS_SPACE,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().expect("spawn agvplan");
    let started = Instant::now();
    let pid = child.id() as libc::pid_t;
    let (mut status, mut usage) = (0, unsafe { std::mem::zeroed::<libc::rusage>() });
    loop {
        // SAFETY: pid is our child, not yet reaped; status and usage are valid pointers.
        let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        assert!(r >= 0, "wait4 failed");
        if r == pid {
            break;
        }
        if started.elapsed() > Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("agvplan {args:?} ran for 20 s");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let seconds = started.elapsed().as_secs_f64();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    // What the issue asks of a refusal: well under a second and a few MB (the binary itself
    // is about 15 MB resident).
    if code == Some(2) {
        let peak = usage.ru_maxrss as u64 * 1024;
        assert!(
            peak < 100 << 20,
            "agvplan {args:?}: {peak} bytes resident to refuse"
        );
        assert!(seconds < 1.0, "agvplan {args:?}: {seconds:.2} s to refuse");
    }
    (code, err)
}

#[test]
fn tsplib_headers_that_promise_more_than_the_body_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "euc-200000.tsp",
            "NAME: bomb\nTYPE: TSP\nDIMENSION: 200000\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 3 4\nEOF\n",
            "euc-200000.tsp:3",
        ),
        (
            "euc-20000.tsp",
            "NAME: bomb\nTYPE: TSP\nDIMENSION: 20000\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 3 4\nEOF\n",
            "euc-20000.tsp:3",
        ),
        (
            "full-3e9.tsp",
            "NAME: bomb\nTYPE: TSP\nDIMENSION: 3000000000\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 1\n1 0\nEOF\n",
            "full-3e9.tsp:3",
        ),
        (
            "upper-row-1e6.tsp",
            "NAME: bomb\nTYPE: TSP\nDIMENSION: 1000000\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n5\nEOF\n",
            "upper-row-1e6.tsp:3",
        ),
        (
            "no-coords.tsp",
            "NAME: bomb\nTYPE: TSP\nDIMENSION: 50000\nEDGE_WEIGHT_TYPE: EUC_2D\nEOF\n",
            "no-coords.tsp",
        ),
    ];
    for (name, body, names) in cases {
        let args = ["solve", "--graph", name, "--start", "1", "--end", "1"];
        let err = refuses(dir.path(), name, body.as_bytes(), &args, names);
        assert!(!err.contains("memory allocation"), "{name}: {err}");
    }
}

#[test]
fn the_limit_lets_a_real_instance_through() {
    // The cap is not the reason the cases above fail: a small honest file solves under it.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("square.tsp"),
        "NAME: square\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 0 10\n3 10 10\n4 10 0\nEOF\n",
    )
    .unwrap();
    let (code, err) = run_limited(
        &[
            "solve",
            "--graph",
            "square.tsp",
            "--start",
            "1",
            "--end",
            "1",
            "--mandatory",
            "2,3,4",
            "--no-lp-bound",
        ],
        dir.path(),
    );
    assert_eq!(code, Some(0), "{err}");
}

/// Runs `agvplan terrain --dem NAME` on `bytes` under the limits and checks that it ends with
/// exit code 2 and a message naming the file.
fn refuses_dem(dir: &std::path::Path, name: &str, bytes: &[u8]) -> String {
    let args = [
        "terrain", "--dem", name, "--window", "full", "--out", "out.json",
    ];
    let err = refuses(dir, name, bytes, &args, name);
    assert!(!err.contains("memory allocation"), "{name}: {err}");
    err
}

/// Writes `bytes` to `dir/name`, runs agvplan with `args` under the limits and checks that it
/// ends with exit code 2 and a message containing `says`; returns the message.
fn refuses(dir: &std::path::Path, name: &str, bytes: &[u8], args: &[&str], says: &str) -> String {
    std::fs::write(dir.join(name), bytes).unwrap();
    let (code, err) = run_limited(args, dir);
    assert_eq!(code, Some(2), "{name}: exit {code:?}, stderr {err}");
    assert!(
        err.contains(says),
        "{name}: the message does not say {says:?}: {err}"
    );
    err
}

/// A `.npz` archive whose `elevation.npy` header claims `shape` of int16 over a few bytes.
fn npz_bomb(shape: &str) -> Vec<u8> {
    use std::io::Write;
    let dict = format!("{{'descr': '<i2', 'fortran_order': False, 'shape': {shape}, }}");
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    npy.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    npy.extend_from_slice(dict.as_bytes());
    npy.extend_from_slice(&[0u8; 8]);
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("elevation.npy", options).unwrap();
    zip.write_all(&npy).unwrap();
    zip.finish().unwrap().into_inner()
}

#[test]
fn dem_headers_that_promise_more_than_the_body_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    // 10^8 cells promised (800 MB of values), three given.
    let err = refuses_dem(
        dir.path(),
        "huge.asc",
        b"ncols 10000\nnrows 10000\nxllcorner 0\nyllcorner 0\ncellsize 30\n1 2 3\n",
    );
    assert!(err.contains("huge.asc:"), "names the line: {err}");
    // 2 x 10^10 bytes promised by a 200-byte archive, and a shape past any size.
    let err = refuses_dem(dir.path(), "bomb.npz", &npz_bomb("(100000, 100000)"));
    assert!(err.contains("claims"), "{err}");
    refuses_dem(
        dir.path(),
        "overflow.npz",
        &npz_bomb("(9223372036854775807, 9223372036854775807)"),
    );
    // Not an archive at all, and bytes that are not UTF-8 where a grid's text should be.
    refuses_dem(dir.path(), "text.npz", b"ncols 3\n");
    refuses_dem(dir.path(), "binary.asc", &[0xff, 0xfe, 0x00, 0x9c, 0x80]);
}

#[test]
fn deeply_nested_and_non_utf8_graphs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, Vec<u8>); 3] = [
        ("deep.json", "[".repeat(200_000).into_bytes()),
        (
            "latin1.json",
            b"{\"nodes\": [{\"id\": \"caf\xe9\"}], \"edges\": []}".to_vec(),
        ),
        (
            "deep.geojson",
            format!("{{\"type\": {}", "[".repeat(200_000)).into_bytes(),
        ),
    ];
    for (name, bytes) in cases {
        let args = ["solve", "--graph", name, "--start", "a", "--end", "b"];
        refuses(dir.path(), name, &bytes, &args, name);
    }
}

/// A learner's name lands in Markdown tables, CSV files and plot legends: one that would break
/// a table or carry markup is refused before anything runs.
#[test]
fn learner_names_that_would_break_a_table_are_refused() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = tempfile::tempdir().unwrap();
    for name in [
        "a|b",
        "two\nlines",
        "<img src=x onerror=alert(1)>",
        "*bold*",
    ] {
        let output = Command::new(assert_cmd::cargo::cargo_bin("agvplan"))
            .current_dir(repo)
            .args(["experiment", "--quiet", "--out-dir"])
            .arg(out.path())
            .arg("--learner")
            .arg(format!("{name}=results/model-mlp.json"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{name:?}: {err}");
        assert!(
            err.contains("must start with a letter or digit"),
            "{name:?}: {err}"
        );
    }
    assert_eq!(
        std::fs::read_dir(out.path()).unwrap().count(),
        0,
        "nothing was written"
    );
}

/// A label with a newline, a comma, a quote and a tab is written to CSV quoted, and reads back
/// as the same label in the same column: it cannot add a row or a column.
#[test]
fn labels_with_newlines_and_separators_stay_one_csv_field() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let hostile = "w0\n1,2,3,\"4\"\tfive";
    let shipped = std::fs::read_to_string(repo.join("instances/jacksboro.json")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&shipped).unwrap();
    for n in doc["nodes"].as_array_mut().unwrap() {
        if n["label"].as_str() == Some("w0") {
            n["label"] = hostile.into();
        }
    }
    for e in doc["edges"].as_array_mut().unwrap() {
        for end in ["u", "v"] {
            if e[end].as_str() == Some("w0") {
                e[end] = hostile.into();
            }
        }
    }
    let graph = dir.path().join("graph.json");
    std::fs::write(&graph, doc.to_string()).unwrap();
    let csv_path = dir.path().join("edges.csv");
    let status = Command::new(assert_cmd::cargo::cargo_bin("agvplan"))
        .current_dir(repo)
        .args(["features", "--weather", "5,6,4", "--graph"])
        .arg(&graph)
        .arg("--out")
        .arg(&csv_path)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let mut reader = csv::Reader::from_path(&csv_path).unwrap();
    let width = reader.headers().unwrap().len();
    let mut seen = 0;
    for record in reader.records() {
        let record = record.unwrap();
        assert_eq!(record.len(), width);
        seen += (1..=2).filter(|&k| &record[k] == hostile).count();
    }
    assert!(seen > 0, "the label is in the file as itself");
}

/// A real little-endian GeoTIFF fixture with its ImageWidth and ImageLength (tags 256, 257,
/// in the first IFD) rewritten to `side`: every other tag, georeferencing included, is intact,
/// so a reader that trusts the header sizes its buffer from it.
fn tiff_bomb(side: u32) -> Vec<u8> {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut b = std::fs::read(repo.join("tests/fixtures/dem/etrs_tm35fin.tif")).unwrap();
    assert_eq!(&b[..4], b"II*\0");
    let ifd = u32::from_le_bytes(b[4..8].try_into().unwrap()) as usize;
    let count = u16::from_le_bytes(b[ifd..ifd + 2].try_into().unwrap()) as usize;
    let mut patched = 0;
    for k in 0..count {
        let e = ifd + 2 + 12 * k;
        let tag = u16::from_le_bytes(b[e..e + 2].try_into().unwrap());
        let kind = u16::from_le_bytes(b[e + 2..e + 4].try_into().unwrap());
        if tag == 256 || tag == 257 {
            if kind == 3 {
                b[e + 8..e + 10].copy_from_slice(&(side.min(65_535) as u16).to_le_bytes());
            } else {
                b[e + 8..e + 12].copy_from_slice(&side.to_le_bytes());
            }
            patched += 1;
        }
    }
    assert_eq!(patched, 2);
    b
}

/// A little-endian TIFF of one float32 band whose consistent header claims `side` x `side`
/// samples in one deflate strip of ten bytes (no georeferencing: the size check comes first).
fn single_strip_bomb(side: u32) -> Vec<u8> {
    let entries: [(u16, u16, u32); 10] = [
        (256, 4, side), // ImageWidth, LONG
        (257, 4, side), // ImageLength
        (258, 3, 32),   // BitsPerSample, SHORT
        (259, 3, 8),    // Compression: deflate
        (262, 3, 1),    // PhotometricInterpretation: black is zero
        (273, 4, 0),    // StripOffsets (set below)
        (277, 3, 1),    // SamplesPerPixel
        (278, 4, side), // RowsPerStrip
        (279, 4, 10),   // StripByteCounts
        (339, 3, 3),    // SampleFormat: IEEE float
    ];
    let data_at = 8 + 2 + entries.len() as u32 * 12 + 4;
    let mut out = b"II*\0".to_vec();
    out.extend_from_slice(&8u32.to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    for (tag, kind, value) in entries {
        out.extend_from_slice(&tag.to_le_bytes());
        out.extend_from_slice(&kind.to_le_bytes());
        out.extend_from_slice(&1u32.to_le_bytes());
        let value = if tag == 273 { data_at } else { value };
        if kind == 3 {
            out.extend_from_slice(&(value as u16).to_le_bytes());
            out.extend_from_slice(&[0, 0]);
        } else {
            out.extend_from_slice(&value.to_le_bytes());
        }
    }
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&[0x78, 0x9c, 0x03, 0, 0, 0, 0, 1, 0, 0]);
    out
}

#[test]
fn tiff_headers_claiming_more_than_the_file_holds_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // A georeferenced fixture claiming 20,000 x 20,000 samples: the tiff crate finds its strips
    // inconsistent with that.
    refuses_dem(dir.path(), "patched.tif", &tiff_bomb(20_000));
    // 1.6 GB of float32 claimed by a 150-byte file with a consistent single strip: agvplan's
    // inflation bound refuses it before the decoder allocates.
    let err = refuses_dem(dir.path(), "bomb.tif", &single_strip_bomb(20_000));
    assert!(err.contains("claims"), "{err}");
    // Found by the reader fuzzer under its memory cap: a 402-byte file whose GDAL_NODATA tag
    // (42113) claims 2.4 GB, which the tiff crate allocated before reading.
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(repo.join("tests/fixtures/hostile/tiff-tag-count.tif")).unwrap();
    let err = refuses_dem(dir.path(), "tag-count.tif", &bytes);
    assert!(err.contains("tag 42113 claims"), "{err}");
}

/// An OpenStreetMap extract whose first blob header claims a 2 GiB blob, with nothing after.
#[test]
fn an_osm_blob_header_claiming_gigabytes_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // BlobHeader { type: "OSMHeader", datasize: 2^31 - 1 }, length-prefixed.
    let mut header = vec![0x0a, 9];
    header.extend_from_slice(b"OSMHeader");
    header.extend_from_slice(&[0x18, 0xff, 0xff, 0xff, 0xff, 0x07]);
    let mut bytes = (header.len() as u32).to_be_bytes().to_vec();
    bytes.extend_from_slice(&header);
    std::fs::write(dir.path().join("bomb.osm.pbf"), bytes).unwrap();
    let (code, err) = run_limited(
        &["osm", "--pbf", "bomb.osm.pbf", "--out", "out.json"],
        dir.path(),
    );
    assert_eq!(code, Some(2), "exit {code:?}, stderr {err}");
    assert!(err.contains("bomb.osm.pbf"), "{err}");
}

/// Edge lists have no size header (memory follows the text); what they hold is checked: bytes
/// that are not UTF-8 and distances that are not finite non-negative numbers end with exit
/// code 2 naming the file (and line).
#[test]
fn edge_lists_with_bad_bytes_or_numbers_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[u8], &str); 4] = [
        ("latin1.tsv", b"caf\xe9 b 1.0\n", "latin1.tsv"),
        ("inf.tsv", b"a b 1e999\n", "inf.tsv:1"),
        ("negative.tsv", b"a b -5\n", "negative.tsv:1"),
        ("nan.tsv", b"a b NaN\n", "nan.tsv:1"),
    ];
    for (name, bytes, names) in cases {
        let args = ["solve", "--graph", name, "--start", "a", "--end", "b"];
        refuses(dir.path(), name, bytes, &args, names);
    }
}

/// Nav2 route graphs (GeoJSON) have no size header either; ids, references, numbers, bytes and
/// nesting are checked, each ending with exit code 2 and a message naming the file.
#[test]
fn nav2_graphs_with_bad_ids_references_numbers_or_bytes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let node = |id: &str, x: &str| {
        format!(
            r#"{{"type": "Feature", "properties": {{"id": {id}, "frame": "map"}}, "geometry": {{"type": "Point", "coordinates": [{x}, 0.0]}}}}"#
        )
    };
    let edge = |id: &str, from: &str, to: &str| {
        format!(
            r#"{{"type": "Feature", "properties": {{"id": {id}, "startid": {from}, "endid": {to}}}, "geometry": {{"type": "MultiLineString", "coordinates": []}}}}"#
        )
    };
    let graph = |features: &[String]| {
        format!(
            r#"{{"type": "FeatureCollection", "features": [{}]}}"#,
            features.join(", ")
        )
        .into_bytes()
    };
    let cases: [(&str, Vec<u8>, &str); 7] = [
        (
            "markup-id.geojson",
            graph(&[node(r#""<script>alert(1)</script>""#, "0")]),
            "'id' must be an integer",
        ),
        (
            "overflow-id.geojson",
            graph(&[node("9223372036854775808", "0")]),
            "'id' must be an integer",
        ),
        (
            "dangling.geojson",
            graph(&[node("1", "0"), node("2", "5"), edge("10", "1", "99")]),
            "refers to node 99",
        ),
        (
            "twice.geojson",
            graph(&[node("1", "0"), node("1", "5")]),
            "defined twice",
        ),
        (
            "huge-number.geojson",
            graph(&[node("1", "1e999")]),
            "invalid JSON",
        ),
        (
            "nested.geojson",
            graph(&[node(
                "1",
                &format!("{}0{}", "[".repeat(100), "]".repeat(100)),
            )]),
            "node 1",
        ),
        (
            "latin1.geojson",
            graph(&[node("1", "0")])
                .into_iter()
                .map(|b| if b == b'm' { 0xe9 } else { b })
                .collect(),
            "not UTF-8",
        ),
    ];
    for (name, bytes, says) in cases {
        let args = ["solve", "--graph", name, "--start", "1", "--end", "2"];
        let err = refuses(dir.path(), name, &bytes, &args, name);
        assert!(err.contains(says), "{name}: does not say {says:?}: {err}");
    }
}

/// `--memory-limit` bounds what an honest input may claim too: a TSPLIB file whose body holds
/// every city, a grid whose values are all there, a terrain build, an OpenStreetMap extract and
/// a text on standard input end with exit code 2 naming the input and the limit, not with the
/// allocation.
#[test]
fn inputs_over_the_memory_limit_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let mut tsp = String::from(
        "NAME: big\nTYPE: TSP\nDIMENSION: 20000\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n",
    );
    for i in 1..=20_000 {
        tsp.push_str(&format!("{i} {} {}\n", i % 173, i / 173));
    }
    tsp.push_str("EOF\n");
    std::fs::write(dir.path().join("cities.tsp"), tsp).unwrap();
    let mut grid = String::from("ncols 300\nnrows 300\nxllcorner 0\nyllcorner 0\ncellsize 30\n");
    for r in 0..300 {
        let row: Vec<String> = (0..300)
            .map(|c| ((r * 7 + c * 3) % 50).to_string())
            .collect();
        grid.push_str(&row.join(" "));
        grid.push('\n');
    }
    std::fs::write(dir.path().join("grid.asc"), grid).unwrap();
    let repo = env!("CARGO_MANIFEST_DIR");
    let osm = format!("{repo}/instances/osm/test.osm.pbf");
    let solve = |graph: &str| -> Vec<String> {
        ["solve", "--graph", graph, "--start", "1", "--end", "1"]
            .map(String::from)
            .to_vec()
    };
    let terrain = |extra: &[&str]| -> Vec<String> {
        ["terrain", "--out", "out.json"]
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    let cases: [(Vec<String>, &str, &str); 5] = [
        // 20,000 honest cities: 9.6 GB of matrix and 25.6 GB of edges.
        (solve("cities.tsp"), "256M", "cities.tsp:3"),
        // 300 x 300 cells read (2.9 MB) but not built on (11.5 MB).
        (
            terrain(&["--dem", "grid.asc", "--window", "full"]),
            "8M",
            "grid.asc",
        ),
        // The same grid is not even read under 1 MB.
        (
            terrain(&["--dem", "grid.asc", "--window", "full"]),
            "1M",
            "grid.asc:1",
        ),
        (terrain(&["--procedural", "5000"]), "256M", "--procedural"),
        (
            [
                "osm",
                "--pbf",
                &osm,
                "--highways",
                "all",
                "--out",
                "out.json",
            ]
            .map(String::from)
            .to_vec(),
            "256K",
            "test.osm.pbf",
        ),
    ];
    for (args, limit, names) in cases {
        let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
        args.extend(["--memory-limit", limit]);
        let (code, err) = run_limited(&args, dir.path());
        assert_eq!(code, Some(2), "{args:?}: exit {code:?}, stderr {err}");
        assert!(
            err.contains(names),
            "{args:?}: does not name {names}: {err}"
        );
        assert!(err.contains("memory limit"), "{args:?}: {err}");
    }
    // The grid itself is fine: under a budget that holds its build, it is a terrain.
    let (code, err) = run_limited(
        &[
            "terrain",
            "--dem",
            "grid.asc",
            "--window",
            "full",
            "--out",
            "ok.json",
            "--memory-limit",
            "64M",
        ],
        dir.path(),
    );
    assert_eq!(code, Some(0), "{err}");
}

/// Standard input is held whole too, so it stops at the budget while it is read.
#[test]
fn standard_input_over_the_memory_limit_is_refused_while_read() {
    use std::io::Write;
    let mut child = Command::new(assert_cmd::cargo::cargo_bin("agvplan"))
        .args([
            "solve", "--graph", "-", "--format", "edgelist", "--start", "a", "--end", "b",
        ])
        .args(["--memory-limit", "4K"])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    // More than the budget; the writer may see a closed pipe once agvplan has refused it.
    let _ = stdin.write_all("a b 1.0\n".repeat(2_000).as_bytes());
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("memory limit"), "{err}");
}

/// Datasets and model files are text held whole (so `--memory-limit` bounds them); what they
/// hold is checked: bytes, numbers, nesting and shapes.
#[test]
fn datasets_and_model_files_with_bad_bytes_numbers_or_shapes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let header = "rain,fog,wind,max_slope,distance,label,mission,edge,weather_class\n";
    let datasets: [(&str, Vec<u8>, &str); 4] = [
        (
            "latin1.csv",
            [header.as_bytes(), b"1,2,3,4.0,5.0,1,0,0,fin\xe9\n"].concat(),
            "latin1.csv",
        ),
        (
            "inf.csv",
            format!("{header}1,2,3,1e999,5.0,1,0,0,fine\n").into_bytes(),
            "inf.csv",
        ),
        (
            "label.csv",
            format!("{header}1,2,3,4.0,5.0,7,0,0,fine\n").into_bytes(),
            "label.csv",
        ),
        ("empty.csv", header.as_bytes().to_vec(), "empty.csv"),
    ];
    for (name, bytes, names) in datasets {
        let args = [
            "train", "--model", "logistic", "--data", name, "--out", "m.json",
        ];
        refuses(dir.path(), name, &bytes, &args, names);
    }
    std::fs::write(
        dir.path().join("ok.csv"),
        format!("{header}1,2,3,4.0,5.0,1,0,0,fine\n"),
    )
    .unwrap();
    // One mission cannot fill the three splits (by mission): an error, not a panic.
    let (code, err) = run_limited(
        &[
            "train", "--model", "mlp", "--data", "ok.csv", "--out", "m.json",
        ],
        dir.path(),
    );
    assert_eq!(code, Some(2), "one mission: exit {code:?}, stderr {err}");
    assert!(err.contains("--data 1 rows in 1 missions"), "{err}");
    let models: [(&str, Vec<u8>); 3] = [
        ("deep.json", "[".repeat(200_000).into_bytes()),
        (
            "latin1.json",
            b"{\"kind\": \"logistic\", \"name\": \"caf\xe9\"}".to_vec(),
        ),
        (
            "shape.json",
            br#"{"kind": "mlp", "layers": [{"weights": [[1.0, 2.0]], "bias": [0.0, 0.0, 0.0]}]}"#
                .to_vec(),
        ),
    ];
    for (name, bytes) in models {
        let args = ["evaluate", "--model", name, "--data", "ok.csv"];
        refuses(dir.path(), name, &bytes, &args, name);
    }
}
