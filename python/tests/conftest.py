"""Shared fixtures: synthetic noisy clouds with a known surface, the CLI, the backends."""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pointjet as pj

REPO = Path(__file__).resolve().parents[2]


def noisy_sphere(n, noise=0.004, seed=0, dtype=np.float64):
    """n points on the unit sphere with Gaussian noise of `noise` (length units)."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    return (u + noise * rng.normal(size=u.shape)).astype(dtype)


@pytest.fixture(scope="session")
def sphere():
    return noisy_sphere(3000)


def _opencl_works():
    try:
        pj.jets(noisy_sphere(200), backend="opencl")
        return True
    except pj.OpenCLError:
        return False


OPENCL = _opencl_works()
BACKENDS = ["cpu", pytest.param("opencl", marks=pytest.mark.skipif(
    not OPENCL, reason="no OpenCL device"))]


def cli_path():
    """The pointjet CLI: $POINTJET_CLI, else build/tools/pointjet, else on PATH."""
    env = os.environ.get("POINTJET_CLI")
    if env:
        return env
    built = REPO / "build" / "tools" / "pointjet"
    if built.exists():
        return str(built)
    return shutil.which("pointjet")


@pytest.fixture(scope="session")
def cli():
    path = cli_path()
    if not path:
        if os.environ.get("POINTJET_REQUIRE_CLI"):
            pytest.fail("the pointjet CLI was not found (set POINTJET_CLI)")
        pytest.skip("the pointjet CLI was not found (set POINTJET_CLI)")

    def run(*args):
        return subprocess.run([path, *map(str, args)], check=True, capture_output=True,
                              text=True)

    return run


def pytest_report_header(config):
    return [f"pointjet from {pj.__file__}", f"CLI: {cli_path()}", f"OpenCL: {OPENCL}"]

