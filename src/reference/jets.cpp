// The reference jet fit (docs/method.md §2-§5): the one place of this math on the CPU
// path. kernels/jets.cl ports it step by step. The steps of the paper's fit (§3): 1
// Gaussian weights, 2 initial (PCA) frame, 3 quadric fit, 4 frame refinement, 5 final
// fit, 6 Monge form, 7 quality (§4).
//
// All coordinates of a neighbourhood are taken relative to p_i and divided by r_i (step
// 3's scaling, applied from the start), so every threshold below is scale-free.
#include <pointjet/errors.hpp>
#include <pointjet/jets.hpp>

#include "core/local_pca.hpp"
#include "core/method_constants.hpp"
#include "core/parallel.hpp"
#include "core/stage_setup.hpp"
#include "reference/jet_linalg.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace pointjet {

namespace {

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Collinear (or coincident) neighbourhoods: the middle PCA eigenvalue vanishes relative
// to the largest, so no plane is defined.
constexpr double kMinPlaneSpread = 1e-12;
// kSigmaFloor, the side selection's kSplitDirections / kPlaneIterations /
// kMinPlaneSupport, the quality's kQualityTau and the noise sample's kSelection /
// kMaxUnseen: core/method_constants.hpp (kernels/jets.cl receives the same values).
using detail::kMaxUnseen;
using detail::kMinPlaneSupport;
using detail::kPlaneIterations;
using detail::kQualityTau;
using detail::kSelection;
using detail::kSplitDirections;

const double kPi = std::acos(-1.0);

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

// Welsch weight of a residual t (already divided by c_r sigma_n).
double welsch(double t) { return std::exp(-t * t); }

bool plane_defined(const detail::LocalPca& pca) {
  return pca.frame.allFinite() && pca.eigenvalues[1] > kMinPlaneSpread * pca.eigenvalues[2];
}

struct FitSettings {
  int frame_iterations = 4;
  double robust_scale = 0;  // §3: c_r sigma_n, world units; 0 = Gaussian weights only
  double noise_sigma = 0;   // §4: sigma_n (floored), world units
  bool robust_quality = false;
  double sd = 0;  // paper quality (step 7)
  bool quality = true;
  bool noise_sample = false;  // §2: also compute the point's noise sample
  bool scale_test = false;    // §3, "Scale": also compute the fit's residual variance
};

struct PointFit {
  Jet jet;
  double noise_sample = -1;   // < 0: none (degenerate neighbourhood)
  double offset_sample = -1;  // §2, the filters' range widths: |c| over its leverage
  double fit_variance = -1;   // §3, "Scale": energy / dof of the final fit; -1: none
};

// Fits one neighbourhood: the first `base` entries of a row, and the entries from there to
// k (at most `capacity`) with the share `wide` in [0, 1] (§3, "Scale": their weights
// times `wide`, and r_i the radius of the base entries moved by `wide` towards that of
// all k). Holds per-thread scratch space so that the loop allocates once per chunk.
class NeighborhoodFitter {
 public:
  explicit NeighborhoodFitter(int capacity)
      : u_(std::size_t(capacity)),
        loc_(std::size_t(capacity)),
        w_(std::size_t(capacity)),
        plane_rho_(std::size_t(capacity)),
        fit_rho_(std::size_t(capacity)),
        v_(std::size_t(capacity)) {}

  PointFit fit(const Points& points, const Index* row, int k, int base, double wide,
               const FitSettings& s) {
    k_ = wide > 0 ? k : base;
    PointFit out;
    Jet& jet = out.jet;
    const Vec3& p = points[std::size_t(row[0])];
    jet.origin = p;

    // Step 1: Gaussian weights w = exp(-|q - p|^2 / r^2).
    double r_base = 0, r_all = 0;
    for (int m = 0; m < k_; ++m) {
      const double d = (points[std::size_t(row[m])] - p).norm();
      if (m < base) r_base = std::max(r_base, d);
      r_all = std::max(r_all, d);
    }
    const double r = r_base + wide * (r_all - r_base);
    if (!(r > 0) || !std::isfinite(r)) return degenerate(out);  // all neighbours coincide
    r_ = r;
    for (int m = 0; m < k_; ++m) {
      u_[m] = (points[std::size_t(row[m])] - p) / r;
      w_[m] = detail::gaussian_weight(u_[m].squaredNorm()) * (m < base ? 1.0 : wide);
    }

    // Step 2: the initial frame from the weighted PCA.
    const detail::LocalPca pca = detail::weighted_pca(u_.data(), w_.data(), k_);
    jet.frame = pca.frame.allFinite() ? pca.frame : Mat3::Identity();
    if (!plane_defined(pca)) return degenerate(out);  // collinear
    // Fallback when the quadric is not defined (§3, degenerate): the PCA plane.
    const Plane plane{p, pca.frame, pca.centroid.dot(pca.frame.col(2)) * r};

    const bool robust = s.robust_scale > 0;
    std::fill(plane_rho_.begin(), plane_rho_.begin() + k_, 1.0);
    std::fill(fit_rho_.begin(), fit_rho_.begin() + k_, 1.0);
    Mat3 frame = pca.frame;
    // §3, side selection: start from the plane that the most neighbours support.
    if (robust) frame = select_side(pca, s);

    // Steps 3-4: fit the quadric, tilt the frame onto its normal, repeat.
    for (int it = 0; it < s.frame_iterations; ++it) {
      to_local(frame);
      Vec6 beta;
      // §3: robust weights w * plane_rho * fit_rho, fit_rho from the previous fit's
      // residuals (IRLS, so 1 in the first round). If they leave too few points for a
      // quadric, this round uses the Gaussian weights alone.
      if (!fit_quadric(robust, beta) && !(robust && fit_quadric(false, beta)))
        return plane_fallback(out, plane);
      if (robust) {
        for (int m = 0; m < k_; ++m) {
          const double res = (loc_[m].z() - quadric_row(loc_[m].x(), loc_[m].y()).dot(beta)) * r;
          fit_rho_[m] = welsch(res / s.robust_scale);
        }
      }
      // Step 4: the fit's normal (-a, -b, 1), reached by the minimal rotation; o stays p_i.
      // a and b are slopes, unchanged by the 1/r scaling.
      frame = frame * detail::rotation_from_z(Vec3(-beta[1], -beta[2], 1.0).normalized());
    }

    // Step 5: the final 4-parameter fit with the normal fixed (same robust weights).
    to_local(frame);
    Vec4 g;
    if (!fit_monge(robust, g) && !(robust && fit_monge(false, g)))
      return plane_fallback(out, plane);
    // Undo the scaling: z = c + d x^2 + e x y + f y^2 in world units.
    const double c = g[0] * r, d = g[1] / r, e = g[2] / r, f = g[3] / r;

    // Step 7 (before step 6 moves the origin): quality from the final fit's residuals.
    if (s.quality) jet.set_log_quality(log_quality(g, s));
    // §2: the point's noise samples, in the final frame.
    if (s.noise_sample) {
      Mat6 A, B;
      plain_moments(A, B);
      out.offset_sample = offset_sample(c, A, B);  // -1 also when A is ill-conditioned
      out.noise_sample = out.offset_sample >= 0 ? noise_sample(g, A, B) : -1;
      if (out.noise_sample < 0) out.offset_sample = -1;
    }
    if (s.scale_test) {
      Mat6 A, B;
      plain_moments(A, B);
      const ResidualEnergy re = residual_energy(g, Eigen::LDLT<Mat6>(A).solve(B));
      if (re.dof > 0 && std::isfinite(re.energy)) out.fit_variance = re.energy / re.dof;
    }

    // Step 6: Monge form. H = [[2d, e], [e, 2f]]: k1 >= k2 and the angle of k1's direction.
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
          std::isfinite(jet.k2) && std::isfinite(jet.quality) && !std::isnan(jet.log_quality)))
      return plane_fallback(out, plane);
    return out;
  }

 private:
  // A plane in scaled local coordinates: its PCA frame (normal = column 2) and a point.
  struct Plane {
    Vec3 point;  // world: p_i (for the fallback)
    Mat3 frame;
    double offset;  // world: signed distance of the plane from p_i along the normal
  };

  // §3, side selection. A quadric bends over a crease and fits both sides within the
  // noise, so IRLS on the quadric alone never leaves the blend. A plane cannot bend: the
  // candidates are the PCA plane and the PCA planes of the half-neighbourhoods cut by
  // lines through p_i in kSplitDirections tangent directions (next to a crease, the half
  // away from it lies on one side only). The one with the largest Welsch support
  // sum w exp(-(d / (c_r sigma_n))^2) wins, is polished by kPlaneIterations IRLS rounds,
  // and its Welsch weights (plane_rho) stay on in every later fit, so that the quadric
  // cannot creep back over the crease. Measured on a noisy cube (k = 25), median normal
  // error within 1 s_d of an edge: 33 -> 17 degrees at 0.2 s_d of noise, 35.4 -> 34.3 at
  // 0.5 s_d. Returns the frame to start step 3 from, oriented like the PCA frame.
  Mat3 select_side(const detail::LocalPca& pca, const FitSettings& s) {
    Vec3 best_point = pca.centroid;
    Mat3 best = pca.frame;
    double best_support = plane_support(best_point, best.col(2), s);
    for (int d = 0; d < kSplitDirections; ++d) {
      const double angle = kPi * d / kSplitDirections;
      const Vec3 cut = std::cos(angle) * pca.frame.col(0) + std::sin(angle) * pca.frame.col(1);
      for (int side = -1; side <= 1; side += 2) {
        for (int m = 0; m < k_; ++m) v_[m] = side * u_[m].dot(cut) >= 0 ? w_[m] : 0.0;
        const detail::LocalPca half = detail::weighted_pca(u_.data(), v_.data(), k_);
        if (!plane_defined(half)) continue;
        const double support = plane_support(half.centroid, half.frame.col(2), s);
        if (support > best_support) {
          best_support = support;
          best = half.frame;
          best_point = half.centroid;
        }
      }
    }
    for (int it = 0; it < kPlaneIterations; ++it) {
      set_plane_rho(best_point, best.col(2), s);
      for (int m = 0; m < k_; ++m) v_[m] = w_[m] * plane_rho_[m];
      const detail::LocalPca polished = detail::weighted_pca(u_.data(), v_.data(), k_);
      if (!plane_defined(polished)) break;
      best = polished.frame;
      best_point = polished.centroid;
    }
    set_plane_rho(best_point, best.col(2), s);
    // A plane that most of the neighbourhood does not support is no model of it (a surface
    // curved well beyond the noise, clean data): then no side is selected.
    double support = 0, total = 0;
    for (int m = 0; m < k_; ++m) {
      support += w_[m] * plane_rho_[m];
      total += w_[m];
    }
    if (support < kMinPlaneSupport * total) {
      std::fill(plane_rho_.begin(), plane_rho_.begin() + k_, 1.0);
      return pca.frame;
    }
    if (best.col(2).dot(pca.frame.col(2)) < 0) {  // keep the frame right-handed
      best.col(2) = -best.col(2);
      best.col(1) = -best.col(1);
    }
    return best;
  }

  // Welsch support of the plane through `point` with normal n.
  double plane_support(const Vec3& point, const Vec3& n, const FitSettings& s) const {
    double sum = 0;
    for (int m = 0; m < k_; ++m)
      sum += w_[m] * welsch((u_[m] - point).dot(n) * r_ / s.robust_scale);
    return sum;
  }
  void set_plane_rho(const Vec3& point, const Vec3& n, const FitSettings& s) {
    for (int m = 0; m < k_; ++m)
      plane_rho_[m] = welsch((u_[m] - point).dot(n) * r_ / s.robust_scale);
  }

  void to_local(const Mat3& frame) {
    for (int m = 0; m < k_; ++m) loc_[m] = frame.transpose() * u_[m];
  }
  // Fit weights: Gaussian, times the robust weights (§3) when asked.
  const std::vector<double>& weights(bool robust) {
    for (int m = 0; m < k_; ++m) v_[m] = robust ? w_[m] * plane_rho_[m] * fit_rho_[m] : w_[m];
    return v_;
  }

  // Step 3: min sum v (z - (c + a x + b y + d x^2 + e x y + f y^2))^2, normal equations.
  bool fit_quadric(bool robust, Vec6& beta) {
    const auto& v = weights(robust);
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
  bool fit_monge(bool robust, Vec4& g) {
    const auto& v = weights(robust);
    Mat4 A = Mat4::Zero();
    Vec4 rhs = Vec4::Zero();
    for (int m = 0; m < k_; ++m) {
      const Vec4 phi = monge_row(loc_[m].x(), loc_[m].y());
      A.noalias() += v[m] * phi * phi.transpose();
      rhs.noalias() += v[m] * loc_[m].z() * phi;
    }
    return detail::solve_normal_equations<4>(A, rhs, g);
  }

  // Residual n_m = h(x_m, y_m) - z_m of the final fit, world units.
  double residual(const Vec4& g, int m) const {
    return (monge_row(loc_[m].x(), loc_[m].y()).dot(g) - loc_[m].z()) * r_;
  }

  // ln q (the jet keeps both, Jet::log_quality).
  double log_quality(const Vec4& g, const FitSettings& s) const {
    if (!s.robust_quality) {
      // Step 7 (paper): cost = sum w exp(-s_d^2 / n^2), q = exp(-cost).
      double cost = 0;
      for (int m = 0; m < k_; ++m) {
        const double n = residual(g, m);
        if (n != 0) cost += w_[m] * std::exp(-(s.sd * s.sd) / (n * n));
      }
      return -cost;
    }
    // §4: the residual energy of the (robust) fit in units of what noise sigma_n alone
    // would leave, E = sum w n^2 / (sigma_n^2 (sum w - tr(A^-1 B))) (residual_energy()), so
    // E = 1 on average on a smooth noisy surface, for any k (it is a weighted mean).
    // Gaussian weights: the neighbours the robust fit rejects (the far side of a crease,
    // outliers) count against the quality. q = exp(-max(0, E - 1) / tau).
    Mat6 A, B;
    plain_moments(A, B);
    const ResidualEnergy re = residual_energy(g, Eigen::LDLT<Mat6>(A).solve(B));
    if (!(re.dof > 0) || !(s.noise_sigma > 0))
      return re.energy == 0 ? 0.0 : -std::numeric_limits<double>::infinity();
    const double e = re.energy / (s.noise_sigma * s.noise_sigma * re.dof);
    return -std::max(0.0, e - 1.0) / kQualityTau;
  }

  // §2 and §4: the Gaussian-weighted residual energy of the final fit g, sum w n^2, and
  // its degrees of freedom, dof = sum w - tr(A^-1 B), A = X^T W X and B = X^T W^2 X of the
  // plain quadric in the final frame (tr(A^-1 B) is the fit's effective number of
  // parameters). For a linear smoother with residuals r = (I - H) y, H = X A^-1 X^T W, and
  // noise of variance sigma^2: E[sum w r^2] = sigma^2 (tr W - 2 tr(W H) + tr(H^T W H)) =
  // sigma^2 (sum w - tr(A^-1 B)), so energy / dof is unbiased for sigma^2 on a quadric.
  struct ResidualEnergy {
    double energy = 0, dof = 0;
  };
  // AB = A^-1 B (noise_sample needs the matrix, quality only its trace).
  ResidualEnergy residual_energy(const Vec4& g, const Mat6& AB) const {
    ResidualEnergy out;
    double total = 0;
    for (int m = 0; m < k_; ++m) {
      const double n = residual(g, m);
      out.energy += w_[m] * n * n;
      total += w_[m];
    }
    out.dof = total - AB.trace();
    return out;
  }

  // A = X^T W X and B = X^T W^2 X of the plain (Gaussian-weighted) quadric in the current
  // local frame.
  void plain_moments(Mat6& A, Mat6& B) const {
    A.setZero();
    B.setZero();
    for (int m = 0; m < k_; ++m) {
      const Vec6 phi = quadric_row(loc_[m].x(), loc_[m].y());
      A.noalias() += w_[m] * phi * phi.transpose();
      B.noalias() += (w_[m] * w_[m]) * phi * phi.transpose();
    }
  }

  // §2: the point's noise sample from its plain jet's final fit: s^2 = energy / dof (see
  // residual_energy(); unbiased for sigma^2), calibrated so that its median over points
  // is sigma (noise_level() takes the plain median):
  //  - s^2 is a quadratic form of the noise, sigma^2 e^T M e / dof, M = W - W X A^-1 X^T W;
  //    it is close to sigma^2 chi2_nu / nu with nu = tr(M)^2 / tr(M^2) (Satterthwaite),
  //    tr(M) = dof, tr(M^2) = sum w^2 - 2 tr(A^-1 C) + tr((A^-1 B)^2), C = X^T W^3 X.
  //    Its median is (1 - 2 / (9 nu))^3 (Wilson-Hilferty): nu ~ 16 at k = 25 (median
  //    0.958 sigma^2), more for larger k;
  //  - the k-NN picks, at the rim of the neighbourhood, the neighbours nearer the point's
  //    own height: the energy sees (1 - kSelection (s / r_i)^2) of the noise variance.
  // It reads the scatter of the whole neighbourhood about the jet, so it still sees the
  // noise left after a filtering pass, when the point itself lies on its jet (its offset
  // c ~ 0). -1: no sample (no degrees of freedom left).
  double noise_sample(const Vec4& g, const Mat6& A, const Mat6& B) const {
    const Eigen::LDLT<Mat6> ldlt(A);
    const Mat6 AB = ldlt.solve(B);
    const ResidualEnergy re = residual_energy(g, AB);
    if (!(re.dof > 0) || !std::isfinite(re.energy)) return -1;
    Mat6 C = Mat6::Zero();
    double w2 = 0;
    for (int m = 0; m < k_; ++m) {
      const Vec6 phi = quadric_row(loc_[m].x(), loc_[m].y());
      C.noalias() += (w_[m] * w_[m] * w_[m]) * phi * phi.transpose();
      w2 += w_[m] * w_[m];
    }
    const double trm2 = w2 - 2 * ldlt.solve(C).trace() + (AB * AB).trace();
    const double nu = trm2 > 0 ? re.dof * re.dof / trm2 : re.dof;
    const double h = 1 - 2 / (9 * nu);
    const double s2 = re.energy / re.dof;
    const double seen = std::max(1 - kMaxUnseen, 1 - kSelection * s2 / (r_ * r_));
    if (!(h > 0)) return -1;
    return std::sqrt(s2 / (h * h * h * seen));
  }

  // §2, the unit of the filters' range widths: |c| / sd(r_0 / sigma) with A, B of the
  // plain quadric fit in the final frame. The point sits at (0, 0) (design row e_0, weight
  // 1) and its residual is -c, so Var(r_0) = sigma^2 (1 - 2 [A^-1]_00 + e_0^T A^-1 B A^-1
  // e_0) (its own leverage). On a raw scan it reads the noise as noise_sample does; after
  // a filtering pass, which moves each point towards its predictors, it reads the
  // distance left between points and their jets (0.55-0.85 x noise_sample's level).
  double offset_sample(double c, const Mat6& A, const Mat6& B) const {
    Vec6 z;
    if (!detail::solve_normal_equations<6>(A, Vec6::Unit(0), z)) return -1;
    const double factor = 1.0 - 2.0 * z[0] + z.dot(B * z);
    return factor > 0 ? std::abs(c) / std::sqrt(factor) : -1;
  }

  // §3, degenerate: keep the point and a unit normal (the PCA one when defined),
  // zero curvature, q = 0.
  static PointFit& degenerate(PointFit& out) {
    out.jet.k1 = out.jet.k2 = 0;
    out.jet.set_quality(0);
    out.jet.offset = 0;
    out.jet.degenerate = true;
    out.noise_sample = out.offset_sample = -1;
    return out;
  }
  // §3, degenerate, when a plane is defined: p_i moved onto its PCA plane.
  static PointFit& plane_fallback(PointFit& out, const Plane& plane) {
    out.jet.frame = plane.frame;
    degenerate(out);
    out.jet.offset = plane.offset;
    out.jet.origin = plane.point + plane.offset * plane.frame.col(2);
    return out;
  }

  int k_ = 0;                                        // entries of the current neighbourhood
  double r_ = 1;                                     // r_i of the current neighbourhood
  std::vector<Vec3> u_, loc_;                        // scaled offsets; their local coordinates
  std::vector<double> w_, plane_rho_, fit_rho_, v_;  // Gaussian, §3 robust, combined weights
};

FitSettings settings_for(const JetParams& params, double sd, double sigma_n) {
  const detail::JetSetup j = detail::jet_setup(params, sd, sigma_n);
  FitSettings s;
  s.frame_iterations = j.frame_iterations;
  s.sd = j.sd;
  if (j.robust) {
    s.noise_sigma = j.noise_sigma;
    s.robust_scale = j.robust_scale;
    s.robust_quality = true;
  }
  return s;
}

void check_table(const Points& points, const NeighborTable& table) {
  if (table.n != points.size() || table.k < 3 ||
      table.index.size() != table.n * std::size_t(table.k))
    throw InputError("the neighbour table (" + std::to_string(table.n) + " x " +
                     std::to_string(table.k) + ") does not match the " +
                     std::to_string(points.size()) + " points");
  if (table.base() < 3 || table.base() > table.k ||
      (!table.jet_wide.empty() && table.jet_wide.size() != table.n))
    throw InputError("the neighbour table's base neighbourhood or jet shares do not match it");
  for (const float t : table.jet_wide)
    if (!(t >= 0 && t <= 1))
      throw InputError("the neighbour table's jet shares lie outside [0, 1]");
}

}  // namespace

JetSet estimate_jets(const Points& points, const NeighborTable& table, const JetParams& params,
                     double sd, double sigma_n, const RunOptions& run) {
  check_table(points, table);
  const FitSettings s = settings_for(params, sd, sigma_n);
  JetSet out;
  out.jets.resize(points.size());
  out.sd = sd;
  out.sigma_n = s.robust_scale > 0 ? s.noise_sigma : 0.0;  // JetSetup::reported_sigma
  detail::parallel_for(
      points.size(), run.threads,
      [&](std::size_t begin, std::size_t end) {
        NeighborhoodFitter fitter(table.k);
        for (std::size_t i = begin; i < end; ++i)
          out.jets[i] =
              fitter.fit(points, table.row(i), table.k, table.base(), double(table.jet_share(i)), s)
                  .jet;
      },
      run.progress, "jets");
  out.degenerate = std::size_t(
      std::count_if(out.jets.begin(), out.jets.end(), [](const Jet& j) { return j.degenerate; }));
  return out;
}

std::vector<float> select_jet_scales(const Points& points, const NeighborTable& table,
                                     const JetParams& params, double sigma_n,
                                     const RunOptions& run) {
  check_table(points, table);
  const int base = table.base();
  if (base == table.k) return {};
  if (!(sigma_n > 0) || !std::isfinite(sigma_n))
    throw InputError("select_jet_scales: sigma_n must be a finite number > 0");
  // §3, "Scale": the plain jet (Gaussian weights) of the whole row; sigma_n as the fit uses it.
  FitSettings s = settings_for(params, 0.0, 0.0);
  s.robust_scale = 0;
  s.quality = false;
  s.scale_test = true;
  const double variance = sigma_n * sigma_n;
  std::vector<float> out(points.size(), 0.0f);
  detail::parallel_for(
      points.size(), run.threads,
      [&](std::size_t begin, std::size_t end) {
        NeighborhoodFitter fitter(table.k);
        for (std::size_t i = begin; i < end; ++i) {
          const PointFit f = fitter.fit(points, table.row(i), table.k, table.k, 0.0, s);
          if (!f.jet.degenerate && f.fit_variance >= 0)
            out[i] = float(detail::wide_share(f.fit_variance / variance));
        }
      },
      run.progress, "scales");
  return out;
}

NoiseSamples jet_noise_samples(const Points& points, const NeighborTable& table,
                               const JetParams& params, const RunOptions& run) {
  check_table(points, table);
  FitSettings s = settings_for(params, 0.0, 0.0);
  s.robust_scale = 0;  // §2 reads the plain (non-robust) jets
  s.quality = false;
  s.noise_sample = true;
  NoiseSamples out;
  out.residual.assign(points.size(), -1.0);
  out.offset.assign(points.size(), -1.0);
  detail::parallel_for(
      points.size(), run.threads,
      [&](std::size_t begin, std::size_t end) {
        NeighborhoodFitter fitter(table.k);
        for (std::size_t i = begin; i < end; ++i) {
          const PointFit f = fitter.fit(points, table.row(i), table.base(), table.base(), 0.0, s);
          out.residual[i] = f.noise_sample;
          out.offset[i] = f.offset_sample;
        }
      },
      run.progress, "noise");
  return out;
}

namespace {
double scaled_median(std::vector<double> samples, double factor) {
  samples.erase(std::remove_if(samples.begin(), samples.end(), [](double v) { return !(v >= 0); }),
                samples.end());
  if (samples.empty()) return 0;
  const auto mid = samples.begin() + std::ptrdiff_t(samples.size() / 2);
  std::nth_element(samples.begin(), mid, samples.end());
  return factor * *mid;
}
}  // namespace

double noise_level(std::vector<double> samples) { return scaled_median(std::move(samples), 1.0); }

double noise_level(const NoiseSamples& samples) { return noise_level(samples.residual); }

// 1.4826: the median of |Gaussian| is 0.6745 sigma.
double offset_level(std::vector<double> samples) {
  return scaled_median(std::move(samples), 1.4826);
}

}  // namespace pointjet
