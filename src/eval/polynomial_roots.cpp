#include "eval/polynomial_roots.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace pointjet::detail {

std::vector<double> polynomial_multiply(const std::vector<double>& a,
                                        const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> out(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  return out;
}

namespace {

double evaluate(const std::vector<double>& c, double x, double* derivative) {
  double p = 0.0, dp = 0.0;
  for (std::size_t i = c.size(); i-- > 0;) {
    dp = dp * x + p;
    p = p * x + c[i];
  }
  *derivative = dp;
  return p;
}

double polish(const std::vector<double>& c, double x) {
  double dp = 0.0;
  double best = x, best_abs = std::abs(evaluate(c, x, &dp));
  for (int it = 0; it < 8 && best_abs > 0.0; ++it) {
    const double p = evaluate(c, x, &dp);
    if (dp == 0.0 || !std::isfinite(p)) break;
    x -= p / dp;
    const double v = std::abs(evaluate(c, x, &dp));
    if (!(v < best_abs)) break;
    best = x;
    best_abs = v;
  }
  return best;
}

}  // namespace

std::vector<double> real_polynomial_roots(std::vector<double> c) {
  double scale = 0.0;
  for (double v : c) scale = std::max(scale, std::abs(v));
  if (scale == 0.0) return {};
  // A leading coefficient this small relative to the others only moves roots to
  // infinity, far outside every shape.
  while (!c.empty() && std::abs(c.back()) <= 1e-15 * scale) c.pop_back();
  const int degree = int(c.size()) - 1;
  if (degree < 1) return {};
  if (degree == 1) return {-c[0] / c[1]};

  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(degree, degree);
  for (int i = 1; i < degree; ++i) companion(i, i - 1) = 1.0;
  for (int i = 0; i < degree; ++i) companion(i, degree - 1) = -c[i] / c[degree];
  Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, false);
  std::vector<double> roots;
  for (int i = 0; i < degree; ++i) {
    const std::complex<double> z = solver.eigenvalues()[i];
    if (std::abs(z.imag()) <= 1e-4 * (1.0 + std::abs(z.real())))
      roots.push_back(polish(c, z.real()));
  }
  return roots;
}

}  // namespace pointjet::detail
