"""Bring your own learner, end to end, with plain scikit-learn: a StandardScaler + MLPClassifier
pipeline and a random forest, trained on the extended features of the new-map protocol's data
(the eight training maps), exported to ONNX with skl2onnx's defaults (no hand folding, ZipMap
on), scored by `agvplan evaluate` on the default map's dataset (a map they never saw; the
accuracy must equal scikit-learn's own on the same rows, to 0.1 point), and compared in the
experiment with agvplan's networks of the same protocol: `agvplan experiment --learner ...`.
Results go to results/byo/.

Run from the repository root after scripts/reproduce.sh (which writes both datasets, the
models and the release binary):
    python3 scripts/byo_learner.py
It sets up its own virtual environment in target/onnx-venv on first use.
"""
import csv
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import onnx_venv  # noqa: E402
from provenance import json_stamped, markdown_stamp  # noqa: E402

onnx_venv.ensure()

import numpy as np  # noqa: E402
from skl2onnx import to_onnx  # noqa: E402
from sklearn.ensemble import RandomForestClassifier  # noqa: E402
from sklearn.neural_network import MLPClassifier  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.preprocessing import StandardScaler  # noqa: E402

AGVPLAN = "target/release/agvplan"
OUT = "results/byo"
MODELS = "target/byo"  # the ONNX files (the forest is 14 MB): rebuilt by this script, not committed
# The extended features, in agvplan's documented order (`agvplan features` writes the same).
FEATURES = ["rain", "fog", "wind", "max_slope", "distance",
            "wetness", "vegetation", "exposure", "roughness", "stream"]
load = lambda path: list(csv.DictReader(open(path)))
x = lambda rs: np.array([[float(r[f]) for f in FEATURES] for r in rs], dtype=np.float32)
y = lambda rs: np.array([int(r["label"]) for r in rs])
train = load("target/new-map-dataset.csv")
unseen = load("target/default-dataset.csv")
os.makedirs(OUT, exist_ok=True)
os.makedirs(MODELS, exist_ok=True)
for old in ("sknet-extended.onnx", "sknet-evaluate.json"):  # the previous recipe's files
    if os.path.exists(os.path.join(OUT, old)):
        os.remove(os.path.join(OUT, old))

LEARNERS = {
    "sk-mlp-extended": make_pipeline(StandardScaler(), MLPClassifier(
        hidden_layer_sizes=(64, 64), early_stopping=True, random_state=1, max_iter=200)),
    "sk-forest-extended": RandomForestClassifier(n_estimators=300, min_samples_leaf=20,
                                                 random_state=1, n_jobs=2),
}
summary = []
for name, model in LEARNERS.items():
    model.fit(x(train), y(train))
    path = f"{MODELS}/{name}.onnx"
    with open(path, "wb") as f:
        f.write(to_onnx(model, x(train)[:1]).SerializeToString())  # skl2onnx's defaults
    theirs = float((model.predict(x(unseen)) == y(unseen)).mean())
    scores = subprocess.run([AGVPLAN, "evaluate", "--model", path, "--data",
                             "target/default-dataset.csv"], check=True, capture_output=True,
                            text=True).stdout
    with open(f"{OUT}/{name}-evaluate.json", "w") as f:
        f.write(json_stamped("agvplan evaluate", scores))
    ours = json.loads(scores)["accuracy"]
    print(f"{name}: scikit-learn accuracy {theirs:.4f}, agvplan evaluate {ours:.4f} "
          f"on {len(unseen)} rows of the default map")
    if abs(ours - theirs) > 0.001:
        sys.exit(f"{name}: agvplan's accuracy {ours} differs from scikit-learn's {theirs}")
    summary.append((name, theirs, ours))

subprocess.check_call([AGVPLAN, "experiment", "--quiet", "--force", "--out-dir", OUT,
                       "--learner", "NN=results/new-map/model-mlp.json",
                       "--learner", "NN-ext=results/new-map/model-mlp-extended.json",
                       "--learner", f"SK-MLP-ext={MODELS}/sk-mlp-extended.onnx",
                       "--learner", f"SK-forest-ext={MODELS}/sk-forest-extended.onnx"])
with open(f"{OUT}/README.md", "w") as f:
    f.write(markdown_stamp("python3 scripts/byo_learner.py"))
    f.write("# Bring your own learner: scikit-learn, plain\n\n"
            "Made by `scripts/byo_learner.py`. Two scikit-learn learners, exactly as a user writes "
            "them: `make_pipeline(StandardScaler(), MLPClassifier((64, 64), early_stopping=True))` "
            "and `RandomForestClassifier(300 trees, min_samples_leaf=20)`, trained on the extended "
            "features of the new-map protocol's data (the eight training maps, "
            "`agvplan simulate --training-maps`), exported with skl2onnx's defaults "
            "(`to_onnx(model, X)`, ZipMap on; the files go to `target/byo/`, the forest's is "
            "14 MB) and run by agvplan's own ONNX evaluation.\n\n"
            "Protocol: new map. The learners never saw the default map; the experiment plans on "
            "it and compares them with agvplan's networks trained on the same eight maps "
            "(`results/new-map/model-mlp*.json`).\n\n"
            "| learner | scikit-learn accuracy | `agvplan evaluate` accuracy | rows |\n|---|---|---|---|\n")
    for name, theirs, ours in summary:
        f.write(f"| {name} | {theirs:.4f} | {ours:.4f} | {len(unseen)} |\n")
    f.write("\nThe rows are the default map's dataset (`target/default-dataset.csv`), every row. "
            "`*-evaluate.json` hold agvplan's full scores; `table1.md`, `table2.md`, `probes.md`, "
            "`tradeoff.md` and `tradeoff-*.svg/png` the experiment "
            "(`agvplan experiment --learner NN=... --learner NN-ext=... --learner SK-MLP-ext=... "
            "--learner SK-forest-ext=...`).\n")
print(f"wrote {OUT}/")
