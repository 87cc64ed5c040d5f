// The bilateral filters with jet predictors, reference path (SPEC 3-4, R5-R7).
//
// Layout: the weight model (SPEC 3, R5, R6, SPEC 6) first, then one function per filter
// that computes the filtered value of ONE receiving point i: these are the functions
// kernels/ port. The stage functions at the end only loop them over the cloud.
#include <pointjet/errors.hpp>
#include <pointjet/filters.hpp>

#include "core/parallel.hpp"
#include "reference/curvature_tensor.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <vector>

namespace pointjet {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- Weights: W_ij = q_j * exp(-(spatial + range + shock)) -------------------------

// The spatial and shock terms and q_j, shared by every filter of a stage.
struct WeightModel {
  Profile profile = Profile::Robust;
  int k = 25;
  double sd = 0, sigma_f = 1, s0 = 0;
  bool use_quality = true;

  // Exponent of the spatial term for the squared distance d2 = |p_i - o_j|^2.
  // paper (eq. 5): d2 / (k sigma_f s_d^2). robust (R6): d2 / (2 (sigma_f r_i)^2), with
  // r_i the radius of i's own neighbourhood (weight 1 when r_i == 0).
  double spatial(double d2, double r_i) const {
    if (profile == Profile::Paper) return d2 / (double(k) * sigma_f * sd * sd);
    if (r_i <= 0) return 0;
    const double w = sigma_f * r_i;
    return d2 / (2.0 * w * w);
  }
  // SPEC 6: s_j = tr(Gamma_j^2) s_d^2 = (k1^2 + k2^2) / 4 * s_d^2, exponent s_j * s0.
  double shock(const Jet& j) const {
    if (s0 == 0) return 0;
    return s0 * 0.25 * (j.k1 * j.k1 + j.k2 * j.k2) * sd * sd;
  }
  // The one exp of SPEC 3/6; q_j multiplies (a zero quality is a zero weight).
  double weight(const Jet& j, double exponent) const {
    const double q = use_quality ? j.quality : 1.0;
    return q > 0 ? q * std::exp(-exponent) : 0.0;
  }
};

// A range (influence) term. `raw` is the influence distance in its natural unit;
// paper: delta = raw * scale (dimensionless, SPEC 4), exponent delta^2 / sigma_g;
// robust (R5): exponent (raw / width)^2 / 2.
struct RangeKernel {
  Profile profile = Profile::Robust;
  double scale = 1;  // paper: raw -> delta
  double width = 1;  // paper: sigma_g; robust: the Gaussian's standard deviation

  double exponent(double raw) const {
    if (profile == Profile::Paper) {
      const double delta = raw * scale;
      return delta * delta / width;
    }
    const double u = raw / width;
    return 0.5 * u * u;
  }
};

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));  // accurate for small angles, unlike acos
}

// The influence of a normal predictor m at p_i (SPEC 4 rows 2-3, R5): an angle term
// between n_i and m and a position term on the predictor's distance from p_i, each
// used or not. paper noisy: 1 - |n_i . m| alone; paper less noisy: the distance alone;
// robust: the angle and the distance together (each variant its own position width).
struct NormalRange {
  bool use_angle = false, use_position = false;
  RangeKernel angle, position;

  double exponent(const Vec3& ni, const Vec3& m, double distance) const {
    double e = 0;
    if (use_angle)
      e += angle.exponent(angle.profile == Profile::Paper ? 1.0 - std::abs(ni.dot(m))
                                                          : angle_between(ni, m));
    if (use_position) e += position.exponent(distance);
    return e;
  }
};

double neighbourhood_radius(const NeighborTable& table, std::size_t i) {
  return double(table.radius[i]);
}

// The vertical projection pi_j(i) of p onto jet j (SPEC 4), in world coordinates.
// Also returns the local (x, y) through `local`.
Vec3 vertical_projection(const Jet& j, const Vec3& p, Vec3* local = nullptr) {
  const Vec3 u = j.frame.transpose() * (p - j.origin);
  const double h = 0.5 * j.k1 * u.x() * u.x() + 0.5 * j.k2 * u.y() * u.y();
  if (local) *local = u;
  return j.origin + j.frame * Vec3(u.x(), u.y(), h);
}

// The normal of jet j's quadric at the local (x, y) of p: normalize(-k1 x, -k2 y, 1).
Vec3 predicted_normal(const Jet& j, const Vec3& local) {
  return j.frame * Vec3(-j.k1 * local.x(), -j.k2 * local.y(), 1.0).normalized();
}

// ---- Per-point filters (one receiving point i each) --------------------------------

// SPEC 4, curvature filter at i. Each jet's tensor Gamma_j = jets[j].gamma() (computed
// where it is used: the same bits as a precomputed array, without its 72 bytes per
// point); a neighbour's is aligned to n_i by its sign (an aligned jet has Gamma' =
// -Gamma). Returns i's new Gamma, re-projected on n_i, as the frame's e_x, e_y and k1, k2
// (origin, normal, offset, quality unchanged); `underflow` (and i's own values) when the
// weights sum to 0.
struct CurvatureResult {
  Vec3 ex, ey;
  double k1, k2;
};

CurvatureResult curvature_at(std::size_t i, const Points& points, const NeighborTable& table,
                             const std::vector<Jet>& jets, const WeightModel& w,
                             const RangeKernel& range, bool* underflow) {
  const Jet& ji = jets[i];
  const Vec3 ni = ji.normal();
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  const Mat3 Gi = ji.gamma();
  Mat3 sum = Mat3::Zero();
  double wsum = 0;
  for (int m = 0; m < table.k; ++m) {
    const std::size_t j = std::size_t(row[m]);
    const Jet& jj = jets[j];
    const double sign = jj.normal().dot(ni) < 0 ? -1.0 : 1.0;
    const Mat3 Gj = sign * jj.gamma();
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent((Gj - Gi).norm()) + w.shock(jj);
    const double W = w.weight(jj, e);
    sum += W * Gj;
    wsum += W;
  }
  if (!(wsum > 0)) {
    *underflow = true;
    return {ji.ex(), ji.ey(), ji.k1, ji.k2};
  }
  // reproject_gamma's frame is (e_x, e_y, n_i): the normal stays.
  const Jet out = reproject_gamma(sum / wsum, ni, ji.ex(), ji.ey());
  return {out.ex(), out.ey(), out.k1, out.k2};
}

// The normal filters' output: the normalised weighted sum, or the input normal (counted as
// underflowed) when the weights underflowed or the predictions cancelled out.
Vec3 normalized_or_input(const Vec3& sum, double wsum, const Vec3& ni, bool* underflow) {
  const double len = sum.norm();
  if (!(wsum > 0) || !(len > 0)) {
    *underflow = true;
    return ni;
  }
  return sum / len;
}

// Robust anchor of point i's normal (R3 at the filter level): among the normals of the
// jets in N_k(i), the one whose plane through p_i is supported by the most neighbours,
//   S(m) = sum_l spatial_l * exp(-(m . (p_l - p_i))^2 / (2 width^2)).
// Near a crease the point's own jet may have fitted the other side (or a blend); the
// plane through the point itself only fits the side the point lies on. Oriented like
// the point's own jet; ties keep the earlier candidate (deterministic).
Vec3 anchor_normal_at(std::size_t i, const Points& points, const NeighborTable& table,
                      const std::vector<Jet>& jets, const WeightModel& w, double width) {
  const Vec3 own = jets[i].normal();
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  const double inv2w2 = 0.5 / (width * width);
  Vec3 best = own;
  double best_support = -1;
  for (int c = 0; c < table.k; ++c) {
    const Jet& jc = jets[std::size_t(row[c])];
    if (jc.degenerate) continue;
    const Vec3 m = jc.normal();
    double support = 0;
    for (int l = 0; l < table.k; ++l) {
      const Vec3 d = points[std::size_t(row[l])] - pi;
      const double h = m.dot(d);
      support += std::exp(-w.spatial(d.squaredNorm(), ri) - h * h * inv2w2);
    }
    if (support > best_support) {
      best_support = support;
      best = m;
    }
  }
  return best.dot(own) < 0 ? -best : best;
}

// SPEC 4, normal filter at i, first round: n_i is the anchor of the range term (the
// point's own jet normal, or its robust anchor); predictors are the normals of the
// neighbours' (aligned) jets at p_i; the position term measures |p_i - pi_j(i)|. Returns the unit
// filtered normal, or n_i on underflow.
Vec3 normal_from_jets_at(std::size_t i, const Points& points, const NeighborTable& table,
                         const std::vector<Jet>& jets, const Vec3& ni, const WeightModel& w,
                         const NormalRange& range, bool* underflow) {
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  Vec3 sum = Vec3::Zero();
  double wsum = 0;
  for (int m = 0; m < table.k; ++m) {
    const Jet jj = jets[std::size_t(row[m])].aligned_to(ni);
    Vec3 local;
    const Vec3 proj = vertical_projection(jj, pi, &local);
    Vec3 pred = predicted_normal(jj, local);
    if (pred.dot(ni) < 0) pred = -pred;  // SPEC 4: predictors point like n_i
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent(ni, pred, (pi - proj).norm()) + w.shock(jj);
    const double W = w.weight(jj, e);
    sum += W * pred;
    wsum += W;
  }
  return normalized_or_input(sum, wsum, ni, underflow);
}

// R9 crease indicator at i: the spatially weighted RMS angle between i's first-round
// normal and the normals its neighbours' jets predict at p_i. On a smooth surface, curved
// or not, the jets agree up to the noise; across a crease they split into two sides.
double predictor_spread_at(std::size_t i, const Points& points, const NeighborTable& table,
                           const std::vector<Jet>& jets, const Vec3& ni, const WeightModel& w) {
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  double sum = 0, wsum = 0;
  for (int m = 0; m < table.k; ++m) {
    const Jet jj = jets[std::size_t(row[m])].aligned_to(ni);
    const Vec3 local = jj.frame.transpose() * (pi - jj.origin);
    const Vec3 pred = predicted_normal(jj, local);
    const double a = std::atan2(ni.cross(pred).norm(), std::abs(ni.dot(pred)));
    const double s = std::exp(-w.spatial((pi - jj.origin).squaredNorm(), ri));
    sum += s * a * a;
    wsum += s;
  }
  return wsum > 0 ? std::sqrt(sum / wsum) : 0.0;
}

// R7, a later normal round at i: predictors are the neighbours' current normals
// (first-order: no curvature extrapolation); the position term measures the distance of
// p_i from the plane (o_j, n_j). `current` holds the previous round.
Vec3 normal_from_normals_at(std::size_t i, const Points& points, const NeighborTable& table,
                            const std::vector<Jet>& jets, const Points& current,
                            const WeightModel& w, const NormalRange& range, bool* underflow) {
  const Vec3& ni = current[i];
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  Vec3 sum = Vec3::Zero();
  double wsum = 0;
  for (int m = 0; m < table.k; ++m) {
    const std::size_t j = std::size_t(row[m]);
    const Jet& jj = jets[j];
    Vec3 pred = current[j];
    if (pred.dot(ni) < 0) pred = -pred;
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent(ni, pred, std::abs(pred.dot(pi - points[j]))) + w.shock(jj);
    const double W = w.weight(jj, e);
    sum += W * pred;
    wsum += W;
  }
  return normalized_or_input(sum, wsum, ni, underflow);
}

// SPEC 4, drifting point filter at i: the weighted mean of the vertical projections
// pi_j(i), influence |p_i - pi_j(i)| (and, robust, the angle between n_i and n_j).
Vec3 drifting_point_at(std::size_t i, const Points& points, const NeighborTable& table,
                       const std::vector<Jet>& jets, const WeightModel& w, const NormalRange& range,
                       bool* underflow) {
  const Vec3& pi = points[i];
  const Vec3 ni = jets[i].normal();
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  Vec3 sum = Vec3::Zero();
  double wsum = 0;
  for (int m = 0; m < table.k; ++m) {
    const Jet& jj = jets[std::size_t(row[m])];
    const Vec3 proj = vertical_projection(jj, pi);
    const Vec3 nj = jj.normal().dot(ni) < 0 ? Vec3(-jj.normal()) : jj.normal();
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent(ni, nj, (pi - proj).norm()) + w.shock(jj);
    const double W = w.weight(jj, e);
    sum += W * proj;
    wsum += W;
  }
  if (!(wsum > 0)) {
    *underflow = true;
    return pi;
  }
  return sum / wsum;
}

// SPEC 4, non-drifting point filter at i: the ray p_i + t n_i (n_i = i's filtered normal)
// meets each jet's quadric at t_j; the point moves by the weighted mean of t_j along n_i
// only, so its tangential displacement is exactly zero. A missed ray has no weight.
Vec3 non_drifting_point_at(std::size_t i, const Points& points, const NeighborTable& table,
                           const std::vector<Jet>& jets, const WeightModel& w,
                           const NormalRange& range, bool* underflow, std::size_t* missed) {
  const Vec3& pi = points[i];
  const Vec3 ni = jets[i].normal();
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  double sum = 0, wsum = 0;
  for (int m = 0; m < table.k; ++m) {
    const Jet& jj = jets[std::size_t(row[m])];
    double t;
    if (!intersect_ray_jet(jj, pi, ni, &t)) {
      ++*missed;
      continue;
    }
    const Vec3 nj = jj.normal().dot(ni) < 0 ? Vec3(-jj.normal()) : jj.normal();
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent(ni, nj, std::abs(t)) + w.shock(jj);
    const double W = w.weight(jj, e);
    sum += W * t;
    wsum += W;
  }
  if (!(wsum > 0)) {
    *underflow = true;
    return pi;
  }
  return pi + (sum / wsum) * ni;
}

// ---- Stage plumbing ------------------------------------------------------------------

void check_sizes(const Points& points, const NeighborTable& table, const JetSet& jets,
                 const char* stage) {
  if (table.n != points.size() || jets.jets.size() != points.size() || table.k < 1 ||
      table.index.size() != table.n * std::size_t(table.k) || table.radius.size() != table.n)
    throw InputError(std::string(stage) + ": points (" + std::to_string(points.size()) +
                     "), neighbour table (" + std::to_string(table.n) + ") and jets (" +
                     std::to_string(jets.jets.size()) + ") disagree");
}

void require_positive(double v, const char* what, const char* stage) {
  if (!(v > 0) || !std::isfinite(v))
    throw InputError(std::string(stage) + ": " + what + " must be positive and finite (got " +
                     std::to_string(v) + ")");
}

WeightModel make_weights(const NeighborTable& table, const FilterParams& params,
                         const PassScales& scales, const char* stage) {
  require_positive(scales.sd, "the sampling distance s_d", stage);
  require_positive(params.sigma_f, "sigma_f", stage);
  if (scales.s0 < 0) throw InputError(std::string(stage) + ": s0 must not be negative");
  WeightModel w;
  w.profile = params.profile;
  w.k = table.k;
  w.sd = scales.sd;
  w.sigma_f = params.sigma_f;
  w.s0 = scales.s0;
  w.use_quality = params.use_quality;
  return w;
}

// The position range kernel shared by both point filters and the less-noisy normal
// filter: paper |.| / s_d with sigma_g; robust |.| / (sigma_position sigma_n).
RangeKernel position_range(const FilterParams& params, const PassScales& scales, double sigma_g,
                           const char* stage) {
  RangeKernel r;
  r.profile = params.profile;
  if (params.profile == Profile::Paper) {
    require_positive(sigma_g, "sigma_g", stage);
    r.scale = 1.0 / scales.sd;
    r.width = sigma_g;
  } else {
    require_positive(scales.sigma_n, "the noise level sigma_n", stage);
    require_positive(params.sigma_position, "sigma_position", stage);
    r.width = params.sigma_position * scales.sigma_n;
  }
  return r;
}

// Runs per_point(i, &underflow, &missed) over the cloud and adds the counts.
template <class PerPoint>
void for_each_point(std::size_t n, const RunOptions& run, const char* stage, FilterCounts* counts,
                    PerPoint per_point) {
  std::atomic<std::size_t> underflowed{0}, missed{0};
  detail::parallel_for(
      n, run.threads,
      [&](std::size_t b, std::size_t e) {
        std::size_t u = 0, mr = 0;
        for (std::size_t i = b; i < e; ++i) {
          bool under = false;
          per_point(i, &under, &mr);
          u += under ? 1 : 0;
        }
        underflowed += u;
        missed += mr;
      },
      run.progress, stage);
  if (counts) {
    counts->underflowed += underflowed.load();
    counts->missed_rays += missed.load();
  }
}

// R5: the median over the cloud of ||Gamma_j - Gamma_i||_F (j != i, aligned), from at
// most ~1M deterministic samples. The robust curvature range is measured in it.
double median_gamma_difference(const NeighborTable& table, const std::vector<Jet>& jets) {
  const std::size_t per_row = std::size_t(std::max(0, table.k - 1));
  if (per_row == 0 || table.n == 0) return 0;
  const std::size_t stride = std::max<std::size_t>(1, table.n * per_row / 1000000);
  std::vector<double> d;
  d.reserve(table.n / stride * per_row + per_row);
  for (std::size_t i = 0; i < table.n; i += stride) {
    const Index* row = table.row(i);
    const Vec3 ni = jets[i].normal();
    const Mat3 Gi = jets[i].gamma();
    for (int m = 1; m < table.k; ++m) {
      const std::size_t j = std::size_t(row[m]);
      const double sign = jets[j].normal().dot(ni) < 0 ? -1.0 : 1.0;
      d.push_back((sign * jets[j].gamma() - Gi).norm());
    }
  }
  auto mid = d.begin() + std::ptrdiff_t(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

}  // namespace

void filter_curvature_in_place(const Points& points, const NeighborTable& table, JetSet& jets,
                               const FilterParams& params, const PassScales& scales,
                               FilterCounts* counts, const RunOptions& run) {
  const char* stage = "curvature";
  check_sizes(points, table, jets, stage);
  const WeightModel w = make_weights(table, params, scales, stage);

  RangeKernel range;
  range.profile = params.profile;
  if (params.profile == Profile::Paper) {
    require_positive(params.sigma_g_curvature, "sigma_g_curvature", stage);
    range.scale = scales.sd;  // delta = s_d ||dGamma||_F, dimensionless
    range.width = params.sigma_g_curvature;
  } else {
    require_positive(params.sigma_curvature, "sigma_curvature", stage);
    const double median = median_gamma_difference(table, jets.jets);
    // A cloud of identical tensors (a plane): any difference is infinitely far.
    range.width = params.sigma_curvature * (median > 0 ? median : 1e-300);
  }

  // Every point's result from the unchanged jets first (64 bytes per point), then written.
  std::vector<CurvatureResult> out(points.size());
  for_each_point(points.size(), run, stage, counts, [&](std::size_t i, bool* under, std::size_t*) {
    out[i] = curvature_at(i, points, table, jets.jets, w, range, under);
  });
  for (std::size_t i = 0; i < out.size(); ++i) {
    Jet& j = jets.jets[i];
    j.frame.col(0) = out[i].ex;
    j.frame.col(1) = out[i].ey;
    j.k1 = out[i].k1;
    j.k2 = out[i].k2;
  }
}

JetSet filter_curvature(const Points& points, const NeighborTable& table, const JetSet& jets,
                        const FilterParams& params, const PassScales& scales, FilterCounts* counts,
                        const RunOptions& run) {
  JetSet out = jets;
  filter_curvature_in_place(points, table, out, params, scales, counts, run);
  return out;
}

Points filter_normals(const Points& points, const NeighborTable& table, const JetSet& jets,
                      const FilterParams& params, const PassScales& scales, NormalFilter variant,
                      FilterCounts* counts, const RunOptions& run) {
  const char* stage = "normals";
  check_sizes(points, table, jets, stage);
  const WeightModel w = make_weights(table, params, scales, stage);
  NormalRange range;
  range.angle.profile = params.profile;
  if (params.profile == Profile::Paper) {
    range.use_angle = variant == NormalFilter::Noisy;
    range.use_position = variant == NormalFilter::LessNoisy;
    require_positive(params.sigma_g_normal, "sigma_g_normal", stage);
    range.angle.width = params.sigma_g_normal;
    if (range.use_position)
      range.position = position_range(params, scales, params.sigma_g_normal, stage);
  } else {
    require_positive(params.sigma_theta_deg, "sigma_theta_deg", stage);
    range.use_angle = true;
    range.angle.width = params.sigma_theta_deg * kPi / 180.0;
    const double width =
        variant == NormalFilter::Noisy ? params.sigma_position_normal : params.sigma_position;
    range.use_position = width > 0;
    if (range.use_position) {
      FilterParams p = params;
      p.sigma_position = width;
      range.position = position_range(p, scales, 0, stage);
    }
  }
  // The paper filters normals once; robust iterates (R7).
  const int rounds = params.profile == Profile::Paper ? 1 : std::max(1, params.normal_iterations);

  const std::size_t n = points.size();
  std::vector<char> underflowed(n, 0);
  Points current(n);
  // Robust: the first round's range is anchored at each point's robust anchor normal
  // (anchor_width > 0), else at its own jet's normal.
  const bool anchored = params.profile == Profile::Robust && params.anchor_width > 0;
  if (anchored) require_positive(scales.sigma_n, "the noise level sigma_n", stage);
  for_each_point(n, run, stage, nullptr, [&](std::size_t i, bool*, std::size_t*) {
    bool under = false;
    const Vec3 anchor = anchored ? anchor_normal_at(i, points, table, jets.jets, w,
                                                    params.anchor_width * scales.sigma_n)
                                 : jets.jets[i].normal();
    current[i] = normal_from_jets_at(i, points, table, jets.jets, anchor, w, range, &under);
    if (under) current[i] = jets.jets[i].normal();  // SPEC 3: the input value stays
    underflowed[i] = under;
  });

  // R9 feature-aware rounds: every point runs base_rounds rounds; only crease points run
  // the further ones, the others keep their normal. A crease point has a neighbour normal
  // beyond the crease angle (first round).
  // Or, by quality: only points whose neighbourhood holds a jet of quality below
  // crease_quality (R4: low near creases).
  // Or, by spread (crease_spread > 0): only points whose predictor spread exceeds
  // crease_spread x its median over the cloud (scale- and noise-free).
  std::vector<char> active(n, 1);
  if (rounds > 1 && params.crease_spread > 0) {
    std::vector<double> spread(n);
    detail::parallel_for(n, run.threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        spread[i] = predictor_spread_at(i, points, table, jets.jets, current[i], w);
    });
    std::vector<double> sorted = spread;
    auto mid = sorted.begin() + std::ptrdiff_t(n / 2);
    std::nth_element(sorted.begin(), mid, sorted.end());
    const double limit = params.crease_spread * *mid;
    // Flat points (the jet's normal turns less than flat_turn_deg across the
    // neighbourhood) lose nothing to first-order rounds: they run them too.
    const double flat = params.flat_turn_deg * kPi / 180.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Jet& j = jets.jets[i];
      const double turn = std::max(std::abs(j.k1), std::abs(j.k2)) * neighbourhood_radius(table, i);
      active[i] = spread[i] > limit || turn < flat;
    }
  }
  if (rounds > 1 && (params.crease_angle_deg > 0 || params.crease_quality > 0)) {
    const double limit =
        params.crease_angle_deg > 0 ? params.crease_angle_deg * kPi / 180.0 : 1e300;
    detail::parallel_for(n, run.threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const Index* row = table.row(i);
        char crease = 0;
        for (int m = 0; m < table.k && !crease; ++m)
          crease = jets.jets[std::size_t(row[m])].quality < params.crease_quality;
        for (int m = 1; m < table.k && !crease; ++m) {
          const Vec3& nj = current[std::size_t(row[m])];
          crease = std::atan2(current[i].cross(nj).norm(), std::abs(current[i].dot(nj))) > limit;
        }
        active[i] = active[i] && crease;
      }
    });
  }

  // The second buffer only now: the crease rules' arrays above are gone.
  Points next(rounds > 1 ? n : 0);
  for (int round = 1; round < rounds; ++round) {
    for_each_point(n, run, stage, nullptr, [&](std::size_t i, bool*, std::size_t*) {
      if (!active[i] && round >= params.base_rounds) {
        next[i] = current[i];
        return;
      }
      bool under = false;
      next[i] = normal_from_normals_at(i, points, table, jets.jets, current, w, range, &under);
      underflowed[i] |= under;
    });
    current.swap(next);
  }
  if (counts)
    counts->underflowed += std::size_t(std::count(underflowed.begin(), underflowed.end(), 1));
  return current;
}

void update_jets_in_place(JetSet& jets, const Points& normals, const RunOptions& run) {
  if (normals.size() != jets.jets.size())
    throw InputError("update_jets: " + std::to_string(normals.size()) + " normals for " +
                     std::to_string(jets.jets.size()) + " jets");
  detail::parallel_for(
      jets.jets.size(), run.threads,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
          jets.jets[i] = detail::reorient_jet(jets.jets[i], normals[i]);
      },
      run.progress, "update");
}

JetSet update_jets(const JetSet& jets, const Points& normals, const RunOptions& run) {
  JetSet out = jets;
  update_jets_in_place(out, normals, run);
  return out;
}

Points filter_points(const Points& points, const NeighborTable& table, const JetSet& jets,
                     const FilterParams& params, const PassScales& scales, PointFilter variant,
                     FilterCounts* counts, const RunOptions& run) {
  const char* stage = "points";
  check_sizes(points, table, jets, stage);
  WeightModel w = make_weights(table, params, scales, stage);
  // Robust: q_j stays out of the point filters unless asked for (it biased the surface:
  // a denoised sphere grew under repeated passes, docs/sweep.md).
  if (params.profile == Profile::Robust && !params.quality_in_point_filters) w.use_quality = false;
  NormalRange range;
  range.use_position = true;
  range.position = position_range(params, scales, params.sigma_g_point, stage);
  if (params.profile == Profile::Robust && params.sigma_theta_point_deg > 0) {
    // Robust: a jet of the other side of a crease does not move the point.
    range.use_angle = true;
    range.angle.profile = Profile::Robust;
    range.angle.width = params.sigma_theta_point_deg * kPi / 180.0;
  }
  Points out(points.size());
  for_each_point(
      points.size(), run, stage, counts, [&](std::size_t i, bool* under, std::size_t* missed) {
        out[i] = variant == PointFilter::Drifting
                     ? drifting_point_at(i, points, table, jets.jets, w, range, under)
                     : non_drifting_point_at(i, points, table, jets.jets, w, range, under, missed);
      });
  return out;
}

}  // namespace pointjet
