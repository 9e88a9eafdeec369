"""Makes tests/fixtures/logistic.onnx: a scikit-learn logistic regression on a small slice of
agvplan's default dataset (the paper's five features), exported with skl2onnx, and
tests/fixtures/logistic-predictions.csv: the features and the probability of class 1
("feasible") that onnxruntime computes from the exported file. agvplan must reproduce these to
1e-6 (tests/onnx.rs).

Run from the repository root: python3 scripts/make_onnx_fixture.py (it sets up its own virtual
environment in target/onnx-venv on first use). Needs target/default-dataset.csv
(scripts/reproduce.sh writes it).
"""
import csv
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import onnx_venv  # noqa: E402

onnx_venv.ensure()

import numpy as np  # noqa: E402
import onnxruntime as ort  # noqa: E402
from skl2onnx import to_onnx  # noqa: E402
from sklearn.linear_model import LogisticRegression  # noqa: E402

FEATURES = ["rain", "fog", "wind", "max_slope", "distance"]
rows = list(csv.DictReader(open("target/default-dataset.csv")))[:4000]
x = np.array([[float(r[f]) for f in FEATURES] for r in rows], dtype=np.float32)
y = np.array([int(r["label"]) for r in rows])
model = LogisticRegression(max_iter=1000).fit(x, y)
onx = to_onnx(model, x[:1], options={id(model): {"zipmap": False}}, target_opset=15)
os.makedirs("tests/fixtures", exist_ok=True)
with open("tests/fixtures/logistic.onnx", "wb") as f:
    f.write(onx.SerializeToString())
probe = x[:: len(x) // 50][:50]
session = ort.InferenceSession("tests/fixtures/logistic.onnx", providers=["CPUExecutionProvider"])
names = [o.name for o in session.get_outputs()]
outputs = session.run(None, {session.get_inputs()[0].name: probe})
probabilities = outputs[names.index("probabilities")]
with open("tests/fixtures/logistic-predictions.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(FEATURES + ["p_feasible"])
    for row, p in zip(probe, probabilities[:, 1]):
        w.writerow([repr(float(v)) for v in row] + [repr(float(p))])
print("wrote tests/fixtures/logistic.onnx and logistic-predictions.csv;",
      "outputs", names, "shapes", [o.shape for o in outputs])
