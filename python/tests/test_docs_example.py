"""The README's Python example runs and denoises. It lives in docs/python.md (and, once
pasted, in README.md) as the ```python block after a `<!-- readme-example` marker; every
file that holds the marker is tested."""
import re

import numpy as np
import pytest

import pointjet as pj
from conftest import REPO, noisy_sphere

MARKER = "<!-- readme-example"
FILES = [f for f in ("docs/python.md", "README.md")
         if (REPO / f).exists() and MARKER in (REPO / f).read_text()]


def example_source(name):
    after = (REPO / name).read_text().split(MARKER, 1)[1]
    match = re.search(r"```python\n(.*?)```", after, re.S)
    assert match, f"no ```python block after the readme-example marker in {name}"
    return match.group(1)


def test_docs_hold_the_example():
    assert "docs/python.md" in FILES


@pytest.mark.parametrize("name", FILES)
def test_example_is_five_lines(name):
    assert len(example_source(name).strip().splitlines()) == 5


@pytest.mark.parametrize("name", FILES)
def test_readme_example_runs(name, tmp_path, monkeypatch):
    scan = noisy_sphere(3000, noise=0.01, seed=11)
    pj.write(tmp_path / "scan.ply", scan)
    monkeypatch.chdir(tmp_path)
    exec(compile(example_source(name), name, "exec"), {})
    out = pj.read(tmp_path / "scan_denoised.ply")
    err = lambda p: np.abs(np.linalg.norm(p, axis=1) - 1).mean()
    assert err(out.positions) < 0.5 * err(scan)
    assert out.normals is not None and out.k1 is not None
