// The reference jet fit (SPEC 1, R2-R4): the one place of this math on the CPU path.
// kernels/jets.cl ports it step by step; the step numbers below are SPEC 1's.
#include <pointjet/errors.hpp>
#include <pointjet/jets.hpp>

#include "core/local_pca.hpp"
#include "core/parallel.hpp"
#include "reference/jet_linalg.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pointjet {

namespace {

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Collinear (or coincident) neighbourhoods: the middle PCA eigenvalue vanishes relative
// to the largest, so no plane is defined.
constexpr double kMinPlaneSpread = 1e-12;
// sigma_n below this fraction of s_d is rounding error, not noise (clean data): robust
// weights and the R4 quality then use this floor instead of amplifying that error.
constexpr double kSigmaFloor = 1e-3;

// Design rows in local coordinates: step 3's quadric and step 5's Monge fit.
Vec6 quadric_row(double x, double y) {
  Vec6 r;
  r << 1, x, y, x * x, x * y, y * y;
  return r;
}
Vec4 monge_row(double x, double y) {
  Vec4 r;
  r << 1, x * x, x * y, y * y;
  return r;
}

// R4: q = exp(-max(0, f - f_noise) / tau). f_noise is the rejected fraction that pure
// Gaussian noise of sigma_n produces with the Welsch weight (r ~ N(0, sigma^2):
// E[1 - exp(-r^2 / (c sigma)^2)] = 1 - 1 / sqrt(1 + 2 / c^2)); only the excess over it says
// "this neighbourhood holds points that are not on the point's surface".
double robust_quality_from_rejected(double fraction) {
  return std::exp(-fraction / 0.2);
}

struct FitSettings {
  int frame_iterations = 4;
  double weight_scale = 0;   // R3: c_r sigma_n in world units; 0 = Gaussian weights only
  double quality_scale = 0;  // R4: c_r sigma_n (floored); used when robust_quality
  bool robust_quality = false;
  double sd = 0;             // paper quality (step 7)
  bool quality = true;
  bool noise_sample = false; // R2: also compute the point's noise sample
};

struct PointFit {
  Jet jet;
  double noise_sample = -1;  // < 0: none (degenerate neighbourhood)
};

// Fits one neighbourhood. Holds per-thread scratch space so that the loop allocates once
// per chunk.
class NeighborhoodFitter {
 public:
  explicit NeighborhoodFitter(int k) : k_(k), u_(k), loc_(k), w_(k), rho_(k), v_(k) {}

  // The best lower-order fit of a neighbourhood: its PCA plane, through p_i + offset e_z.
  struct Plane {
    Vec3 point;
    Mat3 frame;
    double offset;
  };

  PointFit fit(const Points& points, const Index* row, const FitSettings& s) {
    PointFit out;
    Jet& jet = out.jet;
    const Vec3& p = points[std::size_t(row[0])];
    jet.origin = p;

    // Step 1: weights. Coordinates relative to p_i and divided by r_i from here on (step 3's
    // scaling, applied throughout so that every threshold is scale-free).
    double r = 0;
    for (int m = 0; m < k_; ++m) r = std::max(r, (points[std::size_t(row[m])] - p).norm());
    if (!(r > 0) || !std::isfinite(r)) return degenerate(out);  // all neighbours coincide
    for (int m = 0; m < k_; ++m) {
      u_[m] = (points[std::size_t(row[m])] - p) / r;
      w_[m] = detail::gaussian_weight(u_[m].squaredNorm());
    }

    // Step 2: initial frame from the weighted PCA.
    const detail::LocalPca pca = detail::weighted_pca(u_.data(), w_.data(), k_);
    if (!pca.frame.allFinite()) return degenerate(out);
    jet.frame = pca.frame;
    if (!(pca.eigenvalues[1] > kMinPlaneSpread * pca.eigenvalues[2])) return degenerate(out);  // collinear
    // The fallback for a defined plane whose quadric is not (SPEC 1, degenerate): the PCA
    // plane through the weighted centroid.
    const Plane plane{p, pca.frame, pca.centroid.dot(pca.frame.col(2)) * r};

    // Steps 3-4: fit the quadric, tilt the frame onto its normal, repeat.
    const bool robust = s.weight_scale > 0;
    std::fill(rho_.begin(), rho_.end(), 1.0);
    Mat3 frame = pca.frame;
    for (int it = 0; it < s.frame_iterations; ++it) {
      to_local(frame);
      Vec6 beta;
      // R3: from the second iteration on, the previous fit's residuals reweight (IRLS). If
      // they leave too few points to fit, this iteration falls back to Gaussian weights.
      const bool use_rho = robust && it > 0;
      if (!fit_quadric(use_rho, beta) && !(use_rho && fit_quadric(false, beta)))
        return plane_fallback(out, plane);
      if (robust) {
        for (int m = 0; m < k_; ++m) {
          const double res = (loc_[m].z() - quadric_row(loc_[m].x(), loc_[m].y()).dot(beta)) * r;
          const double t = res / s.weight_scale;
          rho_[m] = std::exp(-t * t);
        }
      }
      // Step 4: the fit's normal (-a, -b, 1), reached by the minimal rotation; o stays p_i.
      // a, b are slopes: the 1/r scaling leaves them unchanged.
      const Vec3 n_local = Vec3(-beta[1], -beta[2], 1.0).normalized();
      frame = frame * detail::rotation_from_z(n_local);
    }

    // Step 5: the final 4-parameter fit, normal fixed (robust weights of the last fit).
    to_local(frame);
    Vec4 g;
    const bool use_rho = robust && s.frame_iterations > 0;
    if (!fit_monge(use_rho, g) && !(use_rho && fit_monge(false, g))) return plane_fallback(out, plane);
    // Undo the scaling: z = c + d x^2 + e x y + f y^2 in world units.
    const double c = g[0] * r, d = g[1] / r, e = g[2] / r, f = g[3] / r;

    // Step 7 (before step 6 moves the origin): quality from the final fit's residuals.
    if (s.quality) jet.quality = quality(g, r, s);

    // R2: the noise sample of this point, from the plain fit in the final frame.
    if (s.noise_sample) out.noise_sample = noise_sample(c);

    // Step 6: Monge form. H = [[2d, e], [e, 2f]]; k1 >= k2 and the angle of k1's direction.
    const double mean = d + f, radius = std::hypot(d - f, e);
    const double theta = 0.5 * std::atan2(e, d - f);
    const Vec3 ez = frame.col(2);
    const Vec3 ex = std::cos(theta) * frame.col(0) + std::sin(theta) * frame.col(1);
    jet.frame.col(0) = ex;
    jet.frame.col(1) = ez.cross(ex);
    jet.frame.col(2) = ez;
    jet.k1 = mean + radius;
    jet.k2 = mean - radius;
    jet.offset = c;
    jet.origin = p + c * ez;
    jet.degenerate = false;
    if (!(jet.frame.allFinite() && jet.origin.allFinite() && std::isfinite(jet.k1) &&
          std::isfinite(jet.k2) && std::isfinite(jet.quality)))
      return plane_fallback(out, plane);
    return out;
  }

 private:
  void to_local(const Mat3& frame) {
    for (int m = 0; m < k_; ++m) loc_[m] = frame.transpose() * u_[m];
  }
  // Fit weights: Gaussian, times the robust weights when asked.
  const std::vector<double>& weights(bool use_rho) {
    for (int m = 0; m < k_; ++m) v_[m] = use_rho ? w_[m] * rho_[m] : w_[m];
    return v_;
  }

  // Step 3: min sum v (z - (c + a x + b y + d x^2 + e x y + f y^2))^2, normal equations.
  bool fit_quadric(bool use_rho, Vec6& beta) {
    const auto& v = weights(use_rho);
    Mat6 A = Mat6::Zero();
    Vec6 rhs = Vec6::Zero();
    for (int m = 0; m < k_; ++m) {
      const Vec6 phi = quadric_row(loc_[m].x(), loc_[m].y());
      A.noalias() += v[m] * phi * phi.transpose();
      rhs.noalias() += v[m] * loc_[m].z() * phi;
    }
    return detail::solve_normal_equations<6>(A, rhs, beta);
  }

  // Step 5: min sum v (z - (c + d x^2 + e x y + f y^2))^2.
  bool fit_monge(bool use_rho, Vec4& g) {
    const auto& v = weights(use_rho);
    Mat4 A = Mat4::Zero();
    Vec4 rhs = Vec4::Zero();
    for (int m = 0; m < k_; ++m) {
      const Vec4 phi = monge_row(loc_[m].x(), loc_[m].y());
      A.noalias() += v[m] * phi * phi.transpose();
      rhs.noalias() += v[m] * loc_[m].z() * phi;
    }
    return detail::solve_normal_equations<4>(A, rhs, g);
  }

  // Residuals n_m = h(x_m, y_m) - z_m of the final fit, world units.
  double residual(const Vec4& g, int m, double r) const {
    return (monge_row(loc_[m].x(), loc_[m].y()).dot(g) - loc_[m].z()) * r;
  }

  double quality(const Vec4& g, double r, const FitSettings& s) const {
    if (!s.robust_quality) {
      // Step 7 (paper): cost = sum w exp(-s_d^2 / n^2), q = exp(-cost).
      double cost = 0;
      for (int m = 0; m < k_; ++m) {
        const double n = residual(g, m, r);
        if (n != 0) cost += w_[m] * std::exp(-(s.sd * s.sd) / (n * n));
      }
      return std::exp(-cost);
    }
    // R4: the fraction of the neighbourhood's Gaussian weight that the robust residual
    // weights reject, sum w (1 - exp(-(n / (c_r sigma_n))^2)) / sum w: independent of k.
    double rejected = 0, total = 0;
    for (int m = 0; m < k_; ++m) {
      const double t = residual(g, m, r) / s.quality_scale;
      rejected += w_[m] * (1.0 - std::exp(-t * t));
      total += w_[m];
    }
    return robust_quality_from_rejected(rejected / total);
  }

  // R2: |c| / sd(r_0 / sigma), with A = X^T W X, B = X^T W^2 X of the plain quadric fit in
  // the final frame. The point sits at (0, 0) (design row e_0, weight 1) and its residual
  // is -c, so Var(r_0) = sigma^2 (1 - 2 [A^-1]_00 + e_0^T A^-1 B A^-1 e_0).
  double noise_sample(double c) const {
    Mat6 A = Mat6::Zero(), B = Mat6::Zero();
    for (int m = 0; m < k_; ++m) {
      const Vec6 phi = quadric_row(loc_[m].x(), loc_[m].y());
      A.noalias() += w_[m] * phi * phi.transpose();
      B.noalias() += (w_[m] * w_[m]) * phi * phi.transpose();
    }
    Vec6 z;
    if (!detail::solve_normal_equations<6>(A, Vec6::Unit(0), z)) return -1;
    const double factor = 1.0 - 2.0 * z[0] + z.dot(B * z);
    return factor > 0 ? std::abs(c) / std::sqrt(factor) : -1;
  }

  // SPEC 1, degenerate: keep the point, any unit normal (the PCA one when defined), zero
  // curvature, q = 0.
  static PointFit& degenerate(PointFit& out) {
    if (!out.jet.frame.allFinite()) out.jet.frame = Mat3::Identity();
    out.jet.k1 = out.jet.k2 = 0;
    out.jet.quality = 0;
    out.jet.offset = 0;
    out.jet.degenerate = true;
    return out;
  }
  // SPEC 1, degenerate, when a plane is defined: p_i moved onto its PCA plane.
  static PointFit& plane_fallback(PointFit& out, const Plane& plane) {
    out.jet.frame = plane.frame;
    degenerate(out);
    out.jet.offset = plane.offset;
    out.jet.origin = plane.point + plane.offset * plane.frame.col(2);
    out.noise_sample = -1;
    return out;
  }

  int k_;
  std::vector<Vec3> u_, loc_;
  std::vector<double> w_, rho_, v_;
};

}  // namespace

namespace {

FitSettings settings_for(const JetParams& params, double sd, double sigma_n) {
  if (params.frame_iterations < 0)
    throw InputError("frame_iterations = " + std::to_string(params.frame_iterations) + " must be >= 0");
  if (!(params.robust_c > 0)) throw InputError("robust_c must be > 0");
  if (!(sd >= 0) || !std::isfinite(sd)) throw InputError("the sampling distance must be finite and >= 0");
  if (!(sigma_n >= 0) || !std::isfinite(sigma_n)) throw InputError("sigma_n must be finite and >= 0");
  FitSettings s;
  s.frame_iterations = params.frame_iterations;
  s.sd = sd;
  if (params.profile == Profile::Robust) {
    const double sigma = std::max(sigma_n, kSigmaFloor * sd);
    s.weight_scale = sigma_n > 0 ? params.robust_c * sigma : 0.0;
    s.quality_scale = params.robust_c * sigma;
    s.robust_quality = s.quality_scale > 0;
  }
  return s;
}

void check_table(const Points& points, const NeighborTable& table) {
  if (table.n != points.size() || table.k < 3 || table.index.size() != table.n * std::size_t(table.k))
    throw InputError("the neighbour table (" + std::to_string(table.n) + " x " + std::to_string(table.k) +
                     ") does not match the " + std::to_string(points.size()) + " points");
}

}  // namespace

JetSet estimate_jets(const Points& points, const NeighborTable& table, const JetParams& params,
                     double sd, double sigma_n, const RunOptions& run) {
  check_table(points, table);
  const FitSettings s = settings_for(params, sd, sigma_n);
  JetSet out;
  out.jets.resize(points.size());
  out.sd = sd;
  out.sigma_n = s.weight_scale > 0 ? s.weight_scale / params.robust_c : 0.0;
  detail::parallel_for(points.size(), run.threads, [&](std::size_t begin, std::size_t end) {
    NeighborhoodFitter fitter(table.k);
    for (std::size_t i = begin; i < end; ++i) out.jets[i] = fitter.fit(points, table.row(i), s).jet;
  }, run.progress, "jets");
  out.degenerate = std::size_t(std::count_if(out.jets.begin(), out.jets.end(),
                                             [](const Jet& j) { return j.degenerate; }));
  return out;
}

std::vector<double> jet_noise_samples(const Points& points, const NeighborTable& table,
                                      const JetParams& params, const RunOptions& run) {
  check_table(points, table);
  FitSettings s = settings_for(params, 0.0, 0.0);
  s.weight_scale = 0;  // R2 uses the plain (non-robust) jets
  s.quality = false;
  s.noise_sample = true;
  std::vector<double> samples(points.size(), -1.0);
  detail::parallel_for(points.size(), run.threads, [&](std::size_t begin, std::size_t end) {
    NeighborhoodFitter fitter(table.k);
    for (std::size_t i = begin; i < end; ++i) samples[i] = fitter.fit(points, table.row(i), s).noise_sample;
  }, run.progress, "noise");
  return samples;
}

double noise_level(std::vector<double> samples) {
  samples.erase(std::remove_if(samples.begin(), samples.end(), [](double v) { return !(v >= 0); }),
                samples.end());
  if (samples.empty()) return 0;
  const auto mid = samples.begin() + std::ptrdiff_t(samples.size() / 2);
  std::nth_element(samples.begin(), mid, samples.end());
  return 1.4826 * *mid;
}

}  // namespace pointjet
