"""Denoise an Open3D point cloud with pointjet and show it with normals.

    pip install open3d          # Open3D is not a dependency of pointjet
    python examples/python/open3d_interop.py scan.ply [out.ply]

Open3D's Vector3dVector converts to an (n, 3) float64 array with np.asarray (a view, no
copy) and back with o3d.utility.Vector3dVector(array).
"""
import sys

import numpy as np
import pointjet as pj

try:
    import open3d as o3d
except ImportError:
    sys.exit("this example needs Open3D: pip install open3d")


def denoise_o3d(pcd: "o3d.geometry.PointCloud", **kwargs) -> "o3d.geometry.PointCloud":
    """A new Open3D cloud with pointjet's denoised points, normals and quality as colour."""
    r = pj.denoise(np.asarray(pcd.points), **kwargs)  # Open3D -> NumPy: a view
    out = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(r.points))
    out.normals = o3d.utility.Vector3dVector(r.normals)
    # Low jet quality (creases, outliers) in red, high in grey.
    q = r.quality[:, None]
    out.colors = o3d.utility.Vector3dVector(q * 0.7 + (1 - q) * np.array([1.0, 0.1, 0.1]))
    print(f"{len(r)} points on {r.report.backend}; noise {r.report.noise_ratio:.2f} s_d")
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    pcd = o3d.io.read_point_cloud(sys.argv[1])
    out = denoise_o3d(pcd, progress=True)
    if len(sys.argv) > 2:
        o3d.io.write_point_cloud(sys.argv[2], out)
    else:
        o3d.visualization.draw_geometries([out], point_show_normal=False)


if __name__ == "__main__":
    main()
