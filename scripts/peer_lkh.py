"""LKH-3 (through the `elkai` package) beside agvplan's first tour on TSPLIB: the section
"TSPLIB tours: LKH-3" of results/bench-peers.md, written by `python3 scripts/bench_peers.py --only lkh`
(which runs this module in its own venv, target/lkh-venv).

For each instance of ../shared/data/tsplib (linhp318 left out: its fixed edge is not a tour's):
- agvplan: `solve --mandatory all --start 1 --end 1 --time-limit 60 --json`, the whole command; from
  its first stage, `first_tour` (the local search's tour before any LP: its length and the seconds
  from the stage's start) and how the solve ended.
- LKH-3 (elkai 2.0.1 bundles LKH 3.0.8), one run (`RUNS = 1`, `SEED = 1`): tour length and wall
  seconds, the candidate sets' ascent included.
- LKH-3 to the optimum (agvplan's proven walk, else the published tour optimum): `RUNS` = 1, 2, 4, ...
  until a call returns it, or the calls have taken 60 s; the first such call's runs and wall seconds.
  (elkai's LKH does not stop its runs at `OPTIMUM`: every run is made, hence the doubling.)

Distances: the TSPLIB spec's, by tsplib95, closed under shortest paths (a closed walk may revisit
cities, and with rounding the triangle inequality can fail): where the closure changes a distance
LKH gets the closed matrix (`EXPLICIT FULL_MATRIX`, as for every explicit instance), elsewhere the instance's own file, so both tools
solve the same problem. LKH runs in this process on one core; agvplan uses both.
"""
import json
import os
import re
import subprocess
import time

import elkai._elkai as lkh
import numpy as np
import tsplib95

TIME_LIMIT = 60


def distances(problem):
    """The instance's distance matrix (int64) by the TSPLIB spec."""
    nodes = list(problem.get_nodes())
    n = len(nodes)
    d = np.zeros((n, n), dtype=np.int64)
    for i in range(n):
        for j in range(i + 1, n):
            d[i, j] = d[j, i] = problem.get_weight(nodes[i], nodes[j])
    return d


def closure(d):
    """Shortest paths over `d` (Floyd-Warshall, one vectorised row update a pivot)."""
    c = d.copy()
    for k in range(len(c)):
        np.minimum(c, c[:, k : k + 1] + c[k : k + 1, :], out=c)
    return c


def lkh_problem(path, problem, d, closed):
    """The problem text LKH reads: the file itself, or the closed matrix where it differs (or
    the file's matrix is not a full one, the only explicit format elkai's LKH takes)."""
    if problem.edge_weight_type != "EXPLICIT" and np.array_equal(d, closed):
        return open(path).read(), False
    rows = "\n".join(" ".join(map(str, row)) for row in closed.tolist())
    text = (f"NAME : closure\nTYPE : TSP\nDIMENSION : {len(closed)}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
            f"EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n{rows}\nEOF\n")
    return text, True


def lkh_tour(problem_text, closed, params):
    """One LKH-3 call: (tour length on the closed distances, wall seconds)."""
    started = time.time()
    tour = lkh.solve_problem("PROBLEM_FILE = :stdin:\nTRACE_LEVEL = 0\n" + params, problem_text)
    secs = time.time() - started
    order = [i - 1 for i in tour]
    if sorted(order) != list(range(len(closed))):
        raise RuntimeError("LKH returned no tour")
    length = int(sum(closed[a, b] for a, b in zip(order, order[1:] + order[:1])))
    return length, secs


def agvplan_first_tour(agv, path):
    """agvplan's default command: (first tour length, its seconds, status, walk, wall seconds)."""
    args = [agv, "solve", "--graph", path, "--start", "1", "--end", "1", "--mandatory", "all",
            "--time-limit", str(TIME_LIMIT), "--json"]
    started = time.time()
    out = subprocess.run(args, capture_output=True, text=True)
    wall = time.time() - started
    if out.returncode != 0:
        return None, None, out.stderr.strip()[-80:], None, wall
    v = json.loads(out.stdout)
    first = (v.get("stages") or [{}])[0].get("first_tour") or {}
    return first.get("objective"), first.get("seconds"), v["status"], v["distance"], wall


def instances(tsplib_dir, min_nodes, max_nodes):
    """(name, path, nodes) of every instance of `min_nodes` to `max_nodes` cities, smallest
    first (linhp318 aside)."""
    found = []
    for f in os.listdir(tsplib_dir):
        if not f.endswith(".tsp") or f == "linhp318.tsp":
            continue
        path = os.path.join(tsplib_dir, f)
        with open(path) as fh:
            head = fh.read(2000)
        dim = next(int(l.split(":")[1]) for l in head.splitlines() if l.strip().startswith("DIMENSION"))
        if min_nodes <= dim <= max_nodes:
            found.append((f[:-4], path, dim))
    return sorted(found, key=lambda t: (t[2], t[0]))


def optima(tsplib_dir):
    table = {}
    for line in open(os.path.join(tsplib_dir, "optima.txt")):
        if line.startswith("#") or not line.strip():
            continue
        name, value = line.split()
        table[name] = int(value)
    return table


def row(agv, name, path, nodes, published):
    """One instance: agvplan's first tour, LKH-3's one run and its run to the optimum."""
    problem = tsplib95.load(path)
    d = distances(problem)
    closed = closure(d)
    text, used_closure = lkh_problem(path, problem, d, closed)
    first, first_secs, status, walk, wall = agvplan_first_tour(agv, path)
    optimum = int(round(walk)) if status == "optimal" else published
    one, one_secs = lkh_tour(text, closed, "RUNS = 1\nSEED = 1\n")
    runs, best, best_secs, spent = 1, one, one_secs, one_secs
    while best > optimum and spent < TIME_LIMIT:
        runs *= 2
        best, best_secs = lkh_tour(text, closed, f"RUNS = {runs}\nSEED = 1\n")
        spent += best_secs
    return {"name": name, "nodes": nodes, "closure": used_closure, "optimum": optimum,
            "optimum_from": "agvplan" if status == "optimal" else "published", "agv_first": first,
            "agv_first_secs": first_secs, "agv_status": status, "agv_wall": wall, "lkh_one": one,
            "lkh_one_secs": one_secs, "lkh_runs": runs, "lkh_best": best, "lkh_best_secs": best_secs}


def excess(length, optimum):
    return "-" if length is None else f"{100.0 * (length - optimum) / optimum:.2f} %"


def section(rows, written_by):
    lines = ["## TSPLIB tours: LKH-3", "",
             f"Written by {written_by} (see `scripts/peer_lkh.py`). Every city, a closed "
             "walk from city 1 on the shortest-path closure of the TSPLIB spec's distances (LKH gets the closed "
             "matrix where it differs from the file, `closure`). agvplan: `solve --mandatory all --time-limit "
             f"{TIME_LIMIT}`, its first tour (the local search before any LP; seconds from the stage's start: the "
             "distance-closure and terminal graph before it are not counted) and how the whole solve ended. LKH-3 "
             "(3.0.8 in elkai 2.0.1, one core, `SEED = 1`): one run (`RUNS = 1`), then calls with `RUNS` = 2, 4, 8, ... "
             f"until one returns the optimum or the calls have taken {TIME_LIMIT} s (elkai's LKH makes every run, "
             "even past `OPTIMUM`): that call's runs and seconds. The optimum is agvplan's proven walk, else the "
             "published tour optimum (`from`). Excess: over the optimum. Wall seconds; one run, this 2-core machine.", "",
             "| instance | nodes | matrix | optimum | from | agvplan first tour | excess | s | agvplan solve | LKH-3 one run | excess | s | LKH-3 to optimum | runs | reached | s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        opt = r["optimum"]
        fmt = lambda v: "-" if v is None else f"{v:.0f}"
        secs = lambda v: "-" if v is None else f"{v:.2f}"
        lines.append(f"| {r['name']} | {r['nodes']} | {'yes' if r['closure'] else 'no'} | {opt} | {r['optimum_from']} | "
                     f"{fmt(r['agv_first'])} | {excess(r['agv_first'], opt)} | {secs(r['agv_first_secs'])} | "
                     f"{r['agv_status']} | {r['lkh_one']} | {excess(r['lkh_one'], opt)} | {secs(r['lkh_one_secs'])} | "
                     f"{r['lkh_best']} | {r['lkh_runs']} | {'yes' if r['lkh_best'] <= opt else 'no'} | {secs(r['lkh_best_secs'])} |")
    # The binaries that measured the rows, one entry a run of consecutive rows (a row of a run
    # before this field: commit 7fa0571); rows_from_section reads them back.
    builds = []
    for r in rows:
        build = r.get("agvplan", "agvplan 0.2.0 (commit 7fa0571895fe)")
        if not builds or builds[-1][0] != build:
            builds.append((build, []))
        builds[-1][1].append(r["name"])
    lines[2] += " Measured with " + "; ".join(f"{b}: {len(n)} instances ({n[0]} to {n[-1]})" for b, n in builds) + "."
    firsts = [r for r in rows if r["agv_first"] is not None]
    mean = lambda xs: sum(xs) / max(len(xs), 1)
    lines += ["", f"Mean excess over {len(firsts)} instances: agvplan's first tour "
              f"{mean([100.0 * (r['agv_first'] - r['optimum']) / r['optimum'] for r in firsts]):.3f} %, LKH-3's one run "
              f"{mean([100.0 * (r['lkh_one'] - r['optimum']) / r['optimum'] for r in firsts]):.3f} %. "
              f"LKH-3 reached the optimum on {sum(r['lkh_best'] <= r['optimum'] for r in rows)} of {len(rows)} "
              f"within {TIME_LIMIT} s; agvplan's first tour is optimal on "
              f"{sum(r['agv_first'] is not None and r['agv_first'] <= r['optimum'] for r in rows)}."]
    return "\n".join(lines) + "\n"


def rows_from_section(text):
    """The rows of the section in `text` (results/bench-peers.md), each with the build that
    measured it, as `section` wrote them: a run of a size range keeps the rows outside it."""
    start = text.find("## TSPLIB tours: LKH-3")
    if start < 0:
        return []
    body = text[start:].split("\n## ")[0]
    measured = re.search(r"Measured with (.*)\.\n", body)
    builds = []
    for build, count in re.findall(r"(.+?): (\d+) instances \(\S+ to \S+\)(?:; |$)", measured.group(1) if measured else ""):
        builds += [build] * int(count)
    number = lambda v, kind: None if v == "-" else kind(v)
    rows = []
    for line in body.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 16 or not cells[1].isdigit():
            continue
        rows.append({"name": cells[0], "nodes": int(cells[1]), "closure": cells[2] == "yes",
                     "optimum": int(cells[3]), "optimum_from": cells[4], "agv_first": number(cells[5], int),
                     "agv_first_secs": number(cells[7], float), "agv_status": cells[8],
                     "lkh_one": int(cells[9]), "lkh_one_secs": float(cells[11]), "lkh_best": int(cells[12]),
                     "lkh_runs": int(cells[13]), "lkh_best_secs": float(cells[15])})
    if len(builds) != len(rows):
        raise SystemExit(f"results/bench-peers.md: the LKH-3 section names builds for {len(builds)} rows, "
                         f"its table has {len(rows)}")
    return [{**r, "agvplan": b} for r, b in zip(rows, builds)]


def run(agv, tsplib_dir, min_nodes, max_nodes, log):
    published = optima(tsplib_dir)
    version = subprocess.run([agv, "--version"], capture_output=True, text=True).stdout.strip()
    rows = []
    for name, path, nodes in instances(tsplib_dir, min_nodes, max_nodes):
        rows.append({**row(agv, name, path, nodes, published[name]), "agvplan": version})
        print(json.dumps(rows[-1]), file=log, flush=True)
    return rows
