#!/usr/bin/env python3
"""Peers side by side: the same missions solved by agvplan and by Google OR-Tools CP-SAT, in one
run, written to results/bench-peers.md with both times and their ratio. Lex (eps 0 and 0.1) for
|M| = 10, 20, 30 on the terrain and street graphs, and TSPLIB closed walks.

Run from the repository root after `cargo build --release`:
    python3 scripts/bench_peers.py               # everything
    python3 scripts/bench_peers.py --only tsplib  # the TSPLIB section only (the rest is kept)
    python3 scripts/bench_peers.py --only lex     # the lex section only (TSPLIB's is kept)
    python3 scripts/bench_peers.py --only tsplib --from-log LOG  # rewrite it from a run's log
    python3 scripts/bench_peers.py --only lkh [--min-nodes N] [--max-nodes N] [--from-log LOG[,LOG]]
                                                 # LKH-3 beside agvplan's first tour (scripts/peer_lkh.py)
It sets up its own virtual environment (target/peers-venv, ortools 9.11.4210, tsplib95 0.7.1; for
`--only lkh` target/lkh-venv, elkai 2.0.1, tsplib95 0.7.1, numpy 2.4.6).

TSPLIB (CP-SAT side, ours): the instance's distances by tsplib95 (the TSPLIB spec's rounding),
closed under shortest paths (Floyd-Warshall: a closed walk may revisit cities, and with
rounding the triangle inequality can fail), then one Hamiltonian circuit (AddCircuit) over
every city minimising the closed distance: the closed-walk optimum.

The CP-SAT model (ours): the terminals (start, end, mandatory nodes) and, between each ordered
pair, the Pareto-optimal pieces (distance, preference) of the graph, found here by a
bi-objective label-setting search; a Hamiltonian circuit over the terminals (AddCircuit; an
open walk closes through a zero-cost arc from the end to the start) choosing one piece per arc.
Cutting a walk at the first visit of each terminal shows this is exact without a pass limit.
Lex: stage 1 minimises distance; stage 2 minimises preference with distance <= (1 + eps) D*.
Distances are scaled to integer millimetres for CP-SAT (TSPLIB distances are integers already);
the script checks both tools agree. Times are wall-clock, whole runs (agvplan as a process,
CP-SAT from model building on; the pieces' search is timed separately and not counted for
CP-SAT). 2 workers for CP-SAT, the machine's 2 cores.
"""
import heapq
import json
import os
import random
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LKH_ONLY = sys.argv[1:3] == ["--only", "lkh"]
VENV = os.path.join(ROOT, "target", "lkh-venv" if LKH_ONLY else "peers-venv")
REQUIREMENTS = (["elkai==2.0.1", "tsplib95==0.7.1", "numpy==2.4.6"] if LKH_ONLY
                else ["ortools==9.11.4210", "tsplib95==0.7.1"])
if sys.prefix != VENV:
    py = os.path.join(VENV, "bin", "python")
    if not os.path.exists(py):
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
    # Installed once per set of requirements (a marker in the venv says which).
    marker = os.path.join(VENV, "requirements.txt")
    wanted = "\n".join(REQUIREMENTS) + "\n"
    if not os.path.exists(marker) or open(marker).read() != wanted:
        subprocess.check_call([py, "-m", "pip", "install", "-q"] + REQUIREMENTS)
        open(marker, "w").write(wanted)
    os.execv(py, [py] + sys.argv)

if not LKH_ONLY:
    from ortools.sat.python import cp_model  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from provenance import markdown_stamp, written_by  # noqa: E402

os.chdir(ROOT)
AGV = "target/release/agvplan"
TIME_LIMIT = 120.0


def load(path):
    d = json.load(open(path))
    labels = [n["label"] for n in d["nodes"]]
    index = {l: i for i, l in enumerate(labels)}
    adj = [[] for _ in labels]
    for e in d["edges"]:
        u, v = index[e["u"]], index[e["v"]]
        c = (e["distance"], e.get("preference") or 0.0)
        adj[u].append((v, c))
        adj[v].append((u, c))
    return d, labels, index, adj


def pareto_pieces(adj, source):
    """Martins' label setting: every Pareto-optimal (distance, preference) from source."""
    best = [float("inf")] * len(adj)
    out = [[] for _ in adj]
    heap = [(0.0, 0.0, source)]
    while heap:
        d, p, v = heapq.heappop(heap)
        if p >= best[v]:
            continue
        best[v] = p
        out[v].append((d, p))
        for w, (dd, dp) in adj[v]:
            if p + dp < best[w]:
                heapq.heappush(heap, (d + dd, p + dp, w))
    return out


def cpsat_lex(terms, pieces, eps, scale):
    """Stage 1 then stage 2 on the terminal circuit; returns (D, P, seconds, status)."""
    started = time.time()
    n = len(terms)
    closed = terms[0] == terms[-1]
    nodes = terms[:-1] if closed else terms

    def build():
        m = cp_model.CpModel()
        arcs, dist, pref = [], [], []
        for i in range(len(nodes)):
            for j in range(len(nodes)):
                if i == j:
                    continue
                to = nodes[j] if not (closed and j == 0) else terms[0]
                if not closed and i == len(nodes) - 1 and j == 0:
                    lit = m.NewBoolVar("back")
                    arcs.append((i, j, lit))
                    continue
                if not closed and j == 0:
                    continue
                cands = pieces[nodes[i]][to]
                arc = m.NewBoolVar(f"a{i}_{j}")
                arcs.append((i, j, arc))
                lits = [m.NewBoolVar(f"p{i}_{j}_{k}") for k in range(len(cands))]
                m.Add(sum(lits) == arc)
                for lit, (d, p) in zip(lits, cands):
                    dist.append((round(d * scale), lit))
                    pref.append((round(p * scale), lit))
        m.AddCircuit(arcs)
        return m, dist, pref

    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 2
    m, dist, pref = build()
    D = sum(c * l for c, l in dist)
    m.Minimize(D)
    solver.parameters.max_time_in_seconds = TIME_LIMIT
    s1 = solver.Solve(m)
    if s1 != cp_model.OPTIMAL:
        return None, None, time.time() - started, solver.StatusName(s1)
    d_star = solver.ObjectiveValue()
    if eps == 0:
        m.Add(D <= round(d_star))
    else:
        m.Add(D <= int((1 + eps) * d_star))
    P = sum(c * l for c, l in pref)
    m.Minimize(P)
    left = TIME_LIMIT - (time.time() - started)
    solver.parameters.max_time_in_seconds = max(left, 1.0)
    s2 = solver.Solve(m)
    status = solver.StatusName(s2)
    return d_star / scale, solver.ObjectiveValue() / scale, time.time() - started, status


def timed(args):
    """The whole process: its output and wall seconds."""
    started = time.time()
    out = subprocess.run(args, capture_output=True, text=True)
    return out, time.time() - started


def agvplan_lex(graph, s, d, mandatory, eps):
    """The default command, then the same with `--lp-bound never` (the engine alone)."""
    args = [AGV, "solve", "--graph", graph, "--start", s, "--end", d, "--mandatory", ",".join(mandatory),
            "--objective", "lex", "--eps", str(eps), "--time-limit", str(TIME_LIMIT), "--json"]
    out, secs = timed(args)
    _, engine = timed(args + ["--lp-bound", "never"])
    if out.returncode != 0:
        return None, None, secs, out.stderr.strip()[-80:], engine
    v = json.loads(out.stdout)
    return v["distance"], v["preference"], secs, v["status"], engine


def with_integer_preferences(src, dst, seed):
    d = json.load(open(src))
    rng = random.Random(seed)
    for e in d["edges"]:
        e["preference"] = float(rng.randint(0, 9))
    json.dump(d, open(dst, "w"))


TSPLIB_DIR = os.path.join(os.path.dirname(ROOT), "shared", "data", "tsplib")
TSPLIB_INSTANCES = ["gr96", "kroA100", "lin105", "pr124", "ch150", "kroA200"]


def cpsat_closed_walk(path):
    """The closed-walk optimum through every city by CP-SAT; returns (D, seconds, status)."""
    import tsplib95
    problem = tsplib95.load(path)
    nodes = list(problem.get_nodes())
    n = len(nodes)
    d = [[0 if i == j else problem.get_weight(nodes[i], nodes[j]) for j in range(n)] for i in range(n)]
    for k in range(n):  # shortest paths: revisits allowed
        dk = d[k]
        for i in range(n):
            dik = d[i][k]
            row = d[i]
            for j in range(n):
                if dik + dk[j] < row[j]:
                    row[j] = dik + dk[j]
    started = time.time()  # the closure (pure Python) is not counted
    m = cp_model.CpModel()
    arcs, cost = [], []
    for i in range(n):
        for j in range(n):
            if i != j:
                lit = m.NewBoolVar(f"a{i}_{j}")
                arcs.append((i, j, lit))
                cost.append(d[i][j] * lit)
    m.AddCircuit(arcs)
    m.Minimize(sum(cost))
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 2
    solver.parameters.max_time_in_seconds = max(TIME_LIMIT - (time.time() - started), 1.0)
    status = solver.Solve(m)
    value = solver.ObjectiveValue() if status in (cp_model.OPTIMAL, cp_model.FEASIBLE) else None
    return value, time.time() - started, solver.StatusName(status)


def agvplan_closed_walk(path):
    """The default command, then the same with `--lp-bound never` (the engine alone)."""
    args = [AGV, "solve", "--graph", path, "--start", "1", "--end", "1", "--mandatory", "all",
            "--time-limit", str(TIME_LIMIT), "--json"]
    out, secs = timed(args)
    _, engine = timed(args + ["--lp-bound", "never"])
    if out.returncode != 0:
        return None, secs, out.stderr.strip()[-80:], engine
    v = json.loads(out.stdout)
    return v["distance"], secs, v["status"], engine


def tsplib_rows():
    rows = []
    for name in TSPLIB_INSTANCES:
        path = os.path.join(TSPLIB_DIR, name + ".tsp")
        a = agvplan_closed_walk(path)
        c = cpsat_closed_walk(path)
        rows.append((name, a, c))
        print(rows[-1], flush=True)
    return rows


def tsplib_section(rows):
    lines = ["## TSPLIB closed walks", "",
             f"Every city of each instance, start and end at city 1, revisits allowed. agvplan: `solve --mandatory all "
             f"--time-limit {TIME_LIMIT:.0f}` on the `.tsp` file, the whole process (the default command; `engine only`: "
             "the same with `--lp-bound never`, run right after). CP-SAT (9.11, 2 workers): "
             "the circuit on the shortest-path closure of tsplib95's distances (see the script), from model building "
             "on (reading and the closure, in Python, not counted). Limit {:.0f} s each.".format(TIME_LIMIT), "",
             "| instance | agvplan s | engine only s | agvplan status | agvplan walk | CP-SAT s | CP-SAT status | CP-SAT walk | CP-SAT / agvplan | same answer |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, a, c in rows:
        proven = c[2] == "OPTIMAL" and a[2] == "optimal"
        same = "-" if not proven else ("yes" if abs(a[0] - c[0]) < 0.5 else "NO")
        ratio = c[1] / a[1] if a[1] > 0 else float("nan")
        # A peer stopped by the limit took at least that long: the ratio is a lower bound.
        shown = f"{ratio:.2f}" if c[2] == "OPTIMAL" else f">= {ratio:.2f}"
        fmt = lambda v: "-" if v is None else f"{v:.0f}"
        engine = f"{a[3]:.2f}" if len(a) > 3 else "-"
        lines.append(f"| {name} | {a[1]:.2f} | {engine} | {a[2]} | {fmt(a[0])} | {c[1]:.2f} | {c[2]} | {fmt(c[0])} | {shown} | {same} |")
    faster = [r for r in rows if r[2][1] < r[1][1] and r[2][2] == "OPTIMAL"]
    lines += ["", f"CP-SAT is faster on {len(faster)} of {len(rows)} instances" + (": " + ", ".join(r[0] for r in faster) if faster else "") + "."]
    lines += against_engine([r[1][1] for r in rows if len(r[1]) > 3], [r[1][3] for r in rows if len(r[1]) > 3])
    return "\n".join(lines) + "\n"


def against_engine(default, engine):
    """A line on the default command's time against the engine alone (issue 27)."""
    if not default:
        return []
    ratios = [a / b for a, b in zip(default, engine) if b > 0]
    return ["", f"The default command against the engine alone: {sum(default):.2f} s and {sum(engine):.2f} s in all "
            f"({sum(default) / sum(engine):.2f}x), {min(ratios):.2f}-{max(ratios):.2f}x a case."]


def with_section(text, section):
    """`text` with the section of `section`'s heading (to the next `## ` heading) replaced by
    `section`, or `section` appended."""
    heading = "\n" + section.split("\n", 1)[0] + "\n"
    if heading not in text:
        return text.rstrip("\n") + "\n\n" + section
    head, rest = text.split(heading, 1)
    tail = rest.split("\n## ", 1)[1] if "\n## " in rest else None
    return head.rstrip("\n") + "\n\n" + section + ("" if tail is None else "\n## " + tail)


def with_tsplib(text, section):
    """`text` with its TSPLIB section replaced by (or appended as) `section`."""
    return with_section(text, section)


def lkh_main(args):
    """`--only lkh [--min-nodes N] [--max-nodes N] [--from-log LOG[,LOG]]`: the LKH-3 section
    alone, solved (its rows logged to target/peers/lkh-log-MIN-MAX.jsonl) or rewritten from
    the logs of runs. A solved size range replaces the section's rows in that range and keeps
    the others, each with the build that measured it."""
    import peer_lkh
    value = lambda flag, default: args[args.index(flag) + 1] if flag in args else default
    min_nodes, max_nodes = int(value("--min-nodes", 0)), int(value("--max-nodes", 2392))
    if "--from-log" in args:
        rows = [json.loads(l) for f in value("--from-log", "").split(",") for l in open(f) if l.startswith("{")]
        rows.sort(key=lambda r: (r["nodes"], r["name"]))
    else:
        os.makedirs("target/peers", exist_ok=True)
        with open(f"target/peers/lkh-log-{min_nodes}-{max_nodes}.jsonl", "w") as log:
            rows = peer_lkh.run(AGV, TSPLIB_DIR, min_nodes, max_nodes, log)
    out = "results/bench-peers.md"
    old = open(out).read()
    if "--from-log" not in args:
        kept = [r for r in peer_lkh.rows_from_section(old) if not min_nodes <= r["nodes"] <= max_nodes]
        rows = sorted(kept + rows, key=lambda r: (r["nodes"], r["name"]))
    open(out, "w").write(with_section(old, peer_lkh.section(rows, written_by("python3 scripts/bench_peers.py --only lkh"))))
    print("wrote " + out)


def from_log(path):
    """Rewrites the table from the rows a run printed (no solving)."""
    import ast
    rows = [ast.literal_eval(l) for l in open(path) if l.startswith("(")]
    write(rows)


def main():
    if LKH_ONLY:
        return lkh_main(sys.argv[3:])
    if len(sys.argv) == 3 and sys.argv[1] == "--from-log":
        return from_log(sys.argv[2])
    if len(sys.argv) >= 3 and sys.argv[1:3] == ["--only", "tsplib"]:
        # `--only tsplib [--from-log FILE]`: that section alone, solved or rewritten from a log.
        if len(sys.argv) == 5 and sys.argv[3] == "--from-log":
            import ast
            rows = [ast.literal_eval(l) for l in open(sys.argv[4]) if l.startswith("(")]
        else:
            rows = tsplib_rows()
        out = "results/bench-peers.md"
        old = open(out).read() if os.path.exists(out) else "# Peers: agvplan and OR-Tools CP-SAT\n"
        open(out, "w").write(with_tsplib(old, tsplib_section(rows)))
        print("wrote " + out)
        return
    only_lex = sys.argv[1:] == ["--only", "lex"]
    out = "results/bench-peers.md"
    old = open(out).read() if os.path.exists(out) else ""
    os.makedirs("target/peers", exist_ok=True)
    subprocess.run([AGV, "osm", "--pbf", "instances/osm/helsinki.osm.pbf", "--highways", "all", "--out",
                    "target/peers/streets.json", "--force"], check=True, capture_output=True)
    with_integer_preferences("target/peers/streets.json", "target/peers/streets-int.json", 1)
    with_integer_preferences("instances/jacksboro.json", "target/peers/terrain-int.json", 1)
    rows = []
    for name, graph in [("terrain (300 nodes)", "target/peers/terrain-int.json"), ("streets (3,779 nodes)", "target/peers/streets-int.json")]:
        _, labels, index, adj = load(graph)
        for k in (10, 20, 30):
            rng = random.Random(1000 + k)
            picks = rng.sample(labels, k + 2)
            s, d, mand = picks[0], picks[1], picks[2:]
            terms_l = [s] + mand + [d]
            terms = [index[t] for t in terms_l]
            t0 = time.time()
            pieces = {}
            for src in set(terms):
                found = pareto_pieces(adj, src)
                pieces[src] = {t: found[t] for t in terms}
            pieces_secs = time.time() - t0
            for eps in (0, 0.1):
                a = agvplan_lex(graph, s, d, mand, eps)
                c = cpsat_lex(terms, pieces, eps, 1000.0)
                rows.append((name, f"lex eps {eps}", k, a, c, pieces_secs))
                print(rows[-1], flush=True)
    write(rows)
    if only_lex and "\n## TSPLIB closed walks" in old:
        section = "## TSPLIB closed walks" + old.split("\n## TSPLIB closed walks", 1)[1]
    else:
        section = tsplib_section(tsplib_rows())
    # Read before opening for writing: that truncates the file.
    lex = open(out).read()
    open(out, "w").write(with_tsplib(lex, section))


def write(rows):
    lines = ["# Peers: agvplan and OR-Tools CP-SAT on the same missions", "",
             "Written by `python3 scripts/bench_peers.py` (one run, this 2-core machine). Lex (distance, then "
             "preference within (1 + eps) of the shortest distance), seeded integer preferences 0..9, seeded "
             "random mandatory sets. agvplan: `solve --objective lex`, the whole process (the default command; "
             "`engine only`: the same with `--lp-bound never`, run right after). CP-SAT "
             "(9.11, 2 workers): our model on the terminals' Pareto pieces (see the script), model building and "
             "both stages; the pieces' search (Python) is listed apart and not counted. Limit 120 s per case "
             "(a CP-SAT status other than OPTIMAL: not proven within it, no answer compared). The machine is "
             "noisy: read the ratios.", "",
             "| graph | case | \\|M\\| | agvplan s | engine only s | agvplan status | CP-SAT s | CP-SAT status | CP-SAT / agvplan | same answer | pieces s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, case, k, a, c, ps in rows:
        # Stage 1 (D*) is compared for eps 0, where it is the lex distance; the lex preference
        # always. A CP-SAT stage that did not finish has no answer to compare.
        proven = c[3] == "OPTIMAL"
        same_p = a[1] is not None and c[1] is not None and abs(a[1] - c[1]) <= 1e-3 * max(1, a[1])
        same_d = case.endswith("eps 0") is False or (a[0] is not None and abs(a[0] - c[0]) <= 1e-6 * a[0] + 0.01)
        same = "yes" if proven and same_p and same_d else ("-" if not proven else "NO")
        ratio = c[2] / a[2] if a[2] > 0 else float("nan")
        # CP-SAT stopped at its limit: the ratio is only a lower bound.
        bound = "" if proven else ">= "
        engine = f"{a[4]:.2f}" if len(a) > 4 else "-"
        lines.append(f"| {name} | {case} | {k} | {a[2]:.2f} | {engine} | {a[3]} | {c[2]:.2f} | {c[3]} | {bound}{ratio:.2f} | {same} | {ps:.2f} |")
    faster = [r for r in rows if r[4][2] < r[3][2] and r[4][3] == "OPTIMAL"]
    lines += ["", f"CP-SAT is faster on {len(faster)} of {len(rows)} cases" + (": " + ", ".join(f"{r[0]} {r[1]} |M|={r[2]}" for r in faster) if faster else "") + "."]
    lines += against_engine([r[3][2] for r in rows if len(r[3]) > 4], [r[3][4] for r in rows if len(r[3]) > 4])
    stamp = markdown_stamp(" ".join(["python3 scripts/bench_peers.py", *sys.argv[1:]]))
    open("results/bench-peers.md", "w").write(stamp + "\n".join(lines) + "\n")
    print("wrote results/bench-peers.md")


if __name__ == "__main__":
    main()
