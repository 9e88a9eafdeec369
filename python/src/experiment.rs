//! The benchmark experiment from Python: one protocol, or one shard of it (as
//! `agvplan experiment --shard` runs it), the shards' merge and the tables joined across
//! protocols, so a scheduler such as Dask can fan the shards out
//! (`python/examples/experiment_dask.py`).

use crate::errors::{bad_argument, to_py};
use crate::interruptible;
use agvplan::experiments::bootstrap::Bootstrap;
use agvplan::experiments::pipeline::{merge_shards, run_experiment, ExperimentConfig, Silent};
use agvplan::experiments::protocol::{write_joined_tables, Protocol};
use agvplan::experiments::runs::Shard;
use agvplan::experiments::world_shards::write_one_world;
use agvplan::experiments::worlds::WorldsConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

fn paths(written: &[PathBuf]) -> Vec<String> {
    written.iter().map(|p| p.display().to_string()).collect()
}

/// Runs the experiment: every mission x method (PCO, PCMCO and the rest, on each learner and
/// budget) of the benchmark instances, and writes the runs, tables and pictures as
/// `agvplan experiment --protocol PROTOCOL` does, into `out_dir/PROTOCOL`. `learners`
/// (`[(name, model file)]`) runs those instead, into `out_dir` itself. `shard=(i, n)` runs only
/// shard `i` of `n` (1-based) and writes its runs for `merge`, no tables. `models`: the folder
/// of the protocols' model files. Returns `{"runs", "instances", "seconds", "runs_file",
/// "written"}`.
#[pyfunction]
#[pyo3(signature = (protocol="new-map", *, learners=None, shard=None, graph=None, instances=None, models=PathBuf::from("results"), out_dir=PathBuf::from("results"), force=false))]
#[allow(clippy::too_many_arguments)]
pub fn experiment<'py>(
    py: Python<'py>,
    protocol: Option<&str>,
    learners: Option<Vec<(String, PathBuf)>>,
    shard: Option<(usize, usize)>,
    graph: Option<PathBuf>,
    instances: Option<PathBuf>,
    models: PathBuf,
    out_dir: PathBuf,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let defaults = ExperimentConfig::default();
    let shard = shard
        .map(|(i, n)| Shard::parse(&format!("{i}/{n}")))
        .transpose()
        .map_err(to_py)?;
    let base = ExperimentConfig {
        graph: graph.unwrap_or(defaults.graph.clone()),
        instances: instances.unwrap_or(defaults.instances.clone()),
        out_dir,
        shard,
        force,
        ..defaults
    };
    let config = match (learners, protocol) {
        (Some(learners), None) => ExperimentConfig { learners, ..base },
        (None, Some(name)) => Protocol::parse(name)
            .and_then(|p| p.config(&base, &models))
            .map_err(to_py)?,
        _ => {
            return Err(bad_argument(
                "name a protocol or learners (with protocol=None), not both",
            ))
        }
    };
    let outcome = interruptible::run(py, || run_experiment(&config, &Silent))?.map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("runs", outcome.runs)?;
    d.set_item("instances", outcome.instances)?;
    d.set_item("seconds", outcome.seconds)?;
    d.set_item("runs_file", outcome.runs_file.display().to_string())?;
    d.set_item("written", paths(&outcome.written))?;
    Ok(d)
}

/// Joins shard run files (`runs-shard-I-of-N.csv`, each beside its `tradeoff-shard-I-of-N.csv`)
/// into `out_dir/experiment-runs.csv` and writes the tables, byte-identical to one unsharded
/// run (`agvplan merge`). Returns the files written.
#[pyfunction]
#[pyo3(signature = (shards, out_dir, *, force=false))]
pub fn merge(
    py: Python<'_>,
    shards: Vec<PathBuf>,
    out_dir: PathBuf,
    force: bool,
) -> PyResult<Vec<String>> {
    let (_, written) = interruptible::run(py, || {
        merge_shards(&shards, &out_dir, &Bootstrap::default(), force)
    })?
    .map_err(to_py)?;
    Ok(paths(&written))
}

/// Writes the tables of every protocol folder of `out_dir` joined (`out_dir/table1.md`, ...), as
/// `agvplan experiment` does after both protocols. Returns the files written.
#[pyfunction]
#[pyo3(signature = (out_dir, *, force=false))]
pub fn join_tables(out_dir: PathBuf, force: bool) -> PyResult<Vec<String>> {
    write_joined_tables(&out_dir, force)
        .map(|w| paths(&w))
        .map_err(to_py)
}

/// Runs world `world` (1-based) of `worlds` benchmark maps of `agvplan experiment --worlds`
/// (the new-map learners and the world's ceilings on that map, `per_group` missions a weather
/// group) and writes its trade-off rows to `out_dir/worlds/tradeoff-world-I-of-K.csv`, for
/// `merge_worlds`: one Dask task a world. Returns the file's path.
#[pyfunction]
#[pyo3(signature = (world, worlds, *, per_group=agvplan::experiments::benchmark::DEFAULT_PER_GROUP, graph=None, models=PathBuf::from("results"), out_dir=PathBuf::from("results"), force=false))]
#[allow(clippy::too_many_arguments)]
pub fn experiment_world(
    py: Python<'_>,
    world: usize,
    worlds: usize,
    per_group: usize,
    graph: Option<PathBuf>,
    models: PathBuf,
    out_dir: PathBuf,
    force: bool,
) -> PyResult<String> {
    let defaults = ExperimentConfig::default();
    let base = ExperimentConfig {
        graph: graph.unwrap_or(defaults.graph.clone()),
        out_dir: out_dir.clone(),
        ..defaults
    };
    let run = || -> agvplan::Result<PathBuf> {
        let config = WorldsConfig::new_map(&base, &models, worlds, per_group)?;
        write_one_world(&config, world, &out_dir, force, &mut |_| {})
    };
    let path = interruptible::run(py, run)?.map_err(to_py)?;
    Ok(path.display().to_string())
}

/// Merges the world files of `experiment_world` (every world of one count once) into
/// `out_dir/worlds.md`, byte-identical to one `agvplan experiment --worlds K` (`agvplan merge
/// --worlds`). Returns its path.
#[pyfunction]
#[pyo3(signature = (files, out_dir, *, force=false))]
pub fn merge_worlds(
    py: Python<'_>,
    files: Vec<PathBuf>,
    out_dir: PathBuf,
    force: bool,
) -> PyResult<String> {
    let path = interruptible::run(py, || {
        agvplan::experiments::world_shards::merge_worlds(&files, &out_dir, force)
    })?
    .map_err(to_py)?;
    Ok(path.display().to_string())
}
