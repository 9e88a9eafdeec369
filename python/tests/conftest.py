"""Shared fixtures: the repository's instances and the agvplan binary the CLI comparisons run
(built by `cargo build --release`, as .ci/run's `cargo test --release` does first)."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def binary():
    path = pathlib.Path(os.environ.get("AGVPLAN_BIN", REPO / "target" / "release" / "agvplan"))
    if not path.exists():
        raise RuntimeError(f"{path} is missing: build it with `cargo build --release` (or set AGVPLAN_BIN)")
    return path


def cli(*args, json_out=True):
    """Runs the agvplan binary in the repository; its JSON output (or stdout)."""
    out = subprocess.run([str(binary()), *map(str, args)], cwd=REPO, capture_output=True, text=True)
    if out.returncode != 0:
        raise AssertionError(f"agvplan {args} failed ({out.returncode}): {out.stderr}")
    return json.loads(out.stdout) if json_out else out.stdout


@pytest.fixture
def repo():
    return REPO
