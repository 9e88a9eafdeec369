//! Readers never panic: random bytes and mutations of a valid file (bytes flipped, cut,
//! repeated, spliced in) fed to every reader. Each case must end in `Ok` or in an error that
//! names the file; a panic fails the test, and so does an allocation past the process's 1 GiB
//! address-space cap (the process aborts).
//!
//! Cases per reader: `AGVPLAN_FUZZ_CASES` (default 1,000; ten readers, so 10,000 in all), from
//! the seed `AGVPLAN_FUZZ_SEED` (default 29, so every run tries the same cases). For a long run:
//! `AGVPLAN_FUZZ_CASES=20000 AGVPLAN_FUZZ_SEED=7 cargo test --release --test readers_fuzz`;
//! `AGVPLAN_FUZZ_KEEP=FILE` keeps each case in FILE, so the one that aborted is there.

use agvplan::error::Result;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn cases() -> u32 {
    std::env::var("AGVPLAN_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000)
}

/// A mutation of `seed`: a few edits, each a flip, a cut, a repeat or random bytes spliced in;
/// or, one case in eight, random bytes only.
fn mutated(seed: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    let n = seed.len().max(1);
    let edit = (
        0..4u8,
        0..n,
        0..n,
        any::<u8>(),
        proptest::collection::vec(any::<u8>(), 0..64),
    );
    prop_oneof![
        1 => proptest::collection::vec(any::<u8>(), 0..512),
        7 => proptest::collection::vec(edit, 1..6).prop_map(move |edits| {
            let mut b = seed.clone();
            for (kind, i, j, byte, junk) in edits {
                if b.is_empty() {
                    b.push(byte);
                    continue;
                }
                let (i, j) = (i % b.len(), j % b.len());
                let (lo, hi) = (i.min(j), i.max(j));
                match kind {
                    0 => b[i] ^= byte | 1,
                    1 => b.truncate(lo.max(1)),
                    2 => {
                        let piece = b[lo..hi.min(lo + 256)].to_vec();
                        b.splice(hi..hi, piece);
                    }
                    _ => {
                        b.splice(i..i, junk);
                    }
                }
            }
            b
        }),
    ]
}

/// The address space of this test process (every reader case runs in it): 1 GiB, so a
/// mutation that makes a reader allocate from a header alone aborts the test instead of
/// swapping the machine. Set once, before the first case.
fn cap_memory() {
    static CAP: std::sync::Once = std::sync::Once::new();
    CAP.call_once(|| {
        #[cfg(unix)]
        {
            let limit = libc::rlimit {
                rlim_cur: 1 << 30,
                rlim_max: libc::RLIM_INFINITY,
            };
            // SAFETY: setrlimit only reads the struct it is given.
            let rc = unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) };
            assert_eq!(rc, 0, "setrlimit: {}", std::io::Error::last_os_error());
        }
    });
}

/// Runs `read` on `cases()` mutations of `seed_file`, each written to a file named `name`,
/// under [`cap_memory`]'s limit.
fn fuzz(seed_file: &str, name: &str, read: impl Fn(&Path) -> Result<()>) {
    cap_memory();
    let seed = std::fs::read(repo(seed_file)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    // A fixed seed (AGVPLAN_FUZZ_SEED to explore others): CI runs the same cases every time.
    let rng_seed = std::env::var("AGVPLAN_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(29);
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(rng_seed),
        ..Config::default()
    });
    let (ok, errors) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
    runner
        .run(&mutated(seed), |bytes| {
            std::fs::write(&path, &bytes).unwrap();
            if let Ok(keep) = std::env::var("AGVPLAN_FUZZ_KEEP") {
                std::fs::write(keep, &bytes).unwrap();
            }
            match read(&path) {
                Ok(()) => ok.set(ok.get() + 1),
                Err(e) => {
                    let text = e.to_string();
                    prop_assert!(text.contains(name), "the error names the file: {}", text);
                    errors.set(errors.get() + 1);
                }
            }
            Ok(())
        })
        .unwrap();
    let (ok, errors) = (ok.get(), errors.get());
    eprintln!("{name}: {} cases, {ok} read, {errors} errors", ok + errors);
    assert!(
        errors > 0,
        "mutations of {seed_file} never failed: the test is not testing"
    );
}

#[test]
fn tsplib_reader() {
    fuzz("instances/tsplib/gr17.tsp", "f.tsp", |p| {
        agvplan::io::read_graph(p, None).map(drop)
    });
}

#[test]
fn edge_list_reader() {
    fuzz("instances/sample.tsv", "f.tsv", |p| {
        agvplan::io::read_graph(p, None).map(drop)
    });
}

#[test]
fn json_graph_reader() {
    fuzz("tests/fixtures/json-graph-small.json", "f.json", |p| {
        agvplan::io::read_graph(p, None).map(drop)
    });
}

#[test]
fn nav2_reader() {
    fuzz("tests/fixtures/nav2/depot.geojson", "f.geojson", |p| {
        agvplan::io::read_graph(p, None).map(drop)
    });
}

#[test]
fn model_file_reader() {
    fuzz("results/model-logistic.json", "f-model.json", |p| {
        agvplan::learn::model_file::ModelFile::load(p).map(drop)
    });
}

#[test]
fn dataset_reader() {
    fuzz("tests/fixtures/dataset-small.csv", "f.csv", |p| {
        agvplan::sim::dataset::read_csv(p).map(drop)
    });
}

#[test]
fn npz_reader() {
    fuzz("instances/dem/jacksboro_fault_dem.npz", "f.npz", |p| {
        agvplan::terrain::Terrain::from_file(p).map(drop)
    });
}

#[test]
fn geotiff_reader() {
    fuzz("tests/fixtures/dem/utm16_tiled_f32.tif", "f.tif", |p| {
        agvplan::terrain::Terrain::from_file(p).map(drop)
    });
}

#[test]
fn ascii_grid_reader() {
    fuzz("tests/fixtures/dem/local.asc", "f.asc", |p| {
        agvplan::terrain::Terrain::from_file(p).map(drop)
    });
}

#[test]
fn osm_pbf_reader() {
    fuzz("instances/osm/test.osm.pbf", "f.osm.pbf", |p| {
        let extract = agvplan::io::osm::read(p, &Default::default())?;
        agvplan::terrain::tracks::track_graph(&extract, None, &Default::default()).map(drop)
    });
}
