"""LAS and LAZ against laspy: files pointjet writes read back in laspy with every
dimension equal, files laspy writes read in pointjet with every dimension equal, LAZ
both ways (laspy + lazrs), and a lidar tile converted from PLY."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pointjet as pj
from conftest import REPO, cli_path

laspy = pytest.importorskip("laspy")
pytest.importorskip("lazrs")

B9 = REPO.parent / "shared" / "data" / "lidar" / "b9_training.ply"
COORDS = ("X", "Y", "Z")


def laspy_file(path, version, fmt, n=300, seed=0, extra=True, compress=False, span=2**31):
    """A laspy-written file with random values in every dimension's range, the stored
    coordinates in [-span, span)."""
    rng = np.random.default_rng(seed)
    header = laspy.LasHeader(point_format=fmt, version=version)
    header.scales = np.array([0.001, 0.001, 0.0001])
    header.offsets = np.array([596000.0, 4243000.0, 10.0])
    if extra:
        header.add_extra_dim(laspy.ExtraBytesParams(name="NormalX", type="f4"))
        header.add_extra_dim(laspy.ExtraBytesParams(name="NormalY", type="f4"))
        header.add_extra_dim(laspy.ExtraBytesParams(name="NormalZ", type="f4"))
        header.add_extra_dim(laspy.ExtraBytesParams(
            name="amplitude", type="i2", scales=np.array([0.01]), offsets=np.array([5.0])))
        header.add_extra_dim(laspy.ExtraBytesParams(name="segment", type="u4"))
    las = laspy.LasData(header)
    las.X = rng.integers(-span, span - 1, n)
    las.Y = rng.integers(-span, span - 1, n)
    las.Z = rng.integers(-span, span - 1, n)
    for d in las.point_format.standard_dimensions:
        if d.name in COORDS:
            continue
        dtype = las[d.name].dtype
        if d.num_bits and d.num_bits < 8 * dtype.itemsize:
            las[d.name] = rng.integers(0, 2**d.num_bits, n).astype(dtype)
        elif dtype.kind == "f":
            las[d.name] = rng.uniform(-1e5, 1e5, n).astype(dtype)
        else:
            info = np.iinfo(dtype)
            las[d.name] = rng.integers(max(info.min, -2**40), min(info.max, 2**40), n,
                                       dtype=np.int64).astype(dtype)
    if extra:
        normals = rng.normal(size=(n, 3))
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        las.NormalX, las.NormalY, las.NormalZ = normals.T.astype(np.float32)
        las.amplitude = rng.integers(-3000, 3000, n) * 0.01 + 5.0
        las.segment = rng.integers(0, 2**32 - 1, n).astype(np.uint32)
    las.write(str(path), do_compress=compress,
              **({"laz_backend": laspy.LazBackend.Lazrs} if compress else {}))
    return laspy.read(str(path))


def standard_names(las):
    return [d.name for d in las.point_format.standard_dimensions if d.name not in COORDS]


# Dimensions a format 6-10 file has that a cloud from a legacy file may lack: written as 0
# (the scan angle converted from whole degrees).
WIDENED = {"overlap", "scanner_channel", "gps_time", "scan_angle", "nir"}


def assert_same_as_laspy(cloud, las, exact=True):
    """Every dimension of the laspy data in the pointjet cloud, with the same values."""
    for name in standard_names(las):
        if name in cloud.extras or name not in WIDENED:
            continue
        if name == "scan_angle":
            rank = cloud.extras["scan_angle_rank"]
            assert np.abs(np.asarray(las[name]) * 0.006 - rank).max() <= 0.003
        else:
            assert not np.asarray(las[name]).any(), name
    for a, axis in enumerate("xyz"):
        want = np.asarray(las[axis])
        if exact:
            np.testing.assert_array_equal(cloud.positions[:, a], want, err_msg=axis)
        else:
            step = las.header.scales[a]
            assert np.abs(cloud.positions[:, a] - want).max() <= step / 2 + 1e-9, axis
    for name in standard_names(las):
        if name in cloud.extras or name not in WIDENED:
            np.testing.assert_array_equal(cloud.extras[name], np.asarray(las[name]), err_msg=name)
    extra = list(las.point_format.extra_dimension_names)
    if "NormalX" in extra:
        for a, name in enumerate(("NormalX", "NormalY", "NormalZ")):
            np.testing.assert_array_equal(cloud.normals[:, a], np.asarray(las[name]), err_msg=name)
    for name in extra:
        if name.startswith("Normal"):
            continue
        np.testing.assert_array_equal(cloud.extras[name], np.asarray(las[name]), err_msg=name)


CASES = [("1.2", 0), ("1.2", 1), ("1.2", 3), ("1.3", 5), ("1.4", 6), ("1.4", 7), ("1.4", 8),
         ("1.4", 10)]


@pytest.mark.parametrize("version,fmt", CASES)
def test_pointjet_reads_what_laspy_writes(tmp_path, version, fmt):
    las = laspy_file(tmp_path / "in.las", version, fmt, seed=fmt)
    cloud = pj.read(tmp_path / "in.las")
    assert len(cloud) == len(las.points)
    assert_same_as_laspy(cloud, las)
    assert cloud.extras["segment"].dtype == np.uint32
    assert cloud.extras["intensity"].dtype == np.uint16


@pytest.mark.parametrize("version,fmt", CASES)
def test_laspy_reads_what_pointjet_writes(tmp_path, version, fmt):
    # A 200 km tile at 1 mm: 32 bits hold it at 0.1 mm, the scale pointjet picks.
    las = laspy_file(tmp_path / "in.las", version, fmt, seed=10 + fmt, span=10**8)
    cloud = pj.read(tmp_path / "in.las")
    pj.write(tmp_path / "out.las", cloud)
    back = laspy.read(str(tmp_path / "out.las"))
    # The Python Cloud has no LAS header: LAS 1.4, a format 6-10 holding the dimensions.
    assert str(back.header.version) == "1.4"
    assert back.header.point_format.id == {0: 6, 1: 6, 3: 7, 5: 10}.get(fmt, fmt)
    assert back.header.point_count == len(las.points)
    assert_same_as_laspy(cloud, back, exact=False)
    np.testing.assert_array_equal(back.header.scales, 1e-4)


def test_a_cloud_from_numpy_writes_every_field_as_extra_bytes(tmp_path):
    rng = np.random.default_rng(4)
    n = 500
    positions = np.array([596700.0, 4243600.0, 120.0]) + rng.uniform(-50, 50, (n, 3))
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    k1 = rng.uniform(0, 3, n)
    k2 = k1 - rng.uniform(0, 3, n)
    cloud = pj.Cloud(positions, normals=normals, k1=k1, k2=k2, quality=rng.uniform(0, 1, n),
                     extras={"classification": rng.integers(0, 255, n).astype(np.uint8),
                             "red": rng.integers(0, 65535, n).astype(np.uint16),
                             "green": np.zeros(n, np.uint16), "blue": np.ones(n, np.uint16),
                             "gps_time": rng.uniform(0, 1e6, n),
                             "wavepacket_offset": rng.integers(0, 2**50, n).astype(np.uint64),
                             "label": rng.integers(-5, 5, n).astype(np.int32)})
    pj.write(tmp_path / "c.las", cloud, precision="double")
    las = laspy.read(str(tmp_path / "c.las"))
    assert las.header.point_format.id == 10  # colour + waveform
    assert list(las.point_format.extra_dimension_names) == [
        "NormalX", "NormalY", "NormalZ", "Curvature", "k1", "k2", "quality", "label"]
    np.testing.assert_array_equal(las.NormalY, normals[:, 1])
    np.testing.assert_array_equal(las.Curvature, (k1 + k2) / 2)
    np.testing.assert_array_equal(las.k2, k2)
    np.testing.assert_array_equal(las.classification, cloud.extras["classification"])
    np.testing.assert_array_equal(las.red, cloud.extras["red"])
    np.testing.assert_array_equal(las.gps_time, cloud.extras["gps_time"])
    np.testing.assert_array_equal(las.wavepacket_offset, cloud.extras["wavepacket_offset"])
    np.testing.assert_array_equal(las.label, cloud.extras["label"])
    np.testing.assert_array_equal(las.return_number, np.ones(n))  # no returns: 1 of 1
    assert np.abs(las.x - positions[:, 0]).max() <= las.header.scales[0] / 2 + 1e-9


def test_laz_round_trips_through_laspy_and_lazrs(tmp_path):
    las = laspy_file(tmp_path / "in.laz", "1.4", 7, seed=3, compress=True)
    cloud = pj.read(tmp_path / "in.laz")
    assert_same_as_laspy(cloud, las)
    pj.write(tmp_path / "out.laz", cloud)
    with open(tmp_path / "out.laz", "rb") as f:
        assert f.read(105)[104] & 0x80  # compressed
    back = laspy.read(str(tmp_path / "out.laz"))
    assert_same_as_laspy(cloud, back, exact=False)
    # The same points as pointjet's own .las of the cloud.
    pj.write(tmp_path / "out.las", cloud)
    plain = laspy.read(str(tmp_path / "out.las"))
    np.testing.assert_array_equal(plain.X, back.X)
    assert [p for p in tmp_path.iterdir() if p.name.startswith(".pointjet")] == []


def test_laz_without_lazrs_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "lazrs", None)  # import lazrs now fails
    with pytest.raises(pj.InputError, match="pip install laspy lazrs"):
        pj.write(tmp_path / "a.laz", np.zeros((3, 3)))
    assert not (tmp_path / "a.laz").exists()


def test_the_cli_says_laz_needs_the_python_package(tmp_path):
    cli = cli_path()
    if not cli:
        pytest.skip("no pointjet CLI")
    laspy_file(tmp_path / "in.laz", "1.4", 6, n=20, compress=True)
    laspy_file(tmp_path / "in.las", "1.4", 6, n=200, span=10**6)
    for args in (["info", str(tmp_path / "in.laz")],
                 ["jets", str(tmp_path / "in.laz"), "-o", str(tmp_path / "out.las")],
                 ["jets", str(tmp_path / "in.las"), "-o", str(tmp_path / "out.laz")]):
        run = subprocess.run([cli, *args], capture_output=True, text=True)
        assert run.returncode == 1, run.stderr
        assert "Python package" in run.stderr and "laspy" in run.stderr, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.las", "in.laz"]
    # A .las works, and keeps the input's grid.
    run = subprocess.run([cli, "jets", str(tmp_path / "in.las"), "-o", str(tmp_path / "out.las")],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    out = laspy.read(str(tmp_path / "out.las"))
    np.testing.assert_array_equal(out.header.scales, [0.001, 0.001, 0.0001])
    np.testing.assert_array_equal(out.X, laspy.read(str(tmp_path / "in.las")).X)


@pytest.mark.skipif(not B9.exists(), reason="no lidar data")
def test_lidar_tile_from_ply_keeps_coordinates_colour_and_labels(tmp_path):
    ply = pj.read(B9)
    for name in ("b9.las", "b9.laz"):
        pj.write(tmp_path / name, ply)
        las = laspy.read(str(tmp_path / name))
        assert las.header.point_format.id == 7
        step = las.header.scales
        assert (step <= 1e-4).all()
        for a, axis in enumerate("xyz"):
            assert np.abs(np.asarray(las[axis]) - ply.positions[:, a]).max() <= step[a] / 2 + 1e-9
        for c in ("red", "green", "blue"):
            np.testing.assert_array_equal(las[c], ply.extras[c])
        np.testing.assert_array_equal(las["label"], ply.extras["label"])
        back = pj.read(tmp_path / name)
        np.testing.assert_array_equal(back.extras["label"], ply.extras["label"])
        assert back.extras["label"].dtype == np.int32
