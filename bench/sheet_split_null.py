#!/usr/bin/env python3
"""How often the sheet test of docs/method.md section 1 splits offsets by chance.

The selection takes the best split of K sorted offsets (each group at least
max(4, K/8) of them) and measures the two means apart in pooled standard deviations.
On one noisy sheet the offsets are Gaussian, and the best of ~40 splits is large by
chance; on two sheets `t` noise levels apart it grows with `t`. This prints both, for
the candidate counts of k = 25 (K = 50) and of the grown k = 36 (K = 72):

    python3 bench/sheet_split_null.py [draws]

Only numpy is needed. The numbers are quoted in docs/sweep.md, "Sheets: the plane of
all candidates".
"""
import sys

import numpy as np


def best_separation(z, min_group):
    s = np.sort(z)
    n = len(s)
    c, c2 = np.cumsum(s), np.cumsum(s * s)
    i = np.arange(min_group, n - min_group + 1)
    n1, n2 = i, n - i
    m1, m2 = c[i - 1] / n1, (c[-1] - c[i - 1]) / n2
    v1 = np.maximum(0, c2[i - 1] / n1 - m1 * m1)
    v2 = np.maximum(0, (c2[-1] - c2[i - 1]) / n2 - m2 * m2)
    pooled = (n1 * v1 + n2 * v2) / n
    return ((m2 - m1) / np.sqrt(pooled)).max()


def main():
    draws = int(sys.argv[1]) if len(sys.argv) > 1 else 4000
    rng = np.random.default_rng(1)
    for K in (50, 72):
        min_group = max(4, K // 8)
        null = np.array([best_separation(rng.normal(size=K), min_group) for _ in range(draws)])
        print(f"K = {K}: one sheet, P(d >= 3) = {(null >= 3).mean():.3f}, "
              f"P(d >= 3.5) = {(null >= 3.5).mean():.3f}, median d = {np.median(null):.2f}")
        for t in (2.5, 3.0, 4.0, 7.5):
            other = K * 2 // 5  # the far sheet holds fewer candidates than the own one
            z = np.concatenate([rng.normal(size=(draws // 4, K - other)),
                                rng.normal(size=(draws // 4, other)) + t], axis=1)
            d = np.array([best_separation(r, min_group) for r in z])
            print(f"    two sheets {t} noise levels apart: P(d >= 3) = {(d >= 3).mean():.3f}, "
                  f"P(d >= 3.5) = {(d >= 3.5).mean():.3f}")


if __name__ == "__main__":
    main()
