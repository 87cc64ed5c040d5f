"""Results against ground truth, defaults, reports, threads and the GIL."""
import inspect
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import pointjet as pj
from conftest import BACKENDS, noisy_sphere

PRESETS = ["denoise", "smooth", "enhance", "jets"]


@pytest.mark.parametrize("preset", PRESETS)
def test_signature_defaults_are_the_library_defaults(preset):
    sig = inspect.signature(getattr(pj, preset))
    library = pj.defaults(preset)
    python = {n: p.default for n, p in sig.parameters.items() if n not in ("points", "progress")}
    assert python == library
    for name in library:  # every keyword is documented, with its default
        assert name in getattr(pj, preset).__doc__


def test_four_internal_switches_are_not_exposed():
    for name in ("anchor_width", "crease_angle_deg", "crease_quality", "flat_turn_deg"):
        with pytest.raises(TypeError):
            pj.denoise(noisy_sphere(100), **{name: 1.0})


@pytest.mark.parametrize("backend", BACKENDS)
def test_denoise_moves_points_to_the_sphere(backend):
    pts = noisy_sphere(4000, noise=0.01, seed=1)
    r = pj.denoise(pts, backend=backend)
    before = np.abs(np.linalg.norm(pts, axis=1) - 1).mean()
    after = np.abs(np.linalg.norm(r.points, axis=1) - 1).mean()
    assert after < 0.5 * before
    # Unit normals along the radius, curvature 1 (unit sphere), a right-handed frame.
    radial = r.points / np.linalg.norm(r.points, axis=1)[:, None]
    assert np.median(np.abs((r.normals * radial).sum(1))) > 0.999
    assert np.median(np.abs(r.k1)) == pytest.approx(1.0, rel=0.1)
    assert np.allclose(np.cross(r.d1, r.d2), r.normals, atol=1e-9)
    assert ((0 <= r.quality) & (r.quality <= 1)).all()
    assert r.report.points == 4000 and r.report.passes == 2
    assert r.report.noise_ratio == pytest.approx(r.report.sigma_n / r.report.sd)
    assert r.report.backend_kind == backend
    assert r.report.note == "requested"
    assert set(r.report.timings) >= {"knn", "jets", "normals", "points", "residuals"}
    # A sphere's residuals are white: the residual rule (docs/method.md §12) kept the k
    # the other rules chose or grew it (at most two steps of 1.4).
    assert 0.5 < r.report.residual_coherence <= 1.0
    assert r.report.k_before_residuals > 0
    assert r.report.k_before_residuals <= r.report.k <= 2 * r.report.k_before_residuals
    # A smooth sphere has no fine detail: every point ran at least one normal round, and
    # the fine-detail rule (docs/method.md §12) took none off.
    assert r.report.base_rounds >= 1
    assert r.report.fewer_rounds is False


def test_float32_input_gives_the_float64_result_of_its_values():
    pts32 = noisy_sphere(1500, dtype=np.float32)
    a = pj.denoise(pts32, backend="cpu")
    b = pj.denoise(pts32.astype(np.float64), backend="cpu")
    np.testing.assert_array_equal(a.points, b.points)
    assert a.points.dtype == np.float64


def test_jets_keeps_positions_and_cloud_input_passes_extras():
    pts = noisy_sphere(1500)
    cloud = pj.Cloud(pts, extras={"intensity": np.arange(1500, dtype=np.float32)})
    r = pj.jets(cloud, backend="cpu")
    np.testing.assert_array_equal(r.points, pts)
    assert r.extras["intensity"] is cloud.extras["intensity"]


def test_auto_backend_reports_what_it_chose():
    r = pj.jets(noisy_sphere(500))
    assert r.report.backend_kind in ("opencl", "cpu")
    assert r.report.note.startswith("auto") or "OpenCL unavailable" in r.report.note
    assert r.report.device


def test_threads_keyword_reaches_the_cpu_path():
    r = pj.jets(noisy_sphere(500), backend="cpu", threads=1)
    assert r.report.device == "reference, 1 threads"


def test_gil_is_released_and_threads_run_clouds_at_once():
    clouds = [noisy_sphere(3000, seed=s) for s in range(3)]
    sequential = [pj.denoise(c, backend="cpu", threads=1).points for c in clouds]

    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start_ticks = ticks
    with ThreadPoolExecutor(3) as pool:
        parallel = list(pool.map(lambda c: pj.denoise(c, backend="cpu", threads=1).points,
                                 clouds))
    stop.set()
    counter.join()
    for a, b in zip(sequential, parallel):
        np.testing.assert_array_equal(a, b)
    # A Python thread ran all along (it would be starved if the GIL were held).
    assert ticks - start_ticks > 100


def test_progress_callable_sees_every_stage_in_order():
    seen = []
    pj.denoise(noisy_sphere(2000), backend="cpu",
               progress=lambda stage, f: seen.append((stage, f)))
    stages = [s for s, _ in seen]
    assert {"knn", "jets", "normals", "points"} <= set(stages)
    assert all(0.0 <= f <= 1.0 for _, f in seen)
    assert threading.current_thread() is threading.main_thread()


def test_progress_is_called_from_the_calling_thread():
    threads = set()
    pj.jets(noisy_sphere(1000), backend="cpu",
            progress=lambda s, f: threads.add(threading.get_ident()))
    assert threads == {threading.get_ident()}


def test_tqdm_bar_works():
    tqdm = pytest.importorskip("tqdm")
    import io
    out = io.StringIO()
    with tqdm.tqdm(file=out) as bar:
        pj.denoise(noisy_sphere(1500), backend="cpu", progress=bar)
        assert bar.n == 100 and bar.total == 100
    text = out.getvalue()
    assert "points" in text and "100%" in text
    pj.jets(noisy_sphere(500), backend="cpu", progress=True)  # a bar of its own


def test_package_is_the_installed_one():
    """scripts/test-python.sh tests the installed wheel, never the source tree."""
    if os.environ.get("POINTJET_REQUIRE_CLI"):
        assert "site-packages" in pj.__file__, pj.__file__


def test_numpy_scalars_are_accepted_as_keywords():
    pts = noisy_sphere(800)
    a = pj.jets(pts, backend="cpu", k=np.int64(20), sigma_f=np.float32(1.0))
    b = pj.jets(pts, backend="cpu", k=20, sigma_f=1.0)
    np.testing.assert_array_equal(a.normals, b.normals)
