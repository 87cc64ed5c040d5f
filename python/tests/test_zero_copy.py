"""Contiguous input is read in place; outputs own the library's buffers; the binding's
overhead is under 2% of the denoise time."""
import os
import time

import numpy as np
import pytest

import pointjet as pj
from conftest import noisy_sphere


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_input_read_in_place_and_untouched(dtype):
    pts = noisy_sphere(2000).astype(dtype)
    pts.flags.writeable = False  # the library only reads it
    before = pts.copy()
    r = pj.denoise(pts, backend="cpu")
    # The compiled module saw the caller's own buffer (no conversion copy on the way in),
    # and the library read the positions from that buffer itself (a view, no copy).
    assert r._addresses["input"] == pts.ctypes.data
    assert r._addresses["viewed"] == pts.ctypes.data
    assert not np.shares_memory(r.points, pts)
    np.testing.assert_array_equal(pts, before)


def test_float32_view_equals_float64_of_the_same_values():
    pts = noisy_sphere(1500).astype(np.float32)
    a = pj.denoise(pts, backend="cpu")
    b = pj.denoise(pts.astype(np.float64), backend="cpu")
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.normals, b.normals)


def test_jets_hands_back_a_copy_of_the_positions():
    pts = noisy_sphere(800)
    r = pj.jets(pts, backend="cpu")
    np.testing.assert_array_equal(r.points, pts)
    assert not np.shares_memory(r.points, pts)
    assert r.points.ctypes.data == r._addresses["points"]


def test_outputs_are_the_library_buffers():
    r = pj.denoise(noisy_sphere(2000), backend="cpu")
    assert r.points.ctypes.data == r._addresses["points"]
    assert r.normals.ctypes.data == r._addresses["normals"]
    assert r.quality.ctypes.data == r._addresses["quality"]
    for a in (r.points, r.normals, r.k1, r.k2, r.d1, r.d2, r.quality):
        assert a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable
        assert not a.flags.owndata  # owned by the library's vector, through a capsule
    names = ["points", "normals", "k1", "k2", "d1", "d2", "quality"]
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert not np.shares_memory(getattr(r, a), getattr(r, b))
    # A view's base keeps the buffer alive after the result is gone.
    view = r.points[10:20]
    expected = view.copy()
    del r
    np.testing.assert_array_equal(view, expected)


def test_result_to_cloud_and_read_share_memory(tmp_path):
    r = pj.jets(noisy_sphere(500), backend="cpu")
    c = r.to_cloud()
    assert np.shares_memory(c.positions, r.points) and np.shares_memory(c.normals, r.normals)
    path = tmp_path / "c.ply"
    pj.write(path, c)
    back = pj.read(path)
    assert not back.positions.flags.owndata and back.positions.flags.c_contiguous


def test_non_contiguous_is_refused_not_copied():
    pts = np.asfortranarray(noisy_sphere(500))
    with pytest.raises(pj.InputError, match="C-contiguous"):
        pj.jets(pts)
    with pytest.raises(TypeError):  # the compiled module never converts on its own
        pj._pointjet.filter("jets", pts, {}, None)


def overhead(n, backend):
    pts = noisy_sphere(n, noise=0.005, seed=7)
    start = time.perf_counter()
    r = pj.denoise(pts, backend=backend)
    wall = time.perf_counter() - start
    return (wall - r.report.library_seconds) / r.report.library_seconds, wall, r


def test_binding_overhead_under_two_percent():
    n = int(os.environ.get("POINTJET_OVERHEAD_POINTS", "100000"))
    ratio, wall, r = overhead(n, "auto")
    print(f"\n{n} points, {r.report.backend}: denoise {r.report.library_seconds:.3f} s, "
          f"binding overhead {wall - r.report.library_seconds:.4f} s = {100 * ratio:.3f}%")
    assert ratio < 0.02
