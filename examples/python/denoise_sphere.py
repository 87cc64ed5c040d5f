"""Denoise a synthetic noisy sphere and print the error before and after (NumPy only).

    python examples/python/denoise_sphere.py [points] [noise]
"""
import sys

import numpy as np
import pointjet as pj

n = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
noise = float(sys.argv[2]) if len(sys.argv) > 2 else 0.01

rng = np.random.default_rng(0)
u = rng.normal(size=(n, 3))
u /= np.linalg.norm(u, axis=1)[:, None]
points = u + noise * rng.normal(size=u.shape)

result = pj.denoise(points, progress=True)
err = lambda p: np.abs(np.linalg.norm(p, axis=1) - 1).mean()
print(result.report.backend)
print(f"mean distance to the sphere: {err(points):.5f} -> {err(result.points):.5f}")
print(f"median |k1| {np.median(np.abs(result.k1)):.3f} (exact: 1)")
