#!/usr/bin/env python3
"""A synthetic terrain with buildings as binary PLY, written a block of rows at a time.

The benchmark cloud of docs/benchmarks.md section 6: a jittered grid of spacing 1 over a
rolling surface, box buildings 8 units high, Gaussian noise along z, in row order. Only
one block of rows is in memory, so any size fits (50M points: ~0.6 GB of float32).

    python3 scripts/make-terrain.py big.ply --nx 7072 --ny 7071 --seed 1
"""
import argparse
import sys

import numpy as np

CELL = 50.0  # one building at most per CELL x CELL block


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("output")
    ap.add_argument("--nx", type=int, default=1000, help="points per row")
    ap.add_argument("--ny", type=int, default=1000, help="rows")
    ap.add_argument("--noise", type=float, default=0.2, help="z noise (standard deviation)")
    ap.add_argument("--double", action="store_true", help="float64 (default float32)")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    if a.nx < 1 or a.ny < 1:
        sys.exit("--nx and --ny must be positive")
    rng = np.random.default_rng(a.seed)
    # Buildings: in 30% of the cells a box 10-30 units wide, placed inside the cell.
    cx, cy = int(a.nx / CELL) + 1, int(a.ny / CELL) + 1
    has = rng.random((cy, cx)) < 0.3
    size = rng.uniform(10, 30, (cy, cx, 2))
    corner = rng.uniform(0, 1, (cy, cx, 2)) * (CELL - size)
    dtype = np.float64 if a.double else np.float32
    kind = "double" if a.double else "float"
    rows = max(1, (1 << 20) // a.nx)
    with open(a.output, "wb") as f:
        f.write((f"ply\nformat binary_little_endian 1.0\ncomment pointjet make-terrain.py "
                 f"nx {a.nx} ny {a.ny} noise {a.noise} seed {a.seed}\n"
                 f"element vertex {a.nx * a.ny}\nproperty {kind} x\nproperty {kind} y\n"
                 f"property {kind} z\nend_header\n").encode())
        for y0 in range(0, a.ny, rows):
            iy, ix = np.mgrid[y0:min(a.ny, y0 + rows), 0:a.nx]
            x = ix + rng.uniform(-0.3, 0.3, ix.shape)
            y = iy + rng.uniform(-0.3, 0.3, iy.shape)
            z = 6 * np.sin(x / 310) * np.cos(y / 270) + 1.5 * np.sin((x + 2 * y) / 97)
            i = np.clip((y // CELL).astype(int), 0, cy - 1)
            j = np.clip((x // CELL).astype(int), 0, cx - 1)
            u = x - j * CELL - corner[i, j, 0]
            v = y - i * CELL - corner[i, j, 1]
            inside = has[i, j] & (u >= 0) & (u < size[i, j, 0]) & (v >= 0) & (v < size[i, j, 1])
            z = z + 8.0 * inside + rng.normal(0, a.noise, z.shape)
            f.write(np.stack([x, y, z], axis=-1).astype(dtype).tobytes())


if __name__ == "__main__":
    main()
