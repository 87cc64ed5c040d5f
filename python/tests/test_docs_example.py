"""The README's Python example (kept in docs/python.md, in the block after the
`<!-- readme-example -->` marker) runs and denoises."""
import os
import re
from pathlib import Path

import numpy as np

import pointjet as pj
from conftest import REPO, noisy_sphere

MARKER = "<!-- readme-example -->"


def example_source():
    text = (REPO / "docs" / "python.md").read_text()
    after = text.split(MARKER, 1)[1]
    match = re.search(r"```python\n(.*?)```", after, re.S)
    assert match, "no ```python block after the readme-example marker"
    return match.group(1)


def test_example_is_five_lines():
    assert len(example_source().strip().splitlines()) == 5


def test_readme_example_runs(tmp_path, monkeypatch):
    scan = noisy_sphere(3000, noise=0.01, seed=11)
    pj.write(tmp_path / "scan.ply", scan)
    monkeypatch.chdir(tmp_path)
    exec(compile(example_source(), "docs/python.md", "exec"), {})
    out = pj.read(tmp_path / "scan_denoised.ply")
    err = lambda p: np.abs(np.linalg.norm(p, axis=1) - 1).mean()
    assert err(out.positions) < 0.5 * err(scan)
    assert out.normals is not None
