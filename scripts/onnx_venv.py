"""The virtual environment of the ONNX scripts: scikit-learn, skl2onnx, onnx, onnxruntime,
onnxmltools, XGBoost, LightGBM and PyTorch in
target/onnx-venv. `ensure()` creates it on first use and re-runs the calling script in it;
`ensure(venv, packages)` does the same for another script's environment."""
import os
import subprocess
import sys

VENV = "target/onnx-venv"
PACKAGES = ["scikit-learn==1.5.2", "skl2onnx==1.18.0", "onnx==1.17.0", "onnxruntime==1.19.2", "numpy<2.1",
            "onnxmltools==1.13.0", "xgboost==2.1.3", "lightgbm==4.5.0", "torch==2.5.1", "protobuf==5.29.3"]


def ensure(venv=VENV, packages=PACKAGES):
    # A fixed string hash seed: exporters iterate sets of names (opset imports), and the
    # files they write must not change between runs.
    if sys.prefix == os.path.abspath(venv) and os.environ.get("PYTHONHASHSEED") == "0":
        return
    os.environ["PYTHONHASHSEED"] = "0"
    if sys.prefix == os.path.abspath(venv):
        os.execv(sys.executable, [sys.executable, *sys.argv])
    python = os.path.join(venv, "bin", "python")
    if not os.path.exists(python):
        subprocess.check_call([sys.executable, "-m", "venv", venv])
        subprocess.check_call([os.path.join(venv, "bin", "pip"), "install", "-q", *packages])
    os.execv(python, [python, *sys.argv])
