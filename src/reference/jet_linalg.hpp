// Internal: the small linear algebra of the reference jet fit.
#pragma once
#include <pointjet/types.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace pointjet::detail {

// Systems whose reciprocal condition number (estimated by LDLT) is below this are
// treated as degenerate (§3): collinear points, fewer than 6 distinct points, points
// on one conic. Well-sampled neighbourhoods, in coordinates scaled by 1/r, sit near 1e-3.
constexpr double kMinRcond = 1e-10;

// Solves the normal equations A beta = rhs; false when A is (nearly) singular.
template <int N>
bool solve_normal_equations(const Eigen::Matrix<double, N, N>& A,
                            const Eigen::Matrix<double, N, 1>& rhs,
                            Eigen::Matrix<double, N, 1>& beta) {
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(A);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() >= kMinRcond)) return false;
  beta = ldlt.solve(rhs);
  return beta.allFinite();
}

// The minimal rotation that takes e_z = (0, 0, 1) to the unit vector v (v.z > 0):
// Rodrigues' formula with axis e_z x v, written without trigonometry.
inline Mat3 rotation_from_z(const Vec3& v) {
  const double c = v.z();            // cos of the angle, > 0 here
  const Vec3 a(-v.y(), v.x(), 0.0);  // e_z x v (length = sin of the angle)
  Mat3 K;
  K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return Mat3::Identity() + K + K * K / (1.0 + c);
}

}  // namespace pointjet::detail
