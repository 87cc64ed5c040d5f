// The smooth shapes of shapes.hpp (plane, sphere, cylinder, torus), the factory by name
// and Gaussian noise. Boxes are in boxes.cpp, the paraboloid in paraboloid.cpp.
#include <pointjet/errors.hpp>
#include <pointjet/shapes.hpp>

#include "eval/random.hpp"
#include "eval/shape_support.hpp"

#include <algorithm>
#include <cmath>

namespace pointjet {
namespace {

using detail::direction_or;
using detail::Random;
using detail::require_positive;
constexpr double kPi = Random::kPi;

// z = 0 over the square |x|, |y| <= width / 2; normal +z.
class Plane final : public Shape {
 public:
  explicit Plane(double width) : half_(width / 2) { require_positive("plane", "width", width); }
  std::string name() const override { return "plane"; }
  double area() const override { return 4 * half_ * half_; }
  SurfaceSample sample(std::size_t n, std::uint64_t seed) const override {
    Random rng(seed);
    SurfaceSample s;
    s.points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = rng.uniform(-half_, half_);
      const double y = rng.uniform(-half_, half_);
      s.points.emplace_back(x, y, 0.0);
    }
    s.normals.assign(n, Vec3::UnitZ());
    return s;
  }
  double distance(const Vec3& p) const override {
    const double dx = std::max(std::abs(p.x()) - half_, 0.0);
    const double dy = std::max(std::abs(p.y()) - half_, 0.0);
    return std::sqrt(dx * dx + dy * dy + p.z() * p.z());
  }
  Vec3 normal_at_closest(const Vec3&) const override { return Vec3::UnitZ(); }
  Eigen::AlignedBox3d bounding_box() const override {
    return {Vec3(-half_, -half_, 0.0), Vec3(half_, half_, 0.0)};
  }

 private:
  double half_;
};

// Centred at the origin; normals point outwards.
class Sphere final : public Shape {
 public:
  explicit Sphere(double radius) : r_(radius) { require_positive("sphere", "radius", radius); }
  std::string name() const override { return "sphere"; }
  double area() const override { return 4 * kPi * r_ * r_; }
  SurfaceSample sample(std::size_t n, std::uint64_t seed) const override {
    // Archimedes: z uniform in [-1, 1] and the azimuth uniform is uniform by area.
    Random rng(seed);
    SurfaceSample s;
    s.points.reserve(n);
    s.normals.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double z = rng.uniform(-1.0, 1.0);
      const double phi = rng.uniform(0.0, 2 * kPi);
      const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
      const Vec3 u(rho * std::cos(phi), rho * std::sin(phi), z);
      s.normals.push_back(u);
      s.points.push_back(r_ * u);
    }
    return s;
  }
  double distance(const Vec3& p) const override { return std::abs(p.norm() - r_); }
  Vec3 normal_at_closest(const Vec3& p) const override { return direction_or(p, Vec3::UnitZ()); }
  Eigen::AlignedBox3d bounding_box() const override {
    return {Vec3::Constant(-r_), Vec3::Constant(r_)};
  }

 private:
  double r_;
};

// Open cylinder about the z axis, |z| <= height / 2; normals point away from the axis.
class Cylinder final : public Shape {
 public:
  Cylinder(double radius, double height) : r_(radius), half_(height / 2) {
    require_positive("cylinder", "radius", radius);
    require_positive("cylinder", "height", height);
  }
  std::string name() const override { return "cylinder"; }
  double area() const override { return 2 * kPi * r_ * 2 * half_; }
  SurfaceSample sample(std::size_t n, std::uint64_t seed) const override {
    Random rng(seed);
    SurfaceSample s;
    s.points.reserve(n);
    s.normals.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double phi = rng.uniform(0.0, 2 * kPi);
      const double z = rng.uniform(-half_, half_);
      const Vec3 u(std::cos(phi), std::sin(phi), 0.0);
      s.normals.push_back(u);
      s.points.emplace_back(r_ * u.x(), r_ * u.y(), z);
    }
    return s;
  }
  double distance(const Vec3& p) const override {
    const double radial = std::hypot(p.x(), p.y()) - r_;
    const double beyond = std::max(std::abs(p.z()) - half_, 0.0);  // past a rim
    return std::hypot(radial, beyond);
  }
  Vec3 normal_at_closest(const Vec3& p) const override {
    return direction_or(Vec3(p.x(), p.y(), 0.0), Vec3::UnitX());
  }
  Eigen::AlignedBox3d bounding_box() const override {
    return {Vec3(-r_, -r_, -half_), Vec3(r_, r_, half_)};
  }

 private:
  double r_, half_;
};

// Ring torus about the z axis: tube of radius `minor` around the circle of radius `major`.
class Torus final : public Shape {
 public:
  Torus(double major, double minor) : R_(major), r_(minor) {
    require_positive("torus", "major radius", major);
    require_positive("torus", "minor radius", minor);
    if (!(minor < major))
      throw InputError("torus: minor radius must be smaller than the major radius");
  }
  std::string name() const override { return "torus"; }
  double area() const override { return 4 * kPi * kPi * R_ * r_; }
  SurfaceSample sample(std::size_t n, std::uint64_t seed) const override {
    // The area element is r (R + r cos theta) dtheta dphi: accept theta with probability
    // (R + r cos theta) / (R + r), which is exactly uniform by area.
    Random rng(seed);
    SurfaceSample s;
    s.points.reserve(n);
    s.normals.reserve(n);
    while (s.points.size() < n) {
      const double theta = rng.uniform(0.0, 2 * kPi);
      const double accept = rng.uniform();
      const double phi = rng.uniform(0.0, 2 * kPi);
      if (accept * (R_ + r_) >= R_ + r_ * std::cos(theta)) continue;
      const Vec3 radial(std::cos(phi), std::sin(phi), 0.0);
      const Vec3 u = std::cos(theta) * radial + std::sin(theta) * Vec3::UnitZ();
      s.normals.push_back(u);
      s.points.push_back(R_ * radial + r_ * u);
    }
    return s;
  }
  double distance(const Vec3& p) const override {
    return std::abs(std::hypot(std::hypot(p.x(), p.y()) - R_, p.z()) - r_);
  }
  Vec3 normal_at_closest(const Vec3& p) const override {
    const Vec3 radial = direction_or(Vec3(p.x(), p.y(), 0.0), Vec3::UnitX());
    return direction_or(p - R_ * radial, radial);  // from the tube's centre circle
  }
  Eigen::AlignedBox3d bounding_box() const override {
    const double e = R_ + r_;
    return {Vec3(-e, -e, -r_), Vec3(e, e, r_)};
  }

 private:
  double R_, r_;
};

}  // namespace

Eigen::AlignedBox3d Shape::bounding_box() const {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : sample(100000, 1).points) box.extend(p);
  return box;
}

double unoriented_angle_deg(const Vec3& a, const Vec3& b) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0.0) || !(nb > 0.0)) return 90.0;
  // atan2 of |cross| and |dot| stays accurate near 0 degrees, where acos loses digits.
  const double c = std::abs(a.dot(b)), s = a.cross(b).norm();
  return std::atan2(s, c) * 180.0 / kPi;
}

double Shape::normal_error_deg(const Vec3& p, const Vec3& n) const {
  return unoriented_angle_deg(n, normal_at_closest(p));
}

std::unique_ptr<Shape> make_plane(double width) { return std::make_unique<Plane>(width); }
std::unique_ptr<Shape> make_sphere(double radius) { return std::make_unique<Sphere>(radius); }
std::unique_ptr<Shape> make_cylinder(double radius, double height) {
  return std::make_unique<Cylinder>(radius, height);
}
std::unique_ptr<Shape> make_torus(double major, double minor) {
  return std::make_unique<Torus>(major, minor);
}

std::unique_ptr<Shape> make_shape(const std::string& name) {
  if (name == "plane") return make_plane();
  if (name == "sphere") return make_sphere();
  if (name == "cylinder") return make_cylinder();
  if (name == "torus") return make_torus();
  if (name == "box") return make_box(Vec3(1.0, 1.0, 1.0));
  if (name == "rounded-box") return make_rounded_box(Vec3(1.0, 1.0, 1.0), 0.1);
  if (name == "paraboloid") return make_paraboloid(0.5, 0.25, 1.0);
  throw InputError("unknown shape '" + name +
                   "' (expected plane, sphere, cylinder, torus, box, rounded-box or paraboloid)");
}

void add_gaussian_noise(Points& points, double sigma, std::uint64_t seed) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma))
    throw InputError("noise sigma must be finite and >= 0, got " + std::to_string(sigma));
  if (sigma == 0.0) return;
  Random rng(seed);
  for (Vec3& p : points) {
    const double x = rng.normal(), y = rng.normal(), z = rng.normal();
    p += sigma * Vec3(x, y, z);
  }
}

}  // namespace pointjet
