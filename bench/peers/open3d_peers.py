#!/usr/bin/env python3
"""Open3D peers for bench/peers: smooth_mls and smooth_bilateral at a few settings.

    open3d_peers.py INPUT.ply OUTDIR --sd S_D --sigma SIGMA_N [--threads N]

INPUT.ply is the noisy cloud (binary PLY, x y z). For every setting it writes
OUTDIR/<name>.ply (binary PLY with x y z nx ny nz) and one line of OUTDIR/rows.tsv:
"name <TAB> seconds <TAB> note". The seconds are the smoothing call alone (no Python
start-up, no file I/O, no normals for the evaluation). Both filters keep the point
count; their output gets normals from estimate_normals(KDTreeSearchParamKNN(25)),
untimed, as the evaluation needs them.

Settings, in units of the case's sampling distance s_d and its noise sigma_n (the true
noise of the case is given to the peer: that favours it, never pointjet):
  smooth_mls       hybrid radius 2, 3, 4 s_d
  smooth_bilateral hybrid radius 3 s_d, sigma_s 1.0 / 1.5 s_d, sigma_r 1 / 2 sigma_n
max_nn is 100 for every search: well above the points a 4 s_d ball holds on a surface
(about 50), so it truncates only where the noise thickens the cloud a lot.

Exit status 2 when Open3D cannot be imported (the bench then skips these rows).
"""
import argparse
import os
import sys
import time

MAX_NN = 100


def settings(sd, sigma):
    rows = []
    for r in (2.0, 3.0, 4.0):
        rows.append(("o3d-mls-r%gsd" % r, "mls", dict(radius=r * sd)))
    for s in (1.0, 1.5):
        for k in (1.0, 2.0):
            rows.append(("o3d-bilateral-r3sd-s%gsd-r%gsn" % (s, k), "bilateral",
                         dict(radius=3.0 * sd, sigma_s=s * sd, sigma_r=k * sigma)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("input")
    ap.add_argument("outdir")
    ap.add_argument("--sd", type=float, required=True, help="sampling distance of the case")
    ap.add_argument("--sigma", type=float, required=True, help="noise sigma of the case")
    ap.add_argument("--threads", type=int, default=0,
                    help="OpenMP threads (0: Open3D's default, all cores)")
    a = ap.parse_args()
    if a.threads > 0:
        os.environ["OMP_NUM_THREADS"] = str(a.threads)
    try:
        import open3d as o3d
    except Exception as e:  # ImportError, or a missing shared library (libGL, libgomp)
        print("open3d_peers: cannot import open3d: %s" % e, file=sys.stderr)
        return 2
    if not (a.sd > 0 and a.sigma >= 0):
        print("open3d_peers: --sd must be > 0 and --sigma >= 0", file=sys.stderr)
        return 1
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    cloud = o3d.io.read_point_cloud(a.input)
    n = len(cloud.points)
    if n == 0:
        print("open3d_peers: no points read from %s" % a.input, file=sys.stderr)
        return 1
    # sigma_r of 0 (a noiseless case) would divide by zero inside the filter.
    sigma = a.sigma if a.sigma > 0 else 0.05 * a.sd
    os.makedirs(a.outdir, exist_ok=True)
    lines = []
    for name, kind, p in settings(a.sd, sigma):
        search = o3d.geometry.KDTreeSearchParamHybrid(radius=p["radius"], max_nn=MAX_NN)
        t0 = time.perf_counter()
        if kind == "mls":
            out = cloud.smooth_mls(search)
        else:
            out = cloud.smooth_bilateral(search, p["sigma_s"], p["sigma_r"])
        seconds = time.perf_counter() - t0
        out.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(25))
        path = os.path.join(a.outdir, name + ".ply")
        if not o3d.io.write_point_cloud(path, out, write_ascii=False):
            print("open3d_peers: cannot write %s" % path, file=sys.stderr)
            return 1
        note = "Open3D %s, OpenMP; %s, max_nn %d; normals: estimate_normals KNN 25" % (
            o3d.__version__, ", ".join("%s %.4g" % kv for kv in p.items()), MAX_NN)
        lines.append("%s\t%.6f\t%s\n" % (name, seconds, note))
    with open(os.path.join(a.outdir, "rows.tsv"), "w") as f:
        f.writelines(lines)
    return 0


if __name__ == "__main__":
    sys.exit(main())
