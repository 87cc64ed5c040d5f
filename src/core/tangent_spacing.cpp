// §2: the sampling distance measured in each point's tangent plane, so that noise (which
// moves points mostly along the normal) does not inflate it.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include "core/local_pca.hpp"
#include "core/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace pointjet {

double tangent_sampling_distance(const Points& points, const NeighborTable& table, int threads) {
  if (table.n == 0 || table.k < 3 || points.size() != table.n)
    throw InputError("tangent_sampling_distance: the table does not match the points");
  const int k = table.base();  // N_k(i): rows may be wider (§3, "Scale")
  const int others = std::min(6, k - 1);
  std::vector<double> spacing(table.n);

  detail::parallel_for(table.n, threads, [&](std::size_t begin, std::size_t end) {
    std::vector<Vec3> u(std::size_t(k), Vec3::Zero());
    std::vector<double> w(std::size_t(k), 1.0), planar(std::size_t(k - 1), 0.0);
    for (std::size_t i = begin; i < end; ++i) {
      const Index* row = table.row(i);
      const Vec3& p = points[i];
      // The largest distance is the root of the largest square (the root is monotone
      // and correctly rounded): one root per row instead of k.
      double r2 = 0;
      for (int m = 0; m < k; ++m)
        r2 = std::max(r2, (points[std::size_t(row[m])] - p).squaredNorm());
      const double r = std::sqrt(r2);
      if (!(r > 0)) {  // all neighbours coincide: no spacing here
        spacing[i] = 0;
        continue;
      }
      for (int m = 0; m < k; ++m) u[m] = (points[std::size_t(row[m])] - p) / r;
      // The PCA plane of the whole neighbourhood, unweighted: under noise, the more points
      // the less the plane tilts, and a tilted plane leaks the normal component of the
      // noise into the planar distances. Noise 1.0 s_d on a sphere (k = 25, 4 seeds):
      // +4.1..5.1% with §3's Gaussian weights, +3.1..4.0% without (+1.0% with the
      // exact normals: the rest is neighbours the 3D k-NN leaves out).
      // The closed-form eigen-solver: a plane off by 1e-6 degrees changes no planar distance.
      const Vec3 n = detail::weighted_pca(u.data(), w.data(), k, false).frame.col(2);
      // The 6 nearest others *in the plane*: noise reorders 3D distances. Chosen by their
      // squares (the root is monotone and correctly rounded: the same 6 values, in the
      // same order), so that only those 6 take a root.
      for (int m = 1; m < k; ++m) planar[m - 1] = (u[m] - u[m].dot(n) * n).squaredNorm();
      std::partial_sort(planar.begin(), planar.begin() + others, planar.end());
      double s = 0;
      for (int j = 0; j < others; ++j) s += std::sqrt(planar[j]) * r;
      spacing[i] = s / others;
    }
  });
  const auto mid = spacing.begin() + std::ptrdiff_t(spacing.size() / 2);
  std::nth_element(spacing.begin(), mid, spacing.end());
  return *mid;
}

}  // namespace pointjet
