"""pointjet.dask on a LocalCluster with 2 workers: the tiled result equals the in-core
run on every point (within 1e-6 s_d), tiles one halo wide."""
import numpy as np
import pytest

import pointjet as pj
from pointjet import _pointjet

distributed = pytest.importorskip("distributed")
import pointjet.dask as pjd  # noqa: E402


def terrain(nx, ny, noise, seed=5):
    rng = np.random.default_rng(seed)
    j, i = np.mgrid[0:ny, 0:nx]
    x = i.ravel() + rng.uniform(-0.3, 0.3, nx * ny)
    y = j.ravel() + rng.uniform(-0.3, 0.3, nx * ny)
    z = 3 * np.sin(x / 9) * np.cos(y / 7) + rng.normal(0, noise, nx * ny)
    return np.stack([1000 + x, 2000 + y, z], axis=1)


def write_binary_ply(path, pts):
    header = ("ply\nformat binary_little_endian 1.0\n"
              f"element vertex {len(pts)}\nproperty double x\nproperty double y\n"
              "property double z\nend_header\n")
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(pts, dtype="<f8").tobytes())


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_dask_denoise_equals_in_core(tmp_path, client):
    pts = terrain(70, 70, 0.1)
    src = tmp_path / "terrain.ply"
    write_binary_ply(src, pts)
    kw = dict(k=12, backend="cpu", threads=1)
    # The halo of this cloud, then tiles at most one halo wide (every point is within half
    # a halo of a tile border), 2 x 2 at least: a k that the residuals grew widens the halo.
    halo = _pointjet.plan_tiles("denoise", str(src), kw, 0.0, 0, 200000)["halo"]
    span = float(np.ptp(pts[:, :2], axis=0).max())
    out = tmp_path / "tiled.ply"
    plan = pjd.denoise([src], out, tiles=min(halo, span / 2.5), client=client, **kw)
    assert plan["nx"] >= 2 and plan["ny"] >= 2
    assert plan["written"] == len(pts)
    assert sum(t["points"] for t in plan["tiles"]) == len(pts)
    assert {tuple(t["tile"]) for t in plan["tiles"]} == {
        (ix, iy) for ix in range(plan["nx"]) for iy in range(plan["ny"])}
    tiled = pj.read(out)
    ref = pj.denoise(pts, **kw)  # the sample is the whole cloud: its own scales
    assert plan["sd"] == pytest.approx(ref.report.sd, rel=1e-12)
    err = np.linalg.norm(tiled.positions - ref.points, axis=1).max()
    assert err <= 1e-6 * ref.report.sd
    assert np.abs(tiled.normals - ref.normals).max() <= 1e-6
    assert not list(tmp_path.glob(".pointjet-parts-*"))  # the parts are cleaned up


def test_dask_refuses_several_inputs(tmp_path, client):
    with pytest.raises(ValueError, match="one input"):
        pjd.denoise([tmp_path / "a.ply", tmp_path / "b.ply"], tmp_path / "o.ply", client=client)
