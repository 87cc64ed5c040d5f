// Boxes centred at the origin: sharp edges (make_box) and edges rounded with a radius
// (make_rounded_box, the Minkowski sum of a smaller box and a ball). Normals point out.
#include <pointjet/errors.hpp>
#include <pointjet/shapes.hpp>

#include "eval/random.hpp"
#include "eval/shape_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pointjet {
namespace {

using detail::Random;
using detail::require_positive;
constexpr double kPi = Random::kPi;

double sign_of(double x) { return x < 0.0 ? -1.0 : 1.0; }

// Index of the largest component.
int arg_max(const Vec3& v) {
  int a = 0;
  for (int i = 1; i < 3; ++i)
    if (v[i] > v[a]) a = i;
  return a;
}

// One class for both: `core_` is the inner box's half extents and `radius_` the rounding
// (0 for sharp edges). The surface is the set at distance radius_ from the inner box.
class Box final : public Shape {
 public:
  Box(const Vec3& size, double radius, const char* name) : radius_(radius), name_(name) {
    for (int a = 0; a < 3; ++a) require_positive(name, "size", size[a]);
    if (radius < 0.0 || !std::isfinite(radius))
      throw InputError(std::string(name) + ": radius must be >= 0");
    core_ = size / 2 - Vec3::Constant(radius);
    if (core_.minCoeff() < 0.0)
      throw InputError(std::string(name) + ": radius must not exceed half the smallest size");
    // Sampling components, by area: the 3 pairs of flat faces, the 3 groups of 4 edges
    // (quarter cylinders), the 8 corners (eighths of a sphere).
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      areas_[a] = 2 * 4 * core_[b] * core_[c];
      areas_[3 + a] = 2 * kPi * radius_ * 2 * core_[a];
    }
    areas_[6] = 4 * kPi * radius_ * radius_;
    for (int k = 0; k < 7; ++k)
      if (areas_[k] > 0.0) last_part_ = k;
  }

  std::string name() const override { return name_; }
  double area() const override {
    double s = 0;
    for (double a : areas_) s += a;
    return s;
  }

  SurfaceSample sample(std::size_t n, std::uint64_t seed) const override {
    Random rng(seed);
    SurfaceSample s;
    s.points.reserve(n);
    s.normals.reserve(n);
    const double total = area();
    for (std::size_t i = 0; i < n; ++i) {
      double pick = rng.uniform() * total;
      int part = last_part_;  // where rounding leaves pick past the last non-empty part
      for (int k = 0; k < 7; ++k) {
        if (areas_[k] > 0.0 && pick < areas_[k]) {
          part = k;
          break;
        }
        pick -= areas_[k];
      }
      Vec3 normal = Vec3::Zero(), p = Vec3::Zero();
      if (part < 3) {  // a flat face of axis a, side chosen by one more draw
        const int a = part, b = (a + 1) % 3, c = (a + 2) % 3;
        const double side = rng.uniform() < 0.5 ? -1.0 : 1.0;
        p[b] = rng.uniform(-core_[b], core_[b]);
        p[c] = rng.uniform(-core_[c], core_[c]);
        normal[a] = side;
        p[a] = side * (core_[a] + radius_);
      } else if (part < 6) {  // the 4 edges parallel to axis a: a full turn split in 4
        const int a = part - 3, b = (a + 1) % 3, c = (a + 2) % 3;
        const double phi = rng.uniform(0.0, 2 * kPi);
        p[a] = rng.uniform(-core_[a], core_[a]);
        normal[b] = std::cos(phi);
        normal[c] = std::sin(phi);
        p[b] = sign_of(normal[b]) * core_[b] + radius_ * normal[b];
        p[c] = sign_of(normal[c]) * core_[c] + radius_ * normal[c];
      } else {  // the 8 corners: a whole sphere split in 8
        const double z = rng.uniform(-1.0, 1.0);
        const double phi = rng.uniform(0.0, 2 * kPi);
        const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
        normal = Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
        for (int a = 0; a < 3; ++a) p[a] = sign_of(normal[a]) * core_[a] + radius_ * normal[a];
      }
      s.points.push_back(p);
      s.normals.push_back(normal);
    }
    return s;
  }

  double distance(const Vec3& p) const override {
    const Vec3 q = p.cwiseAbs() - core_;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    return std::abs(outside + inside - radius_);
  }

  Vec3 normal_at_closest(const Vec3& p) const override {
    const Vec3 q = p.cwiseAbs() - core_;
    Vec3 n = Vec3::Zero();
    if (radius_ > 0.0 && q.maxCoeff() > 0.0) {
      // Outside the inner box the closest point is on a face, edge or corner of the
      // rounded surface: the normal is the direction from the inner box.
      const Vec3 out = q.cwiseMax(0.0);
      n = out.normalized();
    } else {
      // Sharp box, or inside the inner box: the face of the largest excess. At a sharp
      // edge the normal is undefined; this picks one face, consistently.
      n[arg_max(q)] = 1.0;
    }
    for (int a = 0; a < 3; ++a) n[a] *= sign_of(p[a]);
    return n;
  }

  double normal_error_deg(const Vec3& p, const Vec3& n) const override {
    if (radius_ > 0.0) return Shape::normal_error_deg(p, n);
    // Sharp box: the faces at the smallest distance are those of axes with
    // q_a >= min(max q, 0) (outside: every face p is beyond; inside: the nearest ones).
    const Vec3 q = p.cwiseAbs() - core_;
    const double level = std::min(q.maxCoeff(), 0.0) - 1e-12 * core_.norm();
    double best = 90.0;
    for (int a = 0; a < 3; ++a) {
      if (q[a] < level) continue;
      Vec3 face = Vec3::Zero();
      face[a] = 1.0;
      best = std::min(best, unoriented_angle_deg(n, face));
    }
    return best;
  }

  Eigen::AlignedBox3d bounding_box() const override {
    const Vec3 h = core_ + Vec3::Constant(radius_);
    return {-h, h};
  }

 private:
  Vec3 core_;
  double radius_;
  const char* name_;
  std::array<double, 7> areas_{};
  int last_part_ = 0;
};

}  // namespace

std::unique_ptr<Shape> make_box(const Vec3& size) {
  return std::make_unique<Box>(size, 0.0, "box");
}
std::unique_ptr<Shape> make_rounded_box(const Vec3& size, double radius) {
  require_positive("rounded-box", "radius", radius);
  return std::make_unique<Box>(size, radius, "rounded-box");
}

}  // namespace pointjet
