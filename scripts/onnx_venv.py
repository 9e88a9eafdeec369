"""The virtual environment of the ONNX scripts: scikit-learn, skl2onnx, onnx and onnxruntime in
target/onnx-venv. `ensure()` creates it on first use and re-runs the calling script in it."""
import os
import subprocess
import sys

VENV = "target/onnx-venv"
PACKAGES = ["scikit-learn==1.5.2", "skl2onnx==1.18.0", "onnx==1.17.0", "onnxruntime==1.19.2", "numpy<2.1"]


def ensure():
    if sys.prefix == os.path.abspath(VENV):
        return
    python = os.path.join(VENV, "bin", "python")
    if not os.path.exists(python):
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
        subprocess.check_call([os.path.join(VENV, "bin", "pip"), "install", "-q", *PACKAGES])
    os.execv(python, [python, *sys.argv])
