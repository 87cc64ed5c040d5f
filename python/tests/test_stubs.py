"""The type stubs ship with the package and match the code."""
import ast
import subprocess
import sys
from pathlib import Path

import pointjet as pj
from conftest import REPO


def test_stubs_are_installed_and_current():
    package = Path(pj.__file__).parent
    for name in ("__init__.pyi", "_pointjet.pyi", "py.typed"):
        assert (package / name).exists(), name
    shipped = (package / "__init__.pyi").read_text()
    ast.parse(shipped)
    generated = subprocess.run([sys.executable, str(REPO / "python/tools/make_stubs.py")],
                               check=True, capture_output=True, text=True).stdout
    assert shipped == generated, "run python/tools/make_stubs.py python/pointjet/__init__.pyi"
    for name in ("denoise", "smooth", "enhance", "jets", "read", "write"):
        assert f"def {name}(" in shipped
    assert "sigma_theta: float = 15.0" in shipped
