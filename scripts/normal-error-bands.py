#!/usr/bin/env python3
"""Normal error of a cloud, by distance to the reference mesh's creases.

Reads the per-point files of `pointjet eval CLOUD MESH --per-point PP.ply --ascii` and
prints, for each file, the normal error (mean, p95, share above 45 degrees) in bands of
distance to the nearest sharp edge of MESH (an edge whose faces turn by more than
--angle degrees, or a boundary edge), in units of --sd. With --moved-from INPUT_PP.ply
(the per-point file of the cloud the filter started from, same point order) it also says
how far the reference normal turned between a point's input and output positions (the
normal of the nearest mesh vertex, area-weighted, stands for the closest point's).
docs/sweep.md, "Sparse clouds: where the normals are lost".

    python3 scripts/normal-error-bands.py fandisk.off 0.0203 jets_pp.ply denoise_pp.ply
"""
import argparse

import numpy as np


def read_off(path):
    t = open(path).read().split()
    if t[0] != "OFF":
        raise SystemExit(f"{path}: not an OFF file")
    nv, nf = int(t[1]), int(t[2])
    i = 4
    v = np.array(t[i : i + 3 * nv], float).reshape(nv, 3)
    i += 3 * nv
    faces = []
    for _ in range(nf):
        c = int(t[i])
        if c != 3:
            raise SystemExit(f"{path}: only triangles are read")
        faces.append([int(x) for x in t[i + 1 : i + 4]])
        i += 4
    return v, np.array(faces)


def read_ascii_ply(path):
    f = open(path)
    names = []
    while True:
        words = f.readline().split()
        if not words:
            raise SystemExit(f"{path}: truncated header")
        if words[0] == "format" and words[1] != "ascii":
            raise SystemExit(f"{path}: write it with --ascii")
        if words[0] == "property":
            names.append(words[-1])
        if words[0] == "end_header":
            break
    a = np.loadtxt(f, ndmin=2)
    return {n: a[:, j] for j, n in enumerate(names)}


def sharp_edges(v, faces, angle):
    n = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None] + 1e-300
    edges = {}
    for f, (a, b, c) in enumerate(faces):
        for x, y in ((a, b), (b, c), (c, a)):
            edges.setdefault((min(x, y), max(x, y)), []).append(f)
    cos = np.cos(np.radians(angle))
    keep = [e for e, fs in edges.items() if len(fs) != 2 or abs(n[fs[0]] @ n[fs[1]]) < cos]
    return v[[e[0] for e in keep]], v[[e[1] for e in keep]]


def distance_to_segments(p, a, b, chunk=256):
    d = np.full(len(p), np.inf)
    if len(a) == 0:
        return d
    ab = b - a
    length2 = (ab * ab).sum(1) + 1e-300
    for s in range(0, len(p), chunk):
        q = p[s : s + chunk, None, :]
        t = np.clip(((q - a) * ab).sum(2) / length2, 0, 1)
        d[s : s + chunk] = np.sqrt(((q - (a + t[..., None] * ab)) ** 2).sum(2)).min(1)
    return d


def vertex_normals(v, faces):
    n = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
    vn = np.zeros_like(v)
    for c in range(3):
        np.add.at(vn, faces[:, c], n)
    return vn / (np.linalg.norm(vn, axis=1)[:, None] + 1e-300)


def nearest_vertex(v, p, chunk=200):
    vv = (v * v).sum(1)
    out = np.empty(len(p), int)
    for s in range(0, len(p), chunk):
        out[s : s + chunk] = (vv[None, :] - 2 * p[s : s + chunk] @ v.T).argmin(1)
    return out


def positions(d):
    return np.c_[d["x"], d["y"], d["z"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh")
    ap.add_argument("sd", type=float, help="s_d of the reference (pointjet eval prints it)")
    ap.add_argument("per_point", nargs="+")
    ap.add_argument("--angle", type=float, default=25.0)
    ap.add_argument("--bands", default="0,0.5,1,2,3,5")
    ap.add_argument("--moved-from", help="per-point file of the filter's input")
    args = ap.parse_args()
    v, faces = read_off(args.mesh)
    a, b = sharp_edges(v, faces, args.angle)
    print(f"{args.mesh}: {len(a)} sharp or boundary edges (> {args.angle} deg)")
    bands = [float(x) for x in args.bands.split(",")] + [np.inf]
    for path in args.per_point:
        d = read_ascii_ply(path)
        e = d["normal_error_deg"]
        crease = distance_to_segments(positions(d), a, b) / args.sd
        print(f"{path}: {len(e)} points, mean {e.mean():.2f}, p95 {np.percentile(e, 95):.2f}")
        for lo, hi in zip(bands[:-1], bands[1:]):
            m = (crease >= lo) & (crease < hi)
            if m.any():
                print(
                    f"  crease distance [{lo:g}, {hi:g}) s_d: {m.sum():6d} ({100 * m.mean():4.1f}%)"
                    f"  mean {e[m].mean():6.2f}  p95 {np.percentile(e[m], 95):6.2f}"
                    f"  > 45 deg {100 * (e[m] > 45).mean():5.1f}%"
                )
        if args.moved_from:
            s = read_ascii_ply(args.moved_from)
            vn = vertex_normals(v, faces)
            g_in = vn[nearest_vertex(v, positions(s))]
            g_out = vn[nearest_vertex(v, positions(d))]
            turn = np.degrees(np.arccos(np.clip(abs((g_in * g_out).sum(1)), 0, 1)))
            n = np.c_[d["nx"], d["ny"], d["nz"]]
            n /= np.linalg.norm(n, axis=1)[:, None]
            at_in = np.degrees(np.arccos(np.clip(abs((n * g_in).sum(1)), 0, 1)))
            at_out = np.degrees(np.arccos(np.clip(abs((n * g_out).sum(1)), 0, 1)))
            moved = np.linalg.norm(positions(d) - positions(s), axis=1) / args.sd
            print(
                f"  moved {np.median(moved):.3f} s_d (median); reference normal turned "
                f"mean {turn.mean():.2f}, p95 {np.percentile(turn, 95):.2f} deg"
            )
            print(
                f"  error against the vertex normal at the output position: mean "
                f"{at_out.mean():.2f}, p95 {np.percentile(at_out, 95):.2f}; at the input "
                f"position: mean {at_in.mean():.2f}, p95 {np.percentile(at_in, 95):.2f}"
            )


if __name__ == "__main__":
    main()
