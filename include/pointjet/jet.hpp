// The jet type and its tensor geometry (docs/method.md §3, §5, §6), shared by every
// backend and by callers that read jets back.
#pragma once
#include <pointjet/types.hpp>

#include <cmath>
#include <limits>
#include <optional>

namespace pointjet {

// A jet in Monge form: origin o, frame columns (e_x, e_y, e_z), height function
// h(x, y) = 1/2 k1 x^2 + 1/2 k2 y^2, k1 >= k2, e_z the normal.
struct Jet {
  Vec3 origin = Vec3::Zero();
  Mat3 frame = Mat3::Identity();  // columns e_x, e_y, e_z; right-handed
  double k1 = 0, k2 = 0;
  double quality = 0;  // §4, in [0, 1]
  // ln quality, what the filters weigh by (§7): robust qualities fall below double's range
  // (exp(-745)) at creases and on rough real scans, where only their ratios matter. Every
  // producer sets both (set_quality / set_log_quality).
  double log_quality = -std::numeric_limits<double>::infinity();
  double offset = 0;        // c: origin = p_i + c e_z (§3, Monge form)
  bool degenerate = false;  // a fallback fit was used (§5)

  void set_quality(double q) {
    quality = q;
    log_quality = q > 0 ? std::log(q) : -std::numeric_limits<double>::infinity();
  }
  void set_log_quality(double lq) {
    log_quality = lq;
    quality = std::exp(lq);
  }

  Vec3 ex() const { return frame.col(0); }
  Vec3 ey() const { return frame.col(1); }
  Vec3 normal() const { return frame.col(2); }
  // Gamma = 1/2 k1 e_x e_x^T + 1/2 k2 e_y e_y^T (§6).
  Mat3 gamma() const;
  // This jet seen from a point with normal n (§5, orientation): flipped when
  // normal().dot(n) < 0: k1' = -k2, k2' = -k1, e_x' = e_y, e_y' = e_x, e_z' = -e_z.
  Jet aligned_to(const Vec3& n) const;
};

// §6 re-projection of a symmetric matrix G onto the plane orthogonal to the unit
// normal n. (ex_hint, ey_hint) is an orthonormal basis of that plane; the result's
// frame is right-handed with e_z = n, k1 >= k2. Origin/quality are left default.
Jet reproject_gamma(const Mat3& G, const Vec3& n, const Vec3& ex_hint, const Vec3& ey_hint);

// §8 ray intersection: the smallest-|t| real root of the ray p + t n with the quadric of
// `jet` (in its frame, z = h(x, y)), by the numerically stable quadratic formula; none
// when the ray misses.
std::optional<double> intersect_ray_jet(const Jet& jet, const Vec3& p, const Vec3& n);

}  // namespace pointjet
