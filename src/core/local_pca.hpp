// Internal: the weighted PCA of one neighbourhood (§3 steps 1-2), shared by the
// reference jets and the tangent-plane spacing (§2, with unit weights).
#pragma once
#include <pointjet/types.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>

namespace pointjet::detail {

// §3: w = exp(-d^2 / r^2), with d and r already divided by r (so w = exp(-|u|^2));
// r == 0 (all neighbours coincide) gives weights 1.
inline double gaussian_weight(double scaled_squared_distance) {
  return std::exp(-scaled_squared_distance);
}

struct LocalPca {
  Vec3 centroid = Vec3::Zero();     // weighted centroid, in the caller's coordinates
  Mat3 frame = Mat3::Identity();    // columns e_x (largest), e_y, e_z (smallest), right-handed
  Vec3 eigenvalues = Vec3::Zero();  // ascending: [0] belongs to e_z, [2] to e_x
};

// Weighted covariance about the weighted centroid of u[0..k) and its eigenvectors.
// Callers pass coordinates relative to the query point and divided by r, so that every
// threshold on the eigenvalues is scale-free.
// precise = false takes Eigen's closed form (about 3x faster): for callers that only
// need the plane to within a small angle, such as the tangent-plane spacing.
inline LocalPca weighted_pca(const Vec3* u, const double* w, int k, bool precise = true) {
  LocalPca out;
  double wsum = 0;
  for (int m = 0; m < k; ++m) {
    out.centroid += w[m] * u[m];
    wsum += w[m];
  }
  if (!(wsum > 0)) return out;
  out.centroid /= wsum;
  Mat3 cov = Mat3::Zero();
  for (int m = 0; m < k; ++m) {
    const Vec3 d = u[m] - out.centroid;
    cov.noalias() += w[m] * d * d.transpose();
  }
  cov /= wsum;
  // The iterative solver, not computeDirect: the closed form loses digits on the flat
  // neighbourhoods that matter most (plane test: normal error < 1e-6 degrees).
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  if (precise)
    eig.compute(cov);
  else
    eig.computeDirect(cov);
  out.eigenvalues = eig.eigenvalues();
  const Mat3 v = eig.eigenvectors();  // columns by ascending eigenvalue
  out.frame.col(0) = v.col(2);
  out.frame.col(2) = v.col(0);
  out.frame.col(1) = out.frame.col(2).cross(out.frame.col(0));
  return out;
}

}  // namespace pointjet::detail
