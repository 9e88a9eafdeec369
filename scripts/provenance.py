"""The provenance stamp of a result file written by a script here, the same line agvplan's own
writers put first (src/provenance.rs): the command, the agvplan version and the commit."""

import json
import pathlib
import re
import subprocess

ROOT = pathlib.Path(__file__).resolve().parent.parent


def version():
    """agvplan's version and commit, as `agvplan --version` prints them."""
    text = (ROOT / "Cargo.toml").read_text()
    number = re.search(r'^version = "([^"]+)"', text, re.M).group(1)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT,
                                capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return f"{number} (commit {commit})"


def written_by(command):
    return f"`{command}` with agvplan {version()}"


def markdown_stamp(command):
    """The first line of a Markdown result (an HTML comment)."""
    return f"<!-- Written by {written_by(command)}. -->\n"


def json_stamped(command, text):
    """A JSON object's text with a leading "written_by" member."""
    value = json.loads(text)
    return json.dumps({"written_by": written_by(command), **value}, indent=2) + "\n"
