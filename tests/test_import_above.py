"""`import icelab` in the folder above a clone named icelab loads the clone's package (the clone's folder would
otherwise be an empty namespace package: AttributeError on icelab.compose)."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_icelab_from_the_folder_above_the_clone(tmp_path):
    (tmp_path / "icelab").symlink_to(ROOT, target_is_directory=True)  # a clone named icelab
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    code = "import icelab, icelab.store.naming as n; print(icelab.__file__); print(n.__file__); print(icelab.compose)"
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    pkg, sub, compose = out.stdout.splitlines()
    assert Path(pkg) == ROOT / "icelab" / "__init__.py" and Path(sub) == ROOT / "icelab" / "store" / "naming.py"
    assert compose.startswith("<function compose")


def test_the_clone_folder_imported_under_another_name_does_nothing():
    import importlib.util

    spec = importlib.util.spec_from_file_location("some_clone", ROOT / "__init__.py")
    module = importlib.util.module_from_spec(spec)
    before = sys.modules.get("icelab")
    spec.loader.exec_module(module)
    assert sys.modules.get("icelab") is before and not hasattr(module, "_module")
