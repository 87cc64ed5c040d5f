"""read / write round trip for every format the CLI handles; extras as named arrays."""
import numpy as np
import pytest

import pointjet as pj
from conftest import noisy_sphere

N = 300


@pytest.fixture
def full():
    pts = noisy_sphere(N, seed=5)
    rng = np.random.default_rng(5)
    normals = pts / np.linalg.norm(pts, axis=1)[:, None]
    d1 = np.cross(normals, [0.0, 0.0, 1.0])
    d1 /= np.linalg.norm(d1, axis=1)[:, None]
    return pj.Cloud(
        pts, normals=normals, k1=rng.normal(size=N), k2=rng.normal(size=N) - 3, d1=d1,
        quality=rng.uniform(size=N),
        extras={"red": rng.integers(0, 256, N).astype(np.uint8),
                "label": rng.integers(-5000, 5000, N).astype(np.int32),
                "intensity": rng.uniform(size=N).astype(np.float32)})


def same_fields(a, b, names, cast=lambda x: x):
    for name in names:
        np.testing.assert_array_equal(getattr(a, name), cast(getattr(b, name)), name)


@pytest.mark.parametrize("ascii", [False, True])
@pytest.mark.parametrize("precision", ["auto", "double"])
def test_ply_round_trip_is_exact(tmp_path, full, ascii, precision):
    path = tmp_path / "c.ply"
    pj.write(path, full, ascii=ascii, precision=precision, directions=True)
    back = pj.read(path)
    same_fields(back, full, ["positions", "normals", "k1", "k2", "d1", "quality"])
    assert set(back.extras) == {"red", "label", "intensity"}
    for name, values in full.extras.items():
        assert back.extras[name].dtype == values.dtype, name
        np.testing.assert_array_equal(back.extras[name], values)


def test_ply_float_precision_rounds_to_float32(tmp_path, full):
    path = tmp_path / "c.ply"
    pj.write(path, full, precision="float")
    back = pj.read(path)
    f32 = lambda a: a.astype(np.float32).astype(np.float64)
    same_fields(back, full, ["positions", "normals", "k1", "k2", "quality"], f32)
    assert back.d1 is None  # directions only on request


@pytest.mark.parametrize("ascii", [False, True])
def test_pcd_round_trip(tmp_path, full, ascii):
    path = tmp_path / "c.pcd"
    pj.write(path, full, ascii=ascii)  # PCD auto: float, as PCL's point types hold
    back = pj.read(path)
    f32 = lambda a: a.astype(np.float32).astype(np.float64)
    same_fields(back, full, ["positions", "normals", "k1", "k2", "quality"], f32)
    np.testing.assert_array_equal(back.extras["label"], full.extras["label"])
    np.testing.assert_array_equal(back.extras["red"], full.extras["red"])
    pj.write(path, full, precision="double")
    same_fields(pj.read(path), full, ["positions", "normals"])


def test_xyz_round_trip_is_exact(tmp_path, full):
    path = tmp_path / "c.xyz"
    pj.write(path, full)
    back = pj.read(path)
    same_fields(back, full, ["positions", "normals"])
    assert back.k1 is None and back.extras == {}
    pj.write(path, full.positions)  # a bare array: x y z only
    back = pj.read(path)
    np.testing.assert_array_equal(back.positions, full.positions)
    assert back.normals is None


def test_off_round_trip_is_exact(tmp_path, full):
    path = tmp_path / "c.off"
    pj.write(path, full)
    back = pj.read(path)
    np.testing.assert_array_equal(back.positions, full.positions)


def test_format_from_content_or_argument(tmp_path, full):
    path = tmp_path / "cloud.dat"
    pj.write(path, full, format="ply")
    back = pj.read(path)  # detected from the content
    np.testing.assert_array_equal(back.positions, full.positions)
    np.testing.assert_array_equal(pj.read(path, format="ply").k1, full.k1)


def test_write_refuses_bad_extras(tmp_path):
    cloud = pj.Cloud(noisy_sphere(10), extras={"x2": np.zeros(10, dtype=np.complex64)})
    with pytest.raises(pj.InputError, match="x2"):
        pj.write(tmp_path / "c.ply", cloud)
    cloud = pj.Cloud(noisy_sphere(10), extras={"short": np.zeros(9, dtype=np.uint8)})
    with pytest.raises(pj.InputError, match="short"):
        pj.write(tmp_path / "c.ply", cloud)
