// The paraboloid patch z = a x^2 + b y^2 over |x|, |y| <= half_width (a, b of any sign:
// bowls, saddles, cylinders). Its curvatures at the apex are 2a and 2b (docs/method.md §3).
#include <pointjet/errors.hpp>
#include <pointjet/shapes.hpp>

#include "eval/polynomial_roots.hpp"
#include "eval/random.hpp"
#include "eval/shape_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace pointjet {
namespace {

using detail::polynomial_multiply;
using detail::Random;
using detail::real_polynomial_roots;

class Paraboloid final : public Shape {
 public:
  Paraboloid(double a, double b, double half_width) : a_(a), b_(b), w_(half_width) {
    if (!std::isfinite(a) || !std::isfinite(b))
      throw InputError("paraboloid: a and b must be finite");
    detail::require_positive("paraboloid", "half width", half_width);
    area_ = integrate_area();
  }

  std::string name() const override { return "paraboloid"; }
  double area() const override { return area_; }

  SurfaceSample sample(std::size_t n, std::uint64_t seed) const override {
    // Uniform in (x, y), accepted with probability dA / max dA: exactly uniform by area.
    // The area element sqrt(1 + 4a^2x^2 + 4b^2y^2) is largest at the corners.
    Random rng(seed);
    const double max_density = density(w_, w_);
    SurfaceSample s;
    s.points.reserve(n);
    s.normals.reserve(n);
    while (s.points.size() < n) {
      const double x = rng.uniform(-w_, w_);
      const double y = rng.uniform(-w_, w_);
      if (rng.uniform() * max_density >= density(x, y)) continue;
      s.points.push_back(surface(x, y));
      s.normals.push_back(normal(x, y));
    }
    return s;
  }

  double distance(const Vec3& p) const override {
    const Eigen::Vector2d uv = closest(p);
    return (surface(uv.x(), uv.y()) - p).norm();
  }
  Vec3 normal_at_closest(const Vec3& p) const override {
    const Eigen::Vector2d uv = closest(p);
    return normal(uv.x(), uv.y());
  }
  Eigen::AlignedBox3d bounding_box() const override {
    // z = a x^2 + b y^2 is separable: each term ranges over [0, a w^2] (or [a w^2, 0]).
    const double za = a_ * w_ * w_, zb = b_ * w_ * w_;
    const double lo = std::min(za, 0.0) + std::min(zb, 0.0),
                 hi = std::max(za, 0.0) + std::max(zb, 0.0);
    return {Vec3(-w_, -w_, lo), Vec3(w_, w_, hi)};
  }

 private:
  Vec3 surface(double x, double y) const { return Vec3(x, y, a_ * x * x + b_ * y * y); }
  Vec3 normal(double x, double y) const { return Vec3(-2 * a_ * x, -2 * b_ * y, 1.0).normalized(); }
  double density(double x, double y) const {
    return std::sqrt(1 + 4 * a_ * a_ * x * x + 4 * b_ * b_ * y * y);
  }

  // Integral of the area element: analytic in x, composite Simpson in y (smooth).
  double integrate_area() const {
    const double k = 4 * a_ * a_;
    auto strip = [&](double y) {  // integral over x in [-w, w] of sqrt(c + k x^2)
      const double c = 1 + 4 * b_ * b_ * y * y;
      if (k == 0.0) return 2 * w_ * std::sqrt(c);
      return w_ * std::sqrt(c + k * w_ * w_) + c / std::sqrt(k) * std::asinh(w_ * std::sqrt(k / c));
    };
    const int m = 2048;  // even
    const double h = 2 * w_ / m;
    double sum = strip(-w_) + strip(w_);
    for (int i = 1; i < m; ++i) sum += (i % 2 ? 4.0 : 2.0) * strip(-w_ + i * h);
    return sum * h / 3;
  }

  // The (x, y) of the patch point closest to p. Every candidate below is a point of the
  // patch and the nearest one wins, so extra candidates are harmless; the true closest
  // point is always among them: an interior stationary point, a point of an edge or a
  // corner.
  Eigen::Vector2d closest(const Vec3& p) const {
    const double x = p.x(), y = p.y(), z = p.z();
    Eigen::Vector2d best(0.0, 0.0);
    double best_d2 = std::numeric_limits<double>::infinity();
    auto consider = [&](double u, double v) {
      if (!(std::abs(u) <= w_ && std::abs(v) <= w_)) return;
      const double d2 = (surface(u, v) - p).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = Eigen::Vector2d(u, v);
      }
    };

    // Interior: p - q = lambda * grad(a u^2 + b v^2 - w), i.e. u = x / (1 - 2a lambda),
    // v = y / (1 - 2b lambda) and a u^2 + b v^2 = z - lambda. Cleared of denominators this
    // is a quintic in lambda.
    const std::vector<double> A = {1.0, -2 * a_}, B = {1.0, -2 * b_};
    const std::vector<double> A2 = polynomial_multiply(A, A), B2 = polynomial_multiply(B, B);
    const std::vector<double> A2B2 = polynomial_multiply(A2, B2);
    std::vector<double> f = polynomial_multiply({-z, 1.0}, A2B2);
    for (std::size_t i = 0; i < B2.size(); ++i) f[i] += a_ * x * x * B2[i];
    for (std::size_t i = 0; i < A2.size(); ++i) f[i] += b_ * y * y * A2[i];
    for (double lambda : real_polynomial_roots(f)) {
      const double da = 1 - 2 * a_ * lambda, db = 1 - 2 * b_ * lambda;
      if (std::abs(da) > 1e-12 && std::abs(db) > 1e-12) consider(x / da, y / db);
    }
    // Degenerate stationary points, where a denominator vanishes (p on a symmetry plane,
    // beyond the centre of curvature): lambda = 1 / (2a) leaves u free on a curve.
    degenerate_candidates(a_, b_, x, y, z, [&](double u, double v) { consider(u, v); });
    degenerate_candidates(b_, a_, y, x, z, [&](double v, double u) { consider(u, v); });

    // Edges u = +-w (and v = +-w): the curve (w, v, c + b v^2); d/dv of the squared
    // distance vanishes on the cubic -2b^2 v^3 + (2b(z - c) - 1) v + y = 0.
    for (double side : {-w_, w_}) {
      const double cu = a_ * w_ * w_, cv = b_ * w_ * w_;
      for (double v : real_polynomial_roots({y, 2 * b_ * (z - cu) - 1, 0.0, -2 * b_ * b_}))
        consider(side, v);
      for (double u : real_polynomial_roots({x, 2 * a_ * (z - cv) - 1, 0.0, -2 * a_ * a_}))
        consider(u, side);
      // Linear cases (b or a zero) and the corners.
      if (b_ == 0.0) consider(side, y);
      if (a_ == 0.0) consider(x, side);
      consider(side, -w_);
      consider(side, w_);
    }
    return best;
  }

  // With lambda = 1 / (2 a1): coordinate 2 is fixed by 1 - 2 a2 lambda (unless that also
  // vanishes) and coordinate 1 follows from the surface equation.
  template <class Emit>
  static void degenerate_candidates(double a1, double a2, double x1, double x2, double z,
                                    Emit emit) {
    if (a1 == 0.0) return;
    const double lambda = 1 / (2 * a1);
    const double d2 = 1 - 2 * a2 * lambda;
    if (std::abs(d2) > 1e-12) {
      const double u2 = x2 / d2;
      const double sq = (z - lambda - a2 * u2 * u2) / a1;
      if (sq >= 0.0) {
        emit(std::sqrt(sq), u2);
        emit(-std::sqrt(sq), u2);
      }
    } else {  // a1 == a2: a circle of closest points; take the one towards p
      const double sq = (z - lambda) / a1;
      if (sq < 0.0) return;
      const double rho = std::sqrt(sq), len = std::hypot(x1, x2);
      if (len > 0.0)
        emit(rho * x1 / len, rho * x2 / len);
      else
        emit(rho, 0.0);
    }
  }

  double a_, b_, w_;
  double area_ = 0.0;
};

}  // namespace

std::unique_ptr<Shape> make_paraboloid(double a, double b, double half_width) {
  return std::make_unique<Paraboloid>(a, b, half_width);
}

}  // namespace pointjet
