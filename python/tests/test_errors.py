"""Bad input gets a clear message (InputError is a ValueError), never a crash."""
import os
import subprocess
import sys

import numpy as np
import pytest

import pointjet as pj
from conftest import noisy_sphere


def test_error_hierarchy():
    assert issubclass(pj.InputError, ValueError) and issubclass(pj.InputError, pj.Error)
    assert issubclass(pj.OpenCLError, RuntimeError) and issubclass(pj.OpenCLError, pj.Error)


@pytest.mark.parametrize("points,message", [
    (np.zeros((10, 2)), "shape (n, 3)"),
    (np.zeros(30), "shape (n, 3)"),
    (np.zeros((100, 3), dtype=np.int64), "float64 or float32"),
    (np.zeros((100, 3), dtype=np.float16), "float64 or float32"),
    (np.zeros((3, 100)).T, "C-contiguous"),
    (np.zeros((100, 6))[:, :3], "C-contiguous"),
    ([[0.0, 0.0, 0.0]] * 100, "NumPy array"),
    (np.zeros((0, 3)), "empty"),
    (noisy_sphere(10), "fewer than k = 25"),
])
def test_bad_points(points, message):
    with pytest.raises(pj.InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        pj.denoise(points)


def test_nan_names_the_point():
    pts = noisy_sphere(200)
    pts[17, 1] = np.nan
    with pytest.raises(ValueError, match="point 17 has a NaN"):
        pj.denoise(pts, backend="cpu")


@pytest.mark.parametrize("kwargs,message", [
    ({"k": 2}, "k = 2 is too small"),
    ({"k": 2.5}, "k must be an integer"),
    ({"profile": "fast"}, "profile"),
    ({"backend": "gpu"}, "unknown backend 'gpu'"),
    ({"threads": -1}, "threads must not be negative"),
    ({"adaptive": 1}, "adaptive must be True or False"),
    ({"sigma_f": "wide"}, "sigma_f must be a number"),
])
def test_bad_parameters(kwargs, message):
    with pytest.raises(pj.InputError, match=message):
        pj.denoise(noisy_sphere(200), **kwargs)


def test_smooth_passes_must_be_positive():
    with pytest.raises(pj.InputError, match="passes must be at least 1"):
        pj.smooth(noisy_sphere(200), passes=0, backend="cpu")


def test_unknown_opencl_device_is_an_input_error():
    with pytest.raises(pj.InputError, match="no OpenCL device 7:7"):
        pj.jets(noisy_sphere(200), backend="opencl", device="7:7")


def test_no_opencl_platform_is_an_opencl_error(tmp_path):
    # In a fresh process whose ICD loader finds no platform.
    script = (
        "import numpy as np, pointjet as pj\n"
        "pts = np.random.default_rng(0).normal(size=(200, 3))\n"
        "try:\n"
        "    pj.jets(pts, backend='opencl')\n"
        "except pj.OpenCLError as e:\n"
        "    assert isinstance(e, RuntimeError) and isinstance(e.code, int) and e.call\n"
        "    print('OpenCLError', e.code, e.call)\n"
        "r = pj.jets(pts)\n"
        "print(r.report.backend_kind, '|', r.report.note)\n")
    env = dict(os.environ, OCL_ICD_VENDORS=str(tmp_path), OPENCL_VENDOR_PATH=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                         text=True, check=True).stdout
    assert out.startswith("OpenCLError ")
    # backend="auto" falls back to the CPU and says why.
    assert "cpu | OpenCL unavailable" in out


def test_opencl_error_carries_the_build_log():
    with pytest.raises(pj.OpenCLError, match="clBuildProgram") as info:
        pj._pointjet._raise("opencl", "program failed", "kernel.cl:3: error: x undeclared")
    assert info.value.build_log == "kernel.cl:3: error: x undeclared"
    assert info.value.code == -11 and info.value.call == "clBuildProgram"


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(pj.InputError, match="nope.ply"):
        pj.read(tmp_path / "nope.ply")
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n")
    with pytest.raises(pj.InputError, match="bad.ply"):
        pj.read(bad)
    with pytest.raises(pj.InputError, match=r"\.abc"):
        pj.write(tmp_path / "x.abc", noisy_sphere(10))
    with pytest.raises(pj.InputError, match="shape"):
        pj.write(tmp_path / "x.ply", pj.Cloud(noisy_sphere(10), normals=np.zeros((9, 3))))
