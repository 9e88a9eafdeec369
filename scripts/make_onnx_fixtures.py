"""Makes tests/fixtures/onnx/: one small model per exporter and kind that agvplan must load, each
with the predictions onnxruntime computes from the exported file on 50 rows.

- skl2onnx: LogisticRegression, MLPClassifier, RandomForestClassifier, ExtraTreesClassifier,
  GradientBoostingClassifier and HistGradientBoostingClassifier, each alone and inside a
  Pipeline with StandardScaler, MinMaxScaler or SimpleImputer, exported with skl2onnx's
  defaults (ZipMap on: the probabilities as a sequence of maps) and with zipmap off; and each
  in a StandardScaler pipeline with double inputs.
- onnxmltools: XGBClassifier and LGBMClassifier (LightGBM with its ZipMap on and off).
- torch.onnx.export: a small network with a sigmoid output [N, 1] (float and double), and one
  with a logit output (`--model-output logit`); and one with an operator agvplan does not
  evaluate itself (HardSwish), which tract runs.

Each model NAME gives NAME.onnx and NAME.csv (the features, then `p_feasible`: onnxruntime's
probability of class 1, "feasible"); manifest.csv lists them (name, exporter, model, features,
input type, reading). Models alternate between the paper's five features and the extended ten.
tests/onnx.rs reproduces every prediction to 1e-5. evaluate-rows.csv holds 2,000 held-out rows
of the dataset and accuracy.csv scikit-learn's accuracy on them for each scikit-learn model
exported with skl2onnx's defaults; `agvplan evaluate` must give the same (tests/onnx.rs).

Run from the repository root: python3 scripts/make_onnx_fixtures.py (it sets up its own
virtual environment in target/onnx-venv on first use). Needs target/default-dataset.csv
(scripts/reproduce.sh writes it). Deterministic: fixed seeds, a fixed slice of the dataset.
"""
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import onnx_venv  # noqa: E402

onnx_venv.ensure()

import numpy as np  # noqa: E402
import onnxruntime as ort  # noqa: E402
from skl2onnx import to_onnx  # noqa: E402
from sklearn.ensemble import (ExtraTreesClassifier, GradientBoostingClassifier,  # noqa: E402
                              HistGradientBoostingClassifier, RandomForestClassifier)
from sklearn.impute import SimpleImputer  # noqa: E402
from sklearn.linear_model import LogisticRegression  # noqa: E402
from sklearn.neural_network import MLPClassifier  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.preprocessing import MinMaxScaler, StandardScaler  # noqa: E402

OUT = "tests/fixtures/onnx"
PAPER = ["rain", "fog", "wind", "max_slope", "distance"]
EXTENDED = PAPER + ["wetness", "vegetation", "exposure", "roughness", "stream"]
all_rows = list(csv.DictReader(open("target/default-dataset.csv")))
rows = all_rows[:3000]
# Held-out rows for `agvplan evaluate`: scikit-learn's accuracy on them is recorded beside.
evaluate_rows = all_rows[3000:5000]
Y = np.array([int(r["label"]) for r in rows])


def features(names):
    return np.array([[float(r[f]) for f in names] for r in rows], dtype=np.float64)


def probe(x, with_missing):
    """50 rows spread over the slice; with_missing blanks a few cells (NaN) for imputers and
    models that route missing values."""
    p = x[:: len(x) // 50][:50].copy()
    if with_missing:
        for i in range(0, 50, 7):
            p[i, i % p.shape[1]] = np.nan
    return p


def feasible_column(session, outputs):
    """onnxruntime's probability of class 1 from the first output that holds probabilities."""
    for meta, value in zip(session.get_outputs(), outputs):
        if meta.type.startswith("seq(map"):
            return np.array([m[1] for m in value], dtype=np.float64)
        if meta.type in ("tensor(float)", "tensor(double)"):
            v = np.asarray(value, dtype=np.float64)
            return v[:, 1] if v.ndim == 2 and v.shape[1] == 2 else v.reshape(-1)
    raise SystemExit("no probability output")


manifest = []
skipped = []
accuracies = []


def save(name, onx_bytes, x_probe, names, exporter, kind, dtype, reading="auto"):
    path = f"{OUT}/{name}.onnx"
    with open(path, "wb") as f:
        f.write(onx_bytes)
    try:
        session = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    except Exception as e:  # an export onnxruntime itself refuses is no fixture
        os.remove(path)
        skipped.append(f"{name}: onnxruntime does not load it ({str(e).splitlines()[0][:160]})")
        return
    feed = x_probe.astype(np.float32 if dtype == "float" else np.float64)
    outputs = session.run(None, {session.get_inputs()[0].name: feed})
    p = feasible_column(session, outputs)
    if reading == "logit":
        p = 1.0 / (1.0 + np.exp(-p))
    with open(f"{OUT}/{name}.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names + ["p_feasible"])
        for row, pi in zip(feed, p):
            w.writerow([repr(float(v)) for v in row] + [repr(float(pi))])
    manifest.append([name, exporter, kind, len(names), dtype, reading])


os.makedirs(OUT, exist_ok=True)
for old in os.listdir(OUT):
    os.remove(os.path.join(OUT, old))  # only what this script wrote lives here

CLASSIFIERS = {
    "logistic": lambda: LogisticRegression(max_iter=1000),
    "mlp": lambda: MLPClassifier(hidden_layer_sizes=(8, 8), max_iter=300, random_state=1),
    "forest": lambda: RandomForestClassifier(n_estimators=5, max_depth=5, random_state=1),
    "extra": lambda: ExtraTreesClassifier(n_estimators=5, max_depth=5, random_state=1),
    "gboost": lambda: GradientBoostingClassifier(n_estimators=8, max_depth=3, random_state=1),
    "histgb": lambda: HistGradientBoostingClassifier(max_iter=8, max_depth=4, random_state=1),
}
PREPROCESSORS = {
    "alone": None,
    "standard": StandardScaler,
    "minmax": MinMaxScaler,
    "imputer": SimpleImputer,
}
k = 0
for clf_name, make in CLASSIFIERS.items():
    for pre_name, pre in PREPROCESSORS.items():
        names = PAPER if k % 2 == 0 else EXTENDED
        k += 1
        x = features(names)
        model = make() if pre is None else make_pipeline(pre(), make())
        model.fit(x.astype(np.float32), Y)
        # Missing cells only where the model routes them: an imputer, or a histogram booster.
        missing = pre_name == "imputer" or clf_name == "histgb"
        p = probe(x, missing).astype(np.float32)
        last = model if pre is None else model.steps[-1][1]
        for zipmap in (True, False):
            options = None if zipmap else {id(last): {"zipmap": False}}
            onx = to_onnx(model, x[:1].astype(np.float32), options=options)
            name = f"skl-{clf_name}-{pre_name}-{'zipmap' if zipmap else 'tensor'}"
            save(name, onx.SerializeToString(), p, names, "skl2onnx",
                 f"{clf_name} {pre_name}", "float")
            if zipmap:
                held = np.array([[float(r[f]) for f in names] for r in evaluate_rows],
                                dtype=np.float32)
                truth = np.array([int(r["label"]) for r in evaluate_rows])
                accuracies.append([name, len(truth), repr(float((model.predict(held) == truth).mean()))])
    # Double inputs: the same classifier behind a StandardScaler, fitted on doubles.
    names = PAPER
    x = features(names)
    model = make_pipeline(StandardScaler(), make()).fit(x, Y)
    onx = to_onnx(model, x[:1], options={id(model.steps[-1][1]): {"zipmap": False}})
    save(f"skl-{clf_name}-standard-double", onx.SerializeToString(),
         probe(x, clf_name == "histgb"), names, "skl2onnx", f"{clf_name} standard", "double")

# A regressor of the label (TreeEnsembleRegressor, an [N, 1] probability) and a row
# normaliser (Normalizer) before a logistic regression.
from sklearn.ensemble import RandomForestRegressor  # noqa: E402
from sklearn.preprocessing import Normalizer  # noqa: E402

x = features(EXTENDED).astype(np.float32)
model = RandomForestRegressor(n_estimators=5, max_depth=5, random_state=1).fit(x, Y)
save("skl-forest-regressor", to_onnx(model, x[:1]).SerializeToString(), probe(x, False),
     EXTENDED, "skl2onnx", "forest regressor", "float")
x = features(PAPER).astype(np.float32)
model = make_pipeline(Normalizer(), LogisticRegression(max_iter=1000)).fit(x, Y)
save("skl-logistic-normalizer-zipmap", to_onnx(model, x[:1]).SerializeToString(), probe(x, False),
     PAPER, "skl2onnx", "logistic normalizer", "float")

# XGBoost and LightGBM through onnxmltools.
import lightgbm  # noqa: E402
import onnxmltools  # noqa: E402
import xgboost  # noqa: E402
from onnxmltools.convert.common.data_types import FloatTensorType  # noqa: E402

x = features(PAPER).astype(np.float32)
xgb = xgboost.XGBClassifier(n_estimators=8, max_depth=3, random_state=1).fit(x, Y)
onx = onnxmltools.convert_xgboost(xgb, initial_types=[("input", FloatTensorType([None, 5]))],
                                    name="xgboost")
save("xgboost", onx.SerializeToString(), probe(x, True), PAPER, "onnxmltools", "xgboost", "float")
x = features(EXTENDED).astype(np.float32)
lgb = lightgbm.LGBMClassifier(n_estimators=8, num_leaves=8, random_state=1, verbose=-1).fit(x, Y)
for zipmap in (True, False):
    onx = onnxmltools.convert_lightgbm(lgb, initial_types=[("input", FloatTensorType([None, 10]))],
                                       zipmap=zipmap, name="lightgbm")
    save(f"lightgbm-{'zipmap' if zipmap else 'tensor'}", onx.SerializeToString(),
         probe(x, True), EXTENDED, "onnxmltools", "lightgbm", "float")

# PyTorch: sigmoid output [N, 1] (float, double), logits, and an operator tract runs.
import torch  # noqa: E402

torch.manual_seed(1)


class Net(torch.nn.Module):
    def __init__(self, width, activation, sigmoid):
        super().__init__()
        self.layers = torch.nn.Sequential(
            torch.nn.Linear(width, 16), activation(), torch.nn.Linear(16, 16), activation(),
            torch.nn.Linear(16, 1))
        self.sigmoid = sigmoid

    def forward(self, x):
        z = self.layers(x)
        return torch.sigmoid(z) if self.sigmoid else z


def torch_fixture(name, names, activation, sigmoid, dtype):
    x = features(names)
    mean, std = x.mean(0), x.std(0)
    net = Net(len(names), activation, sigmoid)
    with torch.no_grad():  # standardisation folded into the first layer: the net sees raw features
        w = net.layers[0].weight
        net.layers[0].bias -= (w * torch.tensor(mean / std, dtype=torch.float32)).sum(1)
        w /= torch.tensor(std, dtype=torch.float32)
    if dtype == "double":
        net = net.double()
    sample = torch.zeros((1, len(names)), dtype=torch.float64 if dtype == "double" else torch.float32)
    path = f"{OUT}/{name}.onnx"
    torch.onnx.export(net, sample, path, input_names=["x"], output_names=["p"],
                      dynamic_axes={"x": {0: "N"}, "p": {0: "N"}}, opset_version=17)
    save(name, open(path, "rb").read(), probe(x, False), names, "torch", "network", dtype,
         "auto" if sigmoid else "logit")


torch_fixture("torch-sigmoid", PAPER, torch.nn.ReLU, True, "float")
torch_fixture("torch-sigmoid-double", EXTENDED, torch.nn.ReLU, True, "double")
torch_fixture("torch-logit", PAPER, torch.nn.ReLU, False, "float")
torch_fixture("torch-hardswish", PAPER, torch.nn.Hardswish, True, "float")

with open(f"{OUT}/evaluate-rows.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(evaluate_rows[0].keys()))
    w.writeheader()
    w.writerows(evaluate_rows)
with open(f"{OUT}/accuracy.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["name", "rows", "accuracy"])
    w.writerows(accuracies)
with open(f"{OUT}/manifest.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["name", "exporter", "model", "features", "input", "reading"])
    w.writerows(manifest)
print(f"wrote {len(manifest)} fixtures to {OUT}/")
for line in skipped:
    print("skipped", line)
