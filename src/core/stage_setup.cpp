// The stages' parameter checks and derived coefficients, once for every backend.
#include "core/stage_setup.hpp"

#include <pointjet/errors.hpp>

#include "core/method_constants.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pointjet::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require_positive(double v, const char* what, const char* stage) {
  if (!(v > 0) || !std::isfinite(v))
    throw InputError(std::string(stage) + ": " + what + " must be positive and finite (got " +
                     std::to_string(v) + ")");
}

WeightSetup weight_setup(const FilterParams& params, const PassScales& scales, int k,
                         const char* stage) {
  require_positive(scales.sd, "the sampling distance s_d", stage);
  require_positive(params.sigma_f, "sigma_f", stage);
  if (!(scales.s0 >= 0) || !std::isfinite(scales.s0))
    throw InputError(std::string(stage) + ": s0 must be a non-negative number");
  WeightSetup w;
  w.profile = params.profile;
  w.k = k;
  w.sd = scales.sd;
  w.sigma_f = params.sigma_f;
  w.s0 = scales.s0;
  w.use_quality = params.use_quality;
  return w;
}

// The position range of both point filters and the less-noisy normal filter: paper
// |.| / s_d with sigma_g; robust |.| / (width sigma_n).
RangeSetup position_range(const FilterParams& params, const PassScales& scales, double sigma_g,
                          double robust_width, const char* sigma_g_name, const char* stage) {
  RangeSetup r;
  r.on = true;
  r.profile = params.profile;
  if (params.profile == Profile::Paper) {
    require_positive(sigma_g, sigma_g_name, stage);
    r.scale = 1.0 / scales.sd;
    r.width = sigma_g;
  } else {
    require_positive(scales.sigma_n, "the noise level sigma_n", stage);
    require_positive(robust_width, "the robust position width", stage);
    r.width = robust_width * scales.sigma_n;
  }
  return r;
}

RangeSetup robust_angle(double degrees) {
  RangeSetup r;
  r.on = true;
  r.profile = Profile::Robust;
  r.width = degrees * kPi / 180.0;
  return r;
}

}  // namespace

JetSetup jet_setup(const JetParams& params, double sd, double sigma_n) {
  if (params.frame_iterations < 0)
    throw InputError("frame_iterations = " + std::to_string(params.frame_iterations) +
                     " must be >= 0");
  if (!(params.robust_c > 0) || !std::isfinite(params.robust_c))
    throw InputError("robust_c must be positive and finite");
  if (!(sd >= 0) || !std::isfinite(sd))
    throw InputError("the sampling distance must be finite and >= 0");
  if (!(sigma_n >= 0) || !std::isfinite(sigma_n))
    throw InputError("sigma_n must be finite and >= 0");
  JetSetup s;
  s.frame_iterations = params.frame_iterations;
  s.sd = sd;
  if (params.profile == Profile::Robust) {
    s.robust = true;
    s.noise_sigma = std::max(sigma_n, kSigmaFloor * sd);
    s.robust_scale = sigma_n > 0 && params.robust_weights ? params.robust_c * s.noise_sigma : 0.0;
  }
  return s;
}

double WeightSetup::spatial_coef() const {
  if (profile == Profile::Paper) return 1.0 / (double(k) * sigma_f * sd * sd);  // eq. 5
  return 1.0 / (2.0 * sigma_f * sigma_f);
}

double RangeSetup::coef() const {
  if (!on) return 0;
  return profile == Profile::Paper ? scale * scale / width : 0.5 / (width * width);
}

RangeSetup CurvatureSetup::range_for(double median) const {
  if (!needs_median) return range;
  RangeSetup r = range;
  r.width = range.width * (median > 0 ? median : 1e-300);
  return r;
}

CurvatureSetup curvature_setup(const FilterParams& params, const PassScales& scales, int k) {
  const char* stage = "curvature";
  CurvatureSetup c;
  c.weights = weight_setup(params, scales, k, stage);
  c.range.on = true;
  c.range.profile = params.profile;
  if (params.profile == Profile::Paper) {
    require_positive(params.paper.curvature, "paper.curvature", stage);
    c.range.scale = scales.sd;  // delta = s_d ||dGamma||_F, dimensionless
    c.range.width = params.paper.curvature;
  } else {
    require_positive(params.robust.curvature, "robust.curvature", stage);
    c.range.width = params.robust.curvature;  // x the median, in range_for
    c.needs_median = true;
  }
  return c;
}

NormalSetup normal_setup(const FilterParams& params, const PassScales& scales, int k,
                         NormalFilter variant) {
  const char* stage = "normals";
  NormalSetup s;
  s.weights = weight_setup(params, scales, k, stage);
  // paper noisy: 1 - |n.m| alone; paper less noisy: the distance alone; robust: the
  // angle, and the distance where its width is positive.
  if (params.profile == Profile::Paper) {
    require_positive(params.paper.normal, "paper.normal", stage);
    if (variant == NormalFilter::Noisy) {
      s.angle.on = true;
      s.angle.profile = Profile::Paper;
      s.angle.width = params.paper.normal;
    } else {
      s.angle.profile = Profile::Paper;
      s.position = position_range(params, scales, params.paper.normal, 0, "paper.normal", stage);
    }
    s.rounds = 1;
  } else {
    require_positive(params.robust.theta_deg, "robust.theta_deg", stage);
    s.angle = robust_angle(params.robust.theta_deg);
    const double width =
        variant == NormalFilter::Noisy ? params.robust.position_normal : params.robust.position;
    if (width > 0) s.position = position_range(params, scales, 0, width, "", stage);
    s.rounds = std::max(1, params.rounds.iterations);
  }
  s.base_rounds = params.rounds.base;
  s.crease_spread = params.rounds.crease_spread;
  s.curved_further = params.profile == Profile::Robust && params.rounds.curved_further;
  return s;
}

PointSetup point_setup(const FilterParams& params, const PassScales& scales, int k) {
  const char* stage = "points";
  PointSetup s;
  s.weights = weight_setup(params, scales, k, stage);
  // Robust: q_j stays out of the point filters unless asked for (low quality goes with
  // the side a point lies on; weighting by it biased the surface, docs/sweep.md).
  if (params.profile == Profile::Robust && !params.quality_in_point_filters)
    s.weights.use_quality = false;
  s.position = position_range(params, scales, params.paper.point, params.robust.position,
                              "paper.point", stage);
  // Robust: a jet of the other side of a crease does not move the point.
  if (params.profile == Profile::Robust && params.robust.theta_point_deg > 0)
    s.angle = robust_angle(params.robust.theta_point_deg);
  return s;
}

MedianSampling gamma_difference_sampling(std::size_t n, int k) {
  MedianSampling m;
  m.per_row = std::size_t(std::max(0, k - 1));
  if (m.per_row == 0 || n == 0) {
    m.per_row = 0;
    return m;
  }
  m.stride = std::max<std::size_t>(1, n * m.per_row / 1000000);
  m.rows = (n + m.stride - 1) / m.stride;
  return m;
}

}  // namespace pointjet::detail
