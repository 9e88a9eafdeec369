#!/usr/bin/env python3
"""The Python package's speed (issue 28): per-call overhead, solve_many against a Python loop on
the 200 benchmark missions, memory over 10,000 solves. Writes results/bench-python.md.

Sets up its own virtual environment (target/bench-python-venv) with the package built from this
tree by pip, then runs inside it. One run on this machine: compare the ratios, not the times.
"""

import os
import pathlib
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
VENV = REPO / "target" / "bench-python-venv"


def ensure_venv():
    python = VENV / "bin" / "python"
    # sys.prefix, not the interpreter's path: a venv's python is a symlink to the system one.
    if pathlib.Path(sys.prefix).resolve() == VENV.resolve():
        return
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", str(REPO)], check=True)
    os.execv(str(python), [str(python), __file__, *sys.argv[1:]])


def benchmark_missions():
    """The default graph, its 200 benchmark missions and a [missions, edges] preference array."""
    import json

    import numpy as np

    import agvplan

    graph = agvplan.Graph.read(str(REPO / "instances" / "jacksboro.json"))
    bench = json.loads((REPO / "instances" / "benchmarks" / "instances.json").read_text())["instances"]
    missions = [(b["start"], b["end"], b["mandatory"]) for b in bench]
    # Preferences: a stand-in for a learner's predictions (a fixed logistic function of the
    # paper's features at each mission's weather).
    prefs = []
    for b in bench:
        w = b["weather"]
        x, _ = agvplan.features(graph, (w["rain"], w["fog"], w["wind"]))
        z = 3.0 - 0.15 * x[:, 3] - 0.08 * (x[:, 0] + x[:, 1] + x[:, 2]) - 0.002 * x[:, 4]
        prefs.append(1.0 - 1.0 / (1.0 + np.exp(-z)))
    return graph, missions, np.asarray(prefs)


def loop_seconds():
    """Best of three rounds of a Python loop of `solve` over the benchmark missions."""
    import agvplan

    graph, missions, prefs = benchmark_missions()
    best = float("inf")
    for _ in range(3):
        started = time.perf_counter()
        for (s, e, m), p in zip(missions, prefs):
            agvplan.solve(graph, s, e, m, objective="lex", eps=0.1, preferences=p)
        best = min(best, time.perf_counter() - started)
    return best


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def main():
    import agvplan

    lines = ["# Python package: overhead, batch solves, memory", ""]
    lines.append(
        "Written by `python3 scripts/bench_python.py` (the package built from this tree by pip into "
        "`target/bench-python-venv`; one run on this 2-core machine; compare the ratios)."
    )
    lines.append("")

    # 1. Per-call overhead: the Python call's time minus agvplan's own solve time.
    sample = agvplan.Graph.read(str(REPO / "instances" / "sample.tsv"))
    n = 3000
    for _ in range(200):
        agvplan.solve(sample, "depot", "goal", ["c", "d"], objective="distance")
    inner = 0.0
    started = time.perf_counter()
    for _ in range(n):
        inner += agvplan.solve(sample, "depot", "goal", ["c", "d"], objective="distance").solve_seconds
    outer = time.perf_counter() - started
    overhead_us = (outer - inner) / n * 1e6
    lines += [
        "## Per-call overhead",
        "",
        f"`solve` on `instances/sample.tsv` (depot to goal through c, d; distance), {n} calls: "
        f"{outer / n * 1e6:.1f} us a call in Python, of which agvplan's solve {inner / n * 1e6:.1f} us; "
        f"overhead (argument conversion, the mission's labels, the plan and its JSON report): "
        f"**{overhead_us:.1f} us** (target 50 us).",
        "",
    ]

    # 2. solve_many against a loop, on the 200 benchmark missions of the default graph.
    graph, missions, prefs = benchmark_missions()
    # The same loop with one thread for agvplan's pool, in a process of its own (the pool's
    # size is fixed when it starts): how much one solve gains from the second core.
    one_thread = subprocess.run(
        [sys.executable, __file__, "--loop-seconds"],
        env={**os.environ, "RAYON_NUM_THREADS": "1"},
        capture_output=True,
        text=True,
        check=True,
    )
    loop_one = float(one_thread.stdout.strip())
    # Best of three rounds each, alternating; CPU time by the process clock (every thread).
    loop_s, many_s, loop_cpu, many_cpu = [], [], [], []
    for _ in range(3):
        started, cpu = time.perf_counter(), time.process_time()
        loop = [agvplan.solve(graph, s, e, m, objective="lex", eps=0.1, preferences=p) for (s, e, m), p in zip(missions, prefs)]
        loop_s.append(time.perf_counter() - started)
        loop_cpu.append(time.process_time() - cpu)
        started, cpu = time.perf_counter(), time.process_time()
        many = agvplan.solve_many(graph, missions, prefs, objective="lex", eps=0.1)
        many_s.append(time.perf_counter() - started)
        many_cpu.append(time.process_time() - cpu)
    same = all((a.walk, a.distance, a.preference) == (b.walk, b.distance, b.preference) for a, b in zip(loop, many))
    i, j = loop_s.index(min(loop_s)), many_s.index(min(many_s))
    lines += [
        "## solve_many against a Python loop",
        "",
        f"The 200 benchmark missions (`instances/benchmarks/instances.json`) on `instances/jacksboro.json`, "
        f"lex with 10 % slack, each with its own preferences row, best of three rounds: a loop of `solve` "
        f"{loop_s[i]:.3f} s, `solve_many` {many_s[j]:.3f} s on {os.cpu_count()} cores: "
        f"**{loop_s[i] / many_s[j]:.2f}x** (target 1.7x); the same plans: {same}.",
        "",
        f"Cores busy on average (CPU seconds of every thread / wall seconds): the loop {loop_cpu[i] / loop_s[i]:.2f} "
        f"(one solve already runs its searches on the pool), `solve_many` {many_cpu[j] / many_s[j]:.2f}. "
        f"CPU seconds: the loop {loop_cpu[i]:.3f}, `solve_many` {many_cpu[j]:.3f}; on {os.cpu_count()} cores "
        f"`solve_many` can be at most {loop_s[i] / (many_cpu[j] / os.cpu_count()):.2f}x faster than this loop "
        f"for the work it does.",
        "",
        f"Why the target is out of reach on {os.cpu_count()} cores: the same loop with agvplan's pool at one thread "
        f"(`RAYON_NUM_THREADS=1`, best of three) takes {loop_one:.3f} s, so one solve already runs "
        f"{loop_one / loop_s[i]:.2f}x faster on {os.cpu_count()} cores than on one (its Dijkstras, Pareto searches and "
        f"lexicographic extremes run side by side). `solve_many` gets at most {os.cpu_count()}x over the one-thread "
        f"loop (measured {loop_one / many_s[j]:.2f}x), so at most {os.cpu_count()} / {loop_one / loop_s[i]:.2f} = "
        f"{os.cpu_count() / (loop_one / loop_s[i]):.2f}x over the loop that uses both cores.",
        "",
    ]

    # 3. Memory over 10,000 solves.
    marks = {}
    for i in range(1, 10_001):
        agvplan.solve(sample, "depot", "goal", ["c", "d"], objective="lex")
        if i in (1_000, 10_000):
            marks[i] = rss_bytes()
    growth = marks[10_000] - marks[1_000]
    lines += [
        "## Memory over 10,000 solves",
        "",
        f"Resident memory after 1,000 solves {marks[1_000] / 1e6:.1f} MB, after 10,000 "
        f"{marks[10_000] / 1e6:.1f} MB: growth **{growth / 1e6:.2f} MB** over 9,000 solves.",
        "",
    ]
    out = REPO / "results" / "bench-python.md"
    sys.path.insert(0, str(REPO / "scripts"))
    from provenance import markdown_stamp

    out.write_text(markdown_stamp("python3 scripts/bench_python.py") + "\n".join(lines))
    print("\n".join(lines))
    print(f"wrote {out}")


if __name__ == "__main__":
    ensure_venv()
    if sys.argv[1:] == ["--loop-seconds"]:
        print(loop_seconds())
    else:
        main()
