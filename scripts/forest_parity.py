#!/usr/bin/env python3
"""agvplan's forest against scikit-learn's RandomForestClassifier with the same settings on the
same rows: `agvplan train --model forest` on a dataset writes its split (--split-out); this
script fits scikit-learn on the same training rows and scores both on the same validation and
test rows. Its own virtual environment (target/forest-venv). Writes results/forest-parity.md.

    python3 scripts/forest_parity.py [--data target/default-dataset.csv] [--features paper]
"""
import argparse
import csv
import os
import subprocess
import time

import onnx_venv  # noqa: E402  (its ensure() serves any script's environment)
from provenance import markdown_stamp  # noqa: E402

VENV = "target/forest-venv"
PACKAGES = ["scikit-learn==1.5.2", "numpy<2.1"]


PAPER = ["rain", "fog", "wind", "max_slope", "distance"]
EXTENDED = PAPER + ["wetness", "vegetation", "exposure", "roughness", "stream"]


def main():
    onnx_venv.ensure(VENV, PACKAGES)
    import numpy as np
    from sklearn.ensemble import RandomForestClassifier

    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default="target/default-dataset.csv")
    ap.add_argument("--agvplan", default="target/release/agvplan")
    ap.add_argument("--trees", type=int, default=100)
    ap.add_argument("--min-samples-leaf", type=int, default=20)
    ap.add_argument("--out", default="results/forest-parity.md")
    args = ap.parse_args()
    os.makedirs("target/forest-parity", exist_ok=True)
    with open(args.data) as f:
        rows = list(csv.DictReader(f))
    lines = [
        "# The forest against scikit-learn",
        "",
        f"`scripts/forest_parity.py` on `{args.data}` ({len(rows)} rows): agvplan's forest "
        f"(`agvplan train --model forest --trees {args.trees} --min-samples-leaf "
        f"{args.min_samples_leaf}`) and scikit-learn's `RandomForestClassifier(n_estimators="
        f"{args.trees}, min_samples_leaf={args.min_samples_leaf}, max_features='sqrt', "
        "random_state=1)` fitted on the same training rows (agvplan's split by mission, "
        "written by `--split-out`) and scored on the same validation and test rows. "
        "Accuracies at the 0.5 threshold; times of training, one process.",
        "",
        "| features | agvplan validation | scikit-learn validation | agvplan test | scikit-learn test | difference (test, points) | agvplan training (s) | scikit-learn training (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for features, names in [("paper", PAPER), ("extended", EXTENDED)]:
        model = f"target/forest-parity/forest-{features}.json"
        split = f"target/forest-parity/split-{features}.csv"
        metrics = f"target/forest-parity/metrics-{features}.json"
        subprocess.check_call([
            args.agvplan, "train", "--quiet", "--model", "forest", "--features", features,
            "--data", args.data, "--trees", str(args.trees),
            "--min-samples-leaf", str(args.min_samples_leaf), "--out", model,
            "--metrics", metrics, "--split-out", split, "--force",
        ])
        import json
        m = json.load(open(metrics))
        with open(split) as f:
            part = {int(r["row"]): r["split"] for r in csv.DictReader(f)}
        x = np.array([[float(r[n]) for n in names] for r in rows])
        y = np.array([int(r["label"]) for r in rows])
        idx = {s: np.array([i for i in range(len(rows)) if part[i] == s]) for s in ["train", "validation", "test"]}
        started = time.perf_counter()
        rf = RandomForestClassifier(
            n_estimators=args.trees, min_samples_leaf=args.min_samples_leaf,
            max_features="sqrt", random_state=1, n_jobs=2,
        ).fit(x[idx["train"]], y[idx["train"]])
        sk_seconds = time.perf_counter() - started
        acc = {s: float((rf.predict(x[idx[s]]) == y[idx[s]]).mean()) for s in ["validation", "test"]}
        a_val, a_test = m["validation"]["accuracy"], m["test"]["accuracy"]
        lines.append(
            f"| {features} | {a_val:.4f} | {acc['validation']:.4f} | {a_test:.4f} | "
            f"{acc['test']:.4f} | {100 * (a_test - acc['test']):+.2f} | "
            f"{m['train_seconds']:.2f} | {sk_seconds:.2f} |"
        )
        print(lines[-1])
    with open(args.out, "w") as f:
        f.write(markdown_stamp("python3 scripts/forest_parity.py") + "\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
