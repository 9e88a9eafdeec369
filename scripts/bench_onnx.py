"""ONNX prediction speed, agvplan beside onnxruntime, in one run: trains the models users bring
(a 300-tree random forest, gradient boosting, a StandardScaler + MLP pipeline) on the default
dataset's training missions, exports them with skl2onnx (zipmap off, so both runtimes return
the same tensor), times onnxruntime (one thread, prediction only, median of 20 runs after a
warm-up) on the default graph's edge features and on the dataset's rows, then runs
`agvplan bench predict` on the same files, which writes results/bench-predict.md with
onnxruntime's times beside agvplan's (and agvplan's own models' rows).

Run from the repository root after scripts/reproduce.sh (the dataset, the shipped models and
the release binary):
    python3 scripts/bench_onnx.py
It sets up its own virtual environment in target/onnx-venv on first use.
"""
import csv
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import onnx_venv  # noqa: E402

onnx_venv.ensure()

import numpy as np  # noqa: E402
import onnxruntime as ort  # noqa: E402
from skl2onnx import to_onnx  # noqa: E402
from sklearn.ensemble import GradientBoostingClassifier, RandomForestClassifier  # noqa: E402
from sklearn.neural_network import MLPClassifier  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.preprocessing import StandardScaler  # noqa: E402

AGVPLAN = "target/release/agvplan"
OUT = "target/onnx-bench"
PAPER = ["rain", "fog", "wind", "max_slope", "distance"]
WEATHER = "6,4,3"  # the weather of `agvplan bench predict`
os.makedirs(OUT, exist_ok=True)

rows = list(csv.DictReader(open("target/default-dataset.csv")))
missions = sorted({int(r["mission"]) for r in rows})
train_missions = set(missions[: int(0.7 * len(missions))])
train = [r for r in rows if int(r["mission"]) in train_missions]
matrix = lambda rs, names: np.array([[float(r[f]) for f in names] for r in rs], dtype=np.float32)
x_train, y_train = matrix(train, PAPER), np.array([int(r["label"]) for r in train])
x_dataset = matrix(rows, PAPER)

# The default graph's edges in the bench's weather, as agvplan computes their features.
edges_csv = f"{OUT}/default-graph-features.csv"
subprocess.check_call([AGVPLAN, "features", "--graph", "instances/jacksboro.json",
                       "--weather", WEATHER, "--out", edges_csv, "--force"])
x_graph = matrix(list(csv.DictReader(open(edges_csv))), PAPER)

MODELS = {
    "forest-300.onnx": RandomForestClassifier(n_estimators=300, min_samples_leaf=20,
                                              random_state=1, n_jobs=2),
    "gboost.onnx": GradientBoostingClassifier(random_state=1),
    "mlp-pipeline.onnx": make_pipeline(StandardScaler(), MLPClassifier(
        hidden_layer_sizes=(64, 64), early_stopping=True, random_state=1, max_iter=200)),
}
options = ort.SessionOptions()
options.intra_op_num_threads = 1
options.inter_op_num_threads = 1
options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
times = []
for name, model in MODELS.items():
    model.fit(x_train, y_train)
    last = model.steps[-1][1] if hasattr(model, "steps") else model
    onx = to_onnx(model, x_train[:1], options={id(last): {"zipmap": False}})
    path = f"{OUT}/{name}"
    with open(path, "wb") as f:
        f.write(onx.SerializeToString())
    session = ort.InferenceSession(path, options, providers=["CPUExecutionProvider"])
    feed = session.get_inputs()[0].name
    for case, x, runs in (("default-graph", x_graph, 50), ("dataset", x_dataset, 20)):
        session.run(None, {feed: x})
        samples = []
        for _ in range(runs):
            t = time.perf_counter()
            session.run(None, {feed: x})
            samples.append(time.perf_counter() - t)
        seconds = float(np.median(samples))
        times.append([name, case, len(x), repr(seconds)])
        print(f"onnxruntime {name} {case}: {len(x)} rows, {seconds * 1e3:.3f} ms")
with open(f"{OUT}/onnxruntime.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["model", "case", "rows", "seconds"])
    w.writerows(times)

command = [AGVPLAN, "bench", "predict",
           "--model", "results/model-mlp.json", "--model", "results/model-forest.json",
           "--model", "results/model-forest-extended.json"]
for name in MODELS:
    command += ["--model", f"{OUT}/{name}"]
command += ["--data", "target/default-dataset.csv", "--peer-times", f"{OUT}/onnxruntime.csv",
            "--out", "results/bench-predict.md"]
subprocess.check_call(command)
