"""Bring your own learner, end to end: train a scikit-learn neural network on agvplan's dataset
(the extended features), export it to ONNX with skl2onnx, and compare it in the experiment
with agvplan's own network: `agvplan experiment --learner ...`. Results go to results/byo/.

Run from the repository root after scripts/reproduce.sh (which writes the dataset):
    python3 scripts/byo_learner.py
It sets up its own virtual environment in target/onnx-venv on first use.
"""
import csv
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import onnx_venv  # noqa: E402

onnx_venv.ensure()

import numpy as np  # noqa: E402
from skl2onnx import to_onnx  # noqa: E402
from sklearn.neural_network import MLPClassifier  # noqa: E402
from sklearn.preprocessing import StandardScaler  # noqa: E402

# The extended features, in agvplan's documented order (`agvplan features` writes the same).
FEATURES = ["rain", "fog", "wind", "max_slope", "distance",
            "wetness", "vegetation", "exposure", "roughness", "stream"]
rows = list(csv.DictReader(open("target/default-dataset.csv")))
# agvplan splits by mission (70/15/15); train on the missions agvplan trains on.
missions = sorted({int(r["mission"]) for r in rows})
train_missions = set(missions[: int(0.7 * len(missions))])
train = [r for r in rows if int(r["mission"]) in train_missions]
test = [r for r in rows if int(r["mission"]) not in train_missions]
x = lambda rs: np.array([[float(r[f]) for f in FEATURES] for r in rs], dtype=np.float32)
y = lambda rs: np.array([int(r["label"]) for r in rs])
scaler = StandardScaler().fit(x(train))
model = MLPClassifier(hidden_layer_sizes=(64, 64), early_stopping=True, random_state=1,
                      max_iter=200).fit(scaler.transform(x(train)), y(train))
# Fold the standardisation into the first layer, so the exported graph is plain tensor ops
# (tract does not run the ai.onnx.ml Scaler): W' = W / std per input, b' = b - (mean / std) W.
model.coefs_[0] = model.coefs_[0] / scaler.scale_[:, None]
model.intercepts_[0] = model.intercepts_[0] - (scaler.mean_ / scaler.scale_) @ (model.coefs_[0] * scaler.scale_[:, None])
accuracy = float((model.predict(x(test)) == y(test)).mean())
os.makedirs("results/byo", exist_ok=True)
onx = to_onnx(model, x(train)[:1], options={id(model): {"zipmap": False}}, target_opset=15)
with open("results/byo/sknet-extended.onnx", "wb") as f:
    f.write(onx.SerializeToString())
print(f"scikit-learn network: held-out accuracy {accuracy:.4f} on {len(test)} rows")

agvplan = "target/release/agvplan"
subprocess.check_call([agvplan, "evaluate", "--model", "results/byo/sknet-extended.onnx",
                       "--data", "target/default-dataset.csv"],
                      stdout=open("results/byo/sknet-evaluate.json", "w"))
subprocess.check_call([agvplan, "experiment", "--quiet", "--force", "--out-dir", "results/byo",
                       "--learner", "NN=results/model-mlp.json",
                       "--learner", "NN-ext=results/model-mlp-extended.json",
                       "--learner", "SK-ext=results/byo/sknet-extended.onnx"])
with open("results/byo/README.md", "w") as f:
    f.write("# Bring your own learner: a scikit-learn network\n\n"
            "Made by `scripts/byo_learner.py`: a scikit-learn network (standard scaler, then an "
            "MLPClassifier with two hidden layers of 64, early stopping, seed 1) trained on the "
            "extended features of the default dataset's training missions, exported to ONNX "
            "(`sknet-extended.onnx`), scored with `agvplan evaluate` (`sknet-evaluate.json`, "
            f"every row; held-out accuracy {accuracy:.4f}) and compared with agvplan's networks "
            "by `agvplan experiment --learner NN=... --learner NN-ext=... --learner SK-ext=...`: "
            "`table1.md`, `table2.md`, `probes.md`, `tradeoff.md` and `tradeoff-*.svg/png` here.\n")
print("wrote results/byo/")
