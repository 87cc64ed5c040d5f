// The jet's tensor geometry (docs/method.md §5, §6, §8): Gamma and orientation, the
// re-projection of a tensor onto a normal, the jet update onto a new normal, and the
// ray-quadric intersection. One place each; kernels/ port exactly these.
#include "core/jet_geometry.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace pointjet {

Mat3 Jet::gamma() const {
  const Vec3 x = ex(), y = ey();
  return 0.5 * k1 * x * x.transpose() + 0.5 * k2 * y * y.transpose();
}

Jet Jet::aligned_to(const Vec3& n) const {
  if (normal().dot(n) >= 0) return *this;
  // Flip e_z and swap the roles of the axes: curvatures change sign, k1 >= k2 holds
  // again with k1' = -k2, and (e_y, e_x, -e_z) is still right-handed.
  Jet out = *this;
  out.frame.col(0) = ey();
  out.frame.col(1) = ex();
  out.frame.col(2) = -normal();
  out.k1 = -k2;
  out.k2 = -k1;
  out.offset = -offset;  // origin = p_i + c e_z holds with the flipped normal
  return out;
}

Jet reproject_gamma(const Mat3& G, const Vec3& n, const Vec3& ex_hint, const Vec3& ey_hint) {
  // T = P G P in the basis (b1, b2) of the plane: P b = b, so T's 2x2 entries are b^T G b.
  // Symmetrise first: a filtered tensor is a weighted sum of symmetric ones, but rounding.
  const Mat3 S = 0.5 * (G + G.transpose());
  const double a = ex_hint.dot(S * ex_hint);
  const double b = ex_hint.dot(S * ey_hint);
  const double c = ey_hint.dot(S * ey_hint);
  // Closed-form 2x2 symmetric eigen-decomposition; atan2 keeps it stable when a ~ c.
  const double mean = 0.5 * (a + c);
  const double radius = std::hypot(0.5 * (a - c), b);
  const double phi = 0.5 * std::atan2(2.0 * b, a - c);
  const double cphi = std::cos(phi), sphi = std::sin(phi);

  Jet out;
  const Vec3 ex = (cphi * ex_hint + sphi * ey_hint).normalized();
  out.frame.col(0) = ex;
  out.frame.col(1) = n.cross(ex);  // right-handed: e_y = e_z x e_x
  out.frame.col(2) = n;
  // Eigenvalues of T are 1/2 k1 >= 1/2 k2.
  out.k1 = 2.0 * (mean + radius);
  out.k2 = 2.0 * (mean - radius);
  return out;
}

namespace detail {

Mat3 minimal_rotation(const Vec3& from, const Vec3& to) {
  // Rodrigues with v = from x to, c = from . to: R = I + [v]x + [v]x^2 / (1 + c).
  const Vec3 v = from.cross(to);
  const double c = from.dot(to);
  Mat3 vx;
  vx << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  if (c <= -1.0 + 1e-12) {
    // Opposite vectors: any half-turn about an axis orthogonal to `from`.
    Vec3 axis = from.unitOrthogonal();
    return 2.0 * axis * axis.transpose() - Mat3::Identity();
  }
  return Mat3::Identity() + vx + vx * vx / (1.0 + c);
}

Jet reorient_jet(const Jet& jet, const Vec3& normal) {
  // Align first, so that the rotation is the small one (filtered normals are oriented
  // like their jet, but a caller may hand in either sign).
  const Jet src = jet.normal().dot(normal) < 0 ? jet.aligned_to(normal) : jet;
  const Vec3 n = normal.normalized();
  const Mat3 R = minimal_rotation(src.normal(), n);
  const Vec3 ex = (R * src.ex() - n * n.dot(R * src.ex())).normalized();
  const Vec3 ey = n.cross(ex);
  Jet out = reproject_gamma(src.gamma(), n, ex, ey);
  out.origin = src.origin;
  out.offset = src.offset;
  out.quality = src.quality;
  out.log_quality = src.log_quality;
  out.degenerate = src.degenerate;
  return out;
}

std::optional<double> smallest_quadratic_root(double A, double B, double C) {
  // A t^2 + B t + C = 0. When A*C is negligible against B^2 the small root is -C/B to
  // full precision (and the large one is irrelevant): this is the flat-jet case.
  if (B != 0.0 && std::abs(A * C) <= 1e-15 * B * B) return -C / B;
  if (A == 0.0) {  // then B == 0 as well (or the branch above would have taken it)
    if (C == 0.0) return 0.0;
    return std::nullopt;
  }
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0 || !std::isfinite(disc)) return std::nullopt;
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  if (q == 0.0) return 0.0;  // B == 0 and disc == 0, so C == 0: double root at 0
  const double r1 = q / A, r2 = C / q;
  const double t = std::abs(r1) < std::abs(r2) ? r1 : r2;
  if (!std::isfinite(t)) return std::nullopt;
  return t;
}

}  // namespace detail

std::optional<double> intersect_ray_jet(const Jet& jet, const Vec3& p, const Vec3& n) {
  // In the jet's frame the ray is u(t) = u0 + t d; the quadric z = 1/2 k1 x^2 + 1/2 k2 y^2
  // gives A t^2 + B t + C = 0 with
  //   A = 1/2 (k1 dx^2 + k2 dy^2),  B = k1 x0 dx + k2 y0 dy - dz,
  //   C = 1/2 (k1 x0^2 + k2 y0^2) - z0.
  const Vec3 u0 = jet.frame.transpose() * (p - jet.origin);
  const Vec3 d = jet.frame.transpose() * n;
  const double A = 0.5 * (jet.k1 * d.x() * d.x() + jet.k2 * d.y() * d.y());
  const double B = jet.k1 * u0.x() * d.x() + jet.k2 * u0.y() * d.y() - d.z();
  const double C = 0.5 * (jet.k1 * u0.x() * u0.x() + jet.k2 * u0.y() * u0.y()) - u0.z();
  return detail::smallest_quadratic_root(A, B, C);
}

}  // namespace pointjet
