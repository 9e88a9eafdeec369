"""The README's Python example runs as written (on a small simulated dataset)."""

import re
import subprocess

import pytest

from conftest import REPO, binary


def test_the_readme_example_runs(tmp_path, monkeypatch, capsys):
    pytest.importorskip("sklearn")
    pytest.importorskip("pandas")
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## Python"):readme.index("## Code map")]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    data = tmp_path / "data.csv"
    subprocess.run([str(binary()), "simulate", "--graph", "instances/jacksboro.json", "--missions", "500",
                    "--out", str(data)], cwd=REPO, check=True, capture_output=True)
    code = code.replace('"data.csv"', repr(str(data)))
    monkeypatch.chdir(REPO)  # the example's paths are the repository's
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert out.startswith("optimal "), out
    assert "distance" in out and "preference" in out
