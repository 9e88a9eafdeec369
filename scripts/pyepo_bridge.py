#!/usr/bin/env python3
"""PyEPO's SPO+ on agvplan's budget decision, beside agvplan's own SPO+ (issue 41): writes
results/bench-pyepo.md.

    python3 scripts/pyepo_bridge.py [--epochs 10] [--out results/bench-pyepo.md]

Sets up its own virtual environment (target/pyepo-venv: torch 2.5.1, pyepo 2.2.7, numpy, and
the agvplan package built from this tree by pip), then runs inside it.

The rows: `agvplan decisions --decision-graph instances/jacksboro.json` (the same-map decision
instances, 50 a weather group, seed 100: the rows `agvplan train --loss spo+ --decision-graph
instances/jacksboro.json` trains on). The model: logistic regression on the paper's five
features, `c_hat = 1 - sigmoid(w . x + b)`, started from the BCE twin
(results/model-logistic.json) as agvplan's own SPO+ is. PyEPO's `SPOPlus` needs one optModel
a mission (its feasible set is fixed per model), so each instance gets its own
`agvplan.pyepo.AgvplanModel`; SGD with momentum 0.9, learning rate 3e-4, batches of 16, for
`--epochs` epochs (agvplan's fit kept epoch 10), no early stopping. Every figure is measured on
all the rows (in-sample for both learners): normalised regret `sum(c . w(c_hat) - c . w*(c)) /
sum(c . w*(c))` under the observed costs, training time, and the time a decision takes: PyEPO's
calls of `optModel.solve` one at a time, and agvplan's `solve_many` over the same decisions on
every core.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
VENV = REPO / "target" / "pyepo-venv"
PACKAGES = ["torch==2.5.1", "pyepo==2.2.7", "numpy"]
BINARY = REPO / "target" / "release" / "agvplan"


def ensure_venv():
    """Re-runs this script inside target/pyepo-venv (creating it on first use)."""
    if sys.prefix == str(VENV):
        return
    python = VENV / "bin" / "python"
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "--quiet", *PACKAGES], check=True)
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", str(REPO)], check=True)
    os.execv(str(python), [str(python), *sys.argv])


def load_rows(path):
    """The decision instances of the .npz (format: src/learn/decision_data.rs)."""
    import numpy as np

    z = np.load(path)
    offsets, ends, attributes = z["map_edge_offsets"], z["edge_endpoints"], z["edge_attributes"]
    observed, mand, mand_off = z["observed_costs"], z["mandatory"], z["mandatory_offsets"]
    maps, rows, at = [], [], 0
    for k in range(len(z["map_nodes"])):
        lo, hi = offsets[k], offsets[k + 1]
        maps.append((ends[lo:hi], attributes[lo:hi]))
    import agvplan

    graphs = [agvplan.Graph.from_edges([str(u) for u in e[:, 0]], [str(v) for v in e[:, 1]],
                                       np.ascontiguousarray(a[:, 1], dtype=np.float64)) for e, a in maps]
    for i in range(len(z["instance_map"])):
        k = int(z["instance_map"][i])
        edges, attrs = maps[k]
        n_edges = len(edges)
        weather = z["weather"][i].astype(float)
        features = np.column_stack([np.tile(weather, (n_edges, 1)), attrs[:, 0], attrs[:, 1]])
        rows.append({
            "graph": graphs[k],
            "start": str(int(z["start"][i])),
            "end": str(int(z["end"][i])),
            "mandatory": [str(int(v)) for v in mand[mand_off[i]:mand_off[i + 1]]],
            "features": features,
            "costs": observed[at:at + n_edges],
        })
        at += n_edges
    return rows


def costs_of(model, features):
    """`1 - sigmoid(w . x_std + b)` of a logistic model file's `model` object."""
    import numpy as np

    s = model["standardizer"]
    x = (features - np.array(s["mean"])) / np.array(s["std"])
    return 1.0 - 1.0 / (1.0 + np.exp(-(x @ np.array(model["weights"]) + model["intercept"])))


def regret(rows, models, predicted):
    """Normalised regret of the decisions at the `predicted` costs, under the observed ones."""
    lost = best = 0.0
    for row, model, c_hat in zip(rows, models, predicted):
        model.setObj(c_hat)
        w, _ = model.solve()
        model.setObj(row["costs"])
        w_star, z_star = model.solve()
        lost += float(row["costs"] @ w) - z_star
        best += z_star
    return lost / best


def train_pyepo(rows, models, start, epochs, batch):
    """PyEPO's SPO+ from the logistic model `start`; the fitted model (as a file's `model`),
    the seconds it took and the seconds spent in optModel.solve."""
    import numpy as np
    import torch
    from pyepo.func import SPOPlus

    torch.manual_seed(1)
    s = start["standardizer"]
    xs = [torch.tensor((r["features"] - np.array(s["mean"])) / np.array(s["std"])) for r in rows]
    weights = torch.tensor(start["weights"], dtype=torch.float64, requires_grad=True)
    intercept = torch.tensor(start["intercept"], dtype=torch.float64, requires_grad=True)
    optimiser = torch.optim.SGD([weights, intercept], lr=3e-4, momentum=0.9)
    losses = [SPOPlus(m, processes=1) for m in models]
    truths = []
    for row, model in zip(rows, models):
        model.setObj(row["costs"])
        w, z = model.solve()
        truths.append((torch.tensor(row["costs"])[None], torch.tensor(w)[None], torch.tensor([[z]])))
    order = np.random.default_rng(1)
    started = time.perf_counter()
    for _ in range(epochs):
        for chunk in np.array_split(order.permutation(len(rows)), max(1, len(rows) // batch)):
            optimiser.zero_grad()
            loss = 0.0
            for i in chunk:
                c_hat = 1.0 - torch.sigmoid(xs[i] @ weights + intercept)
                c, w, z = truths[i]
                loss = loss + losses[i](c_hat[None], c, w, z)
            (loss / len(chunk)).backward()
            optimiser.step()
    seconds = time.perf_counter() - started
    fitted = dict(start, weights=weights.detach().tolist(), intercept=float(intercept.detach()))
    return fitted, seconds


def time_decisions(rows, models, predicted):
    """Seconds a decision: PyEPO's way (optModel.solve one at a time) and agvplan's
    solve_many (one graph a call, every core)."""
    import agvplan

    started = time.perf_counter()
    for model, c_hat in zip(models, predicted):
        model.setObj(c_hat)
        model.solve()
    one_by_one = (time.perf_counter() - started) / len(rows)
    started = time.perf_counter()
    by_graph = {}
    for row, c_hat in zip(rows, predicted):
        by_graph.setdefault(id(row["graph"]), (row["graph"], [], []))
        _, missions, costs = by_graph[id(row["graph"])]
        missions.append((row["start"], row["end"], row["mandatory"]))
        costs.append(c_hat)
    import numpy as np

    for graph, missions, costs in by_graph.values():
        agvplan.solve_many(graph, missions, np.array(costs), objective="lex", eps=0.3, return_edges=True)
    many = (time.perf_counter() - started) / len(rows)
    return one_by_one, many


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=10)
    parser.add_argument("--out", default=str(REPO / "results" / "bench-pyepo.md"))
    args = parser.parse_args()
    ensure_venv()
    from agvplan.pyepo import AgvplanModel

    work = REPO / "target" / "pyepo"
    work.mkdir(parents=True, exist_ok=True)
    npz = work / "decisions.npz"
    subprocess.run([str(BINARY), "decisions", "--decision-graph", str(REPO / "instances" / "jacksboro.json"),
                    "--out", str(npz), "--force"], check=True, stdout=subprocess.DEVNULL)
    rows = load_rows(npz)
    models = [AgvplanModel(r["graph"], r["start"], r["end"], r["mandatory"], eps=0.3) for r in rows]
    read = lambda name: json.loads((REPO / "results" / name).read_text())
    twin, native = read("model-logistic.json"), read("model-logistic-spo.json")
    fitted, seconds = train_pyepo(rows, models, twin["model"], args.epochs, batch=16)
    native_metrics = read("metrics-logistic-spo.json")
    table = []
    for name, model, train_s in [("LR (BCE, the start of both)", twin["model"], None),
                                 ("LR-SPO+, agvplan's own (results/model-logistic-spo.json)", native["model"],
                                  native_metrics.get("train_seconds")),
                                 (f"LR-SPO+, PyEPO's SPOPlus on agvplan.pyepo ({args.epochs} epochs)", fitted, seconds)]:
        predicted = [costs_of(model, r["features"]) for r in rows]
        table.append((name, regret(rows, models, predicted), train_s))
    predicted = [costs_of(twin["model"], r["features"]) for r in rows]
    one_by_one, many = time_decisions(rows, models, predicted)
    sys.path.insert(0, str(REPO / "scripts"))
    from provenance import markdown_stamp

    lines = [
        markdown_stamp("python3 scripts/pyepo_bridge.py").rstrip("\n"),
        "# PyEPO's SPO+ on agvplan's decision",
        "",
        f"Written by `python3 scripts/pyepo_bridge.py` (one run, this machine): {len(rows)} same-map decision "
        "instances (`agvplan decisions --decision-graph instances/jacksboro.json`), the budget decision at +30 %, "
        "logistic regression on the paper's features from its BCE twin. Normalised regret "
        "`sum(c . w(c_hat) - c . w*(c)) / sum(c . w*(c))` under the observed costs `c` (so against the decision "
        "in hindsight of each instance's simulated outcomes, which no prediction reaches), on all the rows: "
        "in-sample for both fits. agvplan's own fit (`agvplan train --loss spo+`) kept its best validation "
        f"epoch, and its time includes fitting the BCE twin; PyEPO's runs {args.epochs} epochs with no early "
        "stopping (SGD, momentum 0.9, step 3e-4, batches of 16, as agvplan's).",
        "",
        "| learner | normalised regret | training s |",
        "|---|---|---|",
    ]
    for name, r, s in table:
        lines.append(f"| {name} | {100 * r:.1f} % | {'-' if s is None else f'{s:.1f}'} |")
    lines += [
        "",
        f"A decision at the BCE twin's costs: {1e3 * one_by_one:.2f} ms through `optModel.solve` one at a "
        f"time (PyEPO's calls; {1 / one_by_one:.0f} a second), {1e3 * many:.2f} ms a decision through "
        f"`agvplan.solve_many(..., return_edges=True)` on every core ({1 / many:.0f} a second). Both go through "
        "`agvplan.solve` (lex, eps 0.3: three exact stages and the validator), not the training loop's own "
        "decision (`agvplan bench decisions`, results/bench-decisions.md).",
        "",
    ]
    pathlib.Path(args.out).write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
