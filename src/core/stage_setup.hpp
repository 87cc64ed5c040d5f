// Internal: what a stage derives from its parameters before it touches a point, computed
// once here for every backend (docs/method.md §3, §7-§9). Each function validates its
// inputs (InputError naming the stage and the parameter) and returns a plain struct; the
// reference path evaluates it in double, the OpenCL host folds it into the kernels'
// float coefficients. Numbers the kernels need as compile-time constants are here too
// (method_constants.hpp) and reach them as build options.
#pragma once
#include <pointjet/filters.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/params.hpp>

#include <cstddef>

namespace pointjet::detail {

// ---- Jets (§3, §4) ----
struct JetSetup {
  int frame_iterations = 0;
  double sd = 0;
  bool robust = false;     // the robust profile's side selection, IRLS weights and quality
  double noise_sigma = 0;  // robust: sigma_n raised to its floor (the unit of quality)
  // robust: robust_c x noise_sigma, the Welsch weights' width; 0 = those weights are off
  // (sigma_n = 0 was passed, or JetParams::robust_weights is off).
  double robust_scale = 0;
  // The JetSet::sigma_n these jets report: noise_sigma where the weights are on, else 0.
  double reported_sigma() const { return robust_scale > 0 ? noise_sigma : 0.0; }
};
// Throws InputError when frame_iterations < 0, robust_c is not a positive finite number,
// or sd / sigma_n is negative or not finite.
JetSetup jet_setup(const JetParams& params, double sd, double sigma_n);

// ---- Filter weights (§7): W_ij = q_j exp(-(spatial + range + shock)) ----
struct WeightSetup {
  Profile profile = Profile::Robust;
  int k = 25;
  double sd = 0, sigma_f = 1, s0 = 0;
  bool use_quality = true;
  // Spatial exponent = d^2 x spatial_coef(), divided by r_i^2 in the robust profile.
  // paper: 1 / (k sigma_f s_d^2); robust: 1 / (2 sigma_f^2).
  double spatial_coef() const;
  // Shock exponent = shock_coef() x ||Gamma_j||_F^2 = s0 s_d^2 (k1^2 + k2^2) / 4 (§11).
  double shock_coef() const { return s0 * sd * sd; }
};

// A range term on a raw influence distance. paper: delta = raw x scale (dimensionless),
// exponent delta^2 / width (width = sigma_g); robust: exponent (raw / width)^2 / 2.
struct RangeSetup {
  bool on = false;
  Profile profile = Profile::Robust;
  double scale = 1;
  double width = 1;
  // The exponent's coefficient on raw^2 (0 when off).
  double coef() const;
};

struct CurvatureSetup {
  WeightSetup weights;
  // paper: complete. robust: its width is robust.curvature x the cloud's median
  // ||dGamma||_F, which only the backend can measure: see range_for.
  RangeSetup range;
  bool needs_median = false;
  // The range for a measured median (robust; a cloud of identical tensors, median 0,
  // makes any difference infinitely far). Returns `range` itself when !needs_median.
  RangeSetup range_for(double median) const;
};

struct NormalSetup {
  WeightSetup weights;
  RangeSetup angle;     // paper: 1 - |n_i . m|; robust: the angle, radians
  RangeSetup position;  // the predictor's distance from p_i
  int rounds = 1;       // §9: robust rounds.iterations (at least 1); paper: 1
  int base_rounds = 1;
  double crease_spread = 0;     // > 0: feature-aware rounds after base_rounds
  bool curved_further = false;  // rounds from base_rounds on blend in bent predictors (§9)
};

struct PointSetup {
  WeightSetup weights;  // robust: q_j only with quality_in_point_filters
  RangeSetup position;
  RangeSetup angle;  // robust: between n_i and jet j's normal, radians
};

CurvatureSetup curvature_setup(const FilterParams& params, const PassScales& scales, int k);
NormalSetup normal_setup(const FilterParams& params, const PassScales& scales, int k,
                         NormalFilter variant);
PointSetup point_setup(const FilterParams& params, const PassScales& scales, int k);

// The curvature filter's median ||dGamma||_F is taken over a deterministic sample: every
// stride-th row of the table, all its neighbours but the point itself (at most ~1M).
struct MedianSampling {
  std::size_t stride = 1;
  std::size_t per_row = 0;  // 0: nothing to sample
  std::size_t rows = 0;     // rows sampled: 0, stride, 2 stride, ... < n
  std::size_t samples() const { return rows * per_row; }
};
MedianSampling gamma_difference_sampling(std::size_t n, int k);

}  // namespace pointjet::detail
