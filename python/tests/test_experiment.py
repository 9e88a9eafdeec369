"""The experiment from Python: examples/experiment_dask.py on a LocalCluster of two workers
writes the same runs and tables as `agvplan experiment`, byte for byte."""

import json
import subprocess
import sys

import pytest

import dask.distributed  # noqa: F401  (the test extra installs it: a missing one fails)

import agvplan
from conftest import REPO, cli

EXAMPLE = REPO / "python" / "examples" / "experiment_dask.py"


def some_instances(tmp_path, per_group=4):
    bench = json.loads((REPO / "instances" / "benchmarks" / "instances.json").read_text())
    picked = []
    for group in ("fine", "moderate", "difficult"):
        picked += [i for i in bench["instances"] if i["group"] == group][:per_group]
    bench["instances"] = picked
    path = tmp_path / "instances.json"
    path.write_text(json.dumps(bench))
    return path


def test_the_dask_example_writes_the_cli_tables_byte_for_byte(tmp_path):
    instances = some_instances(tmp_path)
    cli("experiment", "--instances", instances, "--out-dir", tmp_path / "cli", "--quiet", json_out=False)
    out = subprocess.run([sys.executable, str(EXAMPLE), "--workers", "2", "--shards", "3",
                          "--instances", str(instances), "--out-dir", str(tmp_path / "dask")],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    written = sorted(p.relative_to(tmp_path / "dask") for p in (tmp_path / "dask").rglob("*")
                     if p.is_file() and "shard" not in p.name)
    names = {p.name for p in written}
    for want in ("experiment-runs.csv", "tradeoff-runs.csv", "table1.md", "table2.csv", "probes.md",
                 "tradeoff.csv"):
        assert want in names
    assert {p.parts[0] for p in written} >= {"new-map", "same-map"}
    for rel in written:
        assert (tmp_path / "dask" / rel).read_bytes() == (tmp_path / "cli" / rel).read_bytes(), rel


def test_experiment_shards_merge_and_refusals(tmp_path):
    instances = some_instances(tmp_path, per_group=1)
    whole = agvplan.experiment("new-map", instances=str(instances), out_dir=str(tmp_path / "one"))
    assert whole["instances"] == 3 and whole["runs"] > 0
    parts = [agvplan.experiment("new-map", shard=(i, 2), instances=str(instances), out_dir=str(tmp_path / "two"))
             for i in (1, 2)]
    assert sum(p["instances"] for p in parts) == 3
    written = agvplan.merge([p["runs_file"] for p in parts], str(tmp_path / "two" / "new-map"))
    for name in ("experiment-runs.csv", "table1.md", "tradeoff.csv"):
        assert (tmp_path / "two" / "new-map" / name).read_bytes() == (tmp_path / "one" / "new-map" / name).read_bytes()
    assert any(w.endswith("table2.md") for w in written)
    with pytest.raises(ValueError, match="exists"):
        agvplan.experiment("new-map", instances=str(instances), out_dir=str(tmp_path / "one"))
    with pytest.raises(ValueError, match="shard"):
        agvplan.experiment("new-map", shard=(3, 2), instances=str(instances), out_dir=str(tmp_path / "x"))
    with pytest.raises(ValueError, match="protocol"):
        agvplan.experiment("elsewhere", out_dir=str(tmp_path / "x"))
    with pytest.raises(ValueError, match="not both"):
        agvplan.experiment("new-map", learners=[("NN", "results/model-mlp.json")], out_dir=str(tmp_path / "x"))


def test_the_dask_example_runs_worlds_one_task_a_world_as_the_cli_does(tmp_path):
    cli("experiment", "--worlds", "2", "--worlds-per-group", "1", "--out-dir", tmp_path / "cli", json_out=False)
    out = subprocess.run([sys.executable, str(EXAMPLE), "--workers", "2", "--worlds", "2",
                          "--worlds-per-group", "1", "--out-dir", str(tmp_path / "dask")],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "dask" / "worlds.md").read_bytes() == (tmp_path / "cli" / "worlds.md").read_bytes()
    assert sorted(p.name for p in (tmp_path / "dask" / "worlds").iterdir()) == [
        "tradeoff-world-1-of-2.csv", "tradeoff-world-2-of-2.csv"]


def test_worlds_from_python_merge_and_refusals(tmp_path):
    files = [agvplan.experiment_world(k, 2, per_group=1, out_dir=str(tmp_path)) for k in (2, 1)]
    assert files[0].endswith("tradeoff-world-2-of-2.csv")
    report = agvplan.merge_worlds(files, str(tmp_path))
    assert report.endswith("worlds.md") and "## difficult" in open(report).read()
    with pytest.raises(ValueError, match="exists"):
        agvplan.merge_worlds(files, str(tmp_path))
    with pytest.raises(ValueError, match="no file of world 1 of 2"):
        agvplan.merge_worlds(files[:1], str(tmp_path / "x"))
    with pytest.raises(ValueError, match="must be 1..=2, got 3"):
        agvplan.experiment_world(3, 2, per_group=1, out_dir=str(tmp_path / "x"))
