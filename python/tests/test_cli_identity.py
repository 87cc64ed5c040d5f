"""The Python result equals the CLI's on the same file and parameters, bit for bit."""
import numpy as np
import pytest

import pointjet as pj
from conftest import BACKENDS, noisy_sphere

FIELDS = ["normals", "k1", "k2", "d1", "quality"]

CASES = [
    ("denoise", [], {}),
    ("denoise", ["-k", "20", "--sigma-theta", "12"], {"k": 20, "sigma_theta": 12.0}),
    ("smooth", ["--passes", "2"], {"passes": 2}),
    ("enhance", ["--iterations", "3", "--s0-max", "100"], {"iterations": 3, "s0_max": 100.0}),
    ("jets", ["--filter-jets", "true"], {"filter_jets": True}),
    ("denoise", ["--profile", "paper"], {"profile": "paper"}),
]


@pytest.fixture(scope="module")
def scan(tmp_path_factory):
    """A noisy sphere with an extra uchar property, as a binary PLY."""
    path = tmp_path_factory.mktemp("scan") / "scan.ply"
    pts = noisy_sphere(2500, noise=0.01, seed=3)
    red = (np.arange(len(pts)) % 256).astype(np.uint8)
    pj.write(path, pj.Cloud(pts, extras={"red": red}))
    return path


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("preset,cli_args,kwargs", CASES)
def test_python_equals_cli(cli, scan, tmp_path, backend, preset, cli_args, kwargs):
    out_cli = tmp_path / "cli.ply"
    cli(preset, scan, "-o", out_cli, "--backend", backend, "--directions", "-q", *cli_args)
    expected = pj.read(out_cli)

    result = getattr(pj, preset)(pj.read(scan), backend=backend, **kwargs)
    assert result.report.backend_kind == backend
    np.testing.assert_array_equal(result.points, expected.positions)
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(result, name), getattr(expected, name), name)
    np.testing.assert_array_equal(result.extras["red"], expected.extras["red"])

    # The same file, byte for byte, when Python writes it with the CLI's options.
    out_py = tmp_path / "py.ply"
    pj.write(out_py, result, directions=True)
    assert out_py.read_bytes() == out_cli.read_bytes()


def test_cli_summary_matches_report(cli, scan, tmp_path):
    """The report's scales are the ones the CLI prints."""
    out = cli("denoise", scan, "-o", tmp_path / "o.ply", "--backend", "cpu", "-q").stdout
    r = pj.denoise(pj.read(scan), backend="cpu").report
    line = next(l for l in out.splitlines() if l.strip().startswith("s_d"))
    assert float(line.split()[1]) == pytest.approx(r.sd, rel=1e-5)
    assert f"passes {r.passes}" in out
