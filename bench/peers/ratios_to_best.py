#!/usr/bin/env python3
"""Ratios of a pointjet run of `peers` to the best peer of docs/peers.md.

    bench/peers/ratios_to_best.py RUN.md [--method pointjet-robust-opencl] [--peers docs/peers.md]

RUN.md is the table `peers` prints (bench/peers/results/*.md). The best peer of each case
(least RMS, separately least normal p95, over every peer and setting) is read from the
development-set tables of docs/peers.md. Prints per-case ratios, their geometric means per
class and over all development cases, and how many cases are above the best peer's p95.
"""
import argparse
import math
import re
import sys

CLASSES = ("CAD", "organic, fine detail", "thin parts", "Held out (not in the means)")


def read_best(path):
    """case -> (class, best RMS, best p95) from the per-class tables."""
    best, cls = {}, None
    for line in open(path):
        m = re.match(r"### (.+)", line)
        if m:
            cls = m.group(1).strip() if m.group(1).strip() in CLASSES else None
            continue
        if cls and line.startswith("| ") and " s_d |" in line.split("|")[1] + "|":
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            try:
                best.setdefault(cells[0], (cls, float(cells[3]), float(cells[7])))
            except (ValueError, IndexError):
                pass
        if line.startswith("## ") and best:
            break
    return best


def read_run(path, method):
    """case -> (RMS, p95) of `method`'s rows."""
    out = {}
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 9 and cells[0] == method:
            out[cells[1]] = (float(cells[5]), float(cells[8]))
    return out


def geomean(v):
    return math.exp(sum(math.log(x) for x in v) / len(v)) if v else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--method", default="pointjet-robust-opencl")
    ap.add_argument("--peers", default="docs/peers.md")
    a = ap.parse_args()
    best, run = read_best(a.peers), read_run(a.run, a.method)
    if not run:
        sys.exit(f"no rows of {a.method} in {a.run}")
    by_class = {c: ([], [], 0) for c in CLASSES}
    print("| case | class | RMS ratio | p95 | p95 ratio |")
    print("|---|---|---:|---:|---:|")
    for case, (rms, p95) in run.items():
        if case not in best:
            print(f"| {case} | (no best peer) | | {p95:.2f} | |")
            continue
        cls, brms, bp95 = best[case]
        r, q = rms / brms, p95 / bp95
        rs, qs, above = by_class[cls]
        rs.append(r)
        qs.append(q)
        by_class[cls] = (rs, qs, above + (q > 1))
        print(f"| {case} | {cls} | {r:.3f} | {p95:.2f} | {q:.3f} |")
    print()
    print("| cases | n | RMS ratio (geometric mean) | p95 ratio (geometric mean) | p95 above the best peer |")
    print("|---|---:|---:|---:|---:|")
    dev = [c for c in CLASSES[:3]]
    allr = sum((by_class[c][0] for c in dev), [])
    allq = sum((by_class[c][1] for c in dev), [])
    print(f"| all development cases | {len(allr)} | {geomean(allr):.3f} | {geomean(allq):.3f} | "
          f"{sum(by_class[c][2] for c in dev)} |")
    for c in CLASSES:
        rs, qs, above = by_class[c]
        if rs:
            print(f"| {c} | {len(rs)} | {geomean(rs):.3f} | {geomean(qs):.3f} | {above} |")


if __name__ == "__main__":
    main()
