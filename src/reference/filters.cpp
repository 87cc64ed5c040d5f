// The bilateral filters with jet predictors, reference path (docs/method.md §7-§9).
//
// Layout: the weight model (§7, §11) first, then one function per filter that computes
// the filtered value of ONE receiving point i: these are the functions kernels/ port.
// The stage functions at the end only loop them over the cloud; what they derive from
// the parameters comes from core/stage_setup.hpp, as for the OpenCL path.
#include <pointjet/errors.hpp>
#include <pointjet/filters.hpp>

#include "core/jet_geometry.hpp"
#include "core/method_constants.hpp"
#include "core/parallel.hpp"
#include "core/stage_setup.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace pointjet {
namespace {

// ---- Weights: W_ij = q_j * exp(-(spatial + range + shock)) -------------------------

// The spatial and shock terms and q_j, shared by every filter of a stage.
struct WeightModel {
  explicit WeightModel(const detail::WeightSetup& s)
      : profile(s.profile),
        k(s.k),
        sd(s.sd),
        sigma_f(s.sigma_f),
        s0(s.s0),
        use_quality(s.use_quality) {}
  Profile profile;
  int k;
  double sd, sigma_f, s0;
  bool use_quality;

  // Exponent of the spatial term for the squared distance d2 = |p_i - o_j|^2.
  // paper (eq. 5): d2 / (k sigma_f s_d^2). robust: d2 / (2 (sigma_f r_i)^2), with
  // r_i the radius of i's own neighbourhood (weight 1 when r_i == 0).
  double spatial(double d2, double r_i) const {
    if (profile == Profile::Paper) return d2 / (double(k) * sigma_f * sd * sd);
    if (r_i <= 0) return 0;
    const double w = sigma_f * r_i;
    return d2 / (2.0 * w * w);
  }
  // §11: s_j = tr(Gamma_j^2) s_d^2 = (k1^2 + k2^2) / 4 * s_d^2, exponent s_j * s0.
  double shock(const Jet& j) const {
    if (s0 == 0) return 0;
    return s0 * 0.25 * (j.k1 * j.k1 + j.k2 * j.k2) * sd * sd;
  }
  // The whole exponent of W_ij = q_j exp(-exponent): -ln q_j joins it (+inf for a zero
  // quality: no say).
  double total_exponent(const Jet& j, double exponent) const {
    return use_quality ? exponent - j.log_quality : exponent;
  }
};

// sum_j W_ij X_j and sum_j W_ij with every W_ij divided by the largest one seen so far
// (the smallest exponent), rescaled when a smaller exponent comes: the normalised sums of
// §7 are unchanged, and they never underflow, however far every predictor lies (the
// weights of a real scan's rough parts and creases fall far below exp(-745)). Only a
// neighbourhood with no finite exponent (every quality 0, every ray missed) stays empty.
template <class T>
struct WeightedSum {
  explicit WeightedSum(const T& zero) : sum(zero) {}
  T sum;
  double wsum = 0;
  double shift = std::numeric_limits<double>::infinity();  // the smallest exponent

  void add(double exponent, const T& value) {
    if (!(exponent < shift)) {
      if (exponent < std::numeric_limits<double>::infinity()) {
        const double w = std::exp(shift - exponent);
        sum += w * value;
        wsum += w;
      }
      return;
    }
    if (wsum > 0) {
      const double r = std::exp(exponent - shift);
      sum *= r;
      wsum *= r;
    }
    shift = exponent;
    sum += value;
    wsum += 1.0;
  }
  bool empty() const { return !(wsum > 0); }
};

// A range (influence) term. `raw` is the influence distance in its natural unit;
// paper: delta = raw * scale (dimensionless, §8), exponent delta^2 / sigma_g;
// robust: exponent (raw / width)^2 / 2.
struct RangeKernel {
  RangeKernel() = default;
  explicit RangeKernel(const detail::RangeSetup& r)
      : profile(r.profile), scale(r.scale), width(r.width) {}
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

// The influence of a normal predictor m at p_i (§8): an angle term
// between n_i and m and a position term on the predictor's distance from p_i, each
// used or not. paper noisy: 1 - |n_i . m| alone; paper less noisy: the distance alone;
// robust: the angle and the distance together (each variant its own position width).
struct NormalRange {
  NormalRange(const detail::RangeSetup& a, const detail::RangeSetup& p)
      : use_angle(a.on), use_position(p.on), angle(a), position(p) {}
  bool use_angle, use_position;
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

// The vertical projection pi_j(i) of p onto jet j (§8), in world coordinates, and p's
// local coordinates in the jet's frame.
struct Projection {
  Vec3 point;
  Vec3 local;
};
Projection vertical_projection(const Jet& j, const Vec3& p) {
  const Vec3 u = j.frame.transpose() * (p - j.origin);
  const double h = 0.5 * j.k1 * u.x() * u.x() + 0.5 * j.k2 * u.y() * u.y();
  return {j.origin + j.frame * Vec3(u.x(), u.y(), h), u};
}

// The normal of jet j's quadric at the local (x, y) of p: normalize(-k1 x, -k2 y, 1).
Vec3 predicted_normal(const Jet& j, const Vec3& local) {
  return j.frame * Vec3(-j.k1 * local.x(), -j.k2 * local.y(), 1.0).normalized();
}

// ---- Per-point filters (one receiving point i each) --------------------------------

// §8, curvature filter at i. Each jet's tensor Gamma_j = jets[j].gamma() (computed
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
  WeightedSum<Mat3> acc(Mat3::Zero());
  for (int m = 0; m < table.base(); ++m) {
    const std::size_t j = std::size_t(row[m]);
    const Jet& jj = jets[j];
    const double sign = jj.normal().dot(ni) < 0 ? -1.0 : 1.0;
    const Mat3 Gj = sign * jj.gamma();
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent((Gj - Gi).norm()) + w.shock(jj);
    acc.add(w.total_exponent(jj, e), Gj);
  }
  if (acc.empty()) {
    *underflow = true;
    return {ji.ex(), ji.ey(), ji.k1, ji.k2};
  }
  // reproject_gamma's frame is (e_x, e_y, n_i): the normal stays.
  const Jet out = reproject_gamma(acc.sum / acc.wsum, ni, ji.ex(), ji.ey());
  return {out.ex(), out.ey(), out.k1, out.k2};
}

// The normal filters' output: the normalised weighted sum, or the input normal (counted as
// underflowed) when the weights underflowed or the predictions cancelled out.
Vec3 normalized_or_input(const WeightedSum<Vec3>& acc, const Vec3& ni, bool* underflow) {
  const double len = acc.sum.norm();
  if (acc.empty() || !(len > 0)) {
    *underflow = true;
    return ni;
  }
  return acc.sum / len;
}

// §8, normal filter at i, first round: n_i (the point's own jet normal) anchors the
// range term; predictors are the normals of the
// neighbours' (aligned) jets at p_i; the position term measures |p_i - pi_j(i)|. Returns the unit
// filtered normal, or n_i on underflow.
Vec3 normal_from_jets_at(std::size_t i, const Points& points, const NeighborTable& table,
                         const std::vector<Jet>& jets, const Vec3& ni, const WeightModel& w,
                         const NormalRange& range, bool* underflow) {
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  WeightedSum<Vec3> acc(Vec3::Zero());
  for (int m = 0; m < table.base(); ++m) {
    const Jet jj = jets[std::size_t(row[m])].aligned_to(ni);
    const Projection projection = vertical_projection(jj, pi);
    const Vec3& proj = projection.point;
    Vec3 pred = predicted_normal(jj, projection.local);
    if (pred.dot(ni) < 0) pred = -pred;  // §8: predictors point like n_i
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent(ni, pred, (pi - proj).norm()) + w.shock(jj);
    acc.add(w.total_exponent(jj, e), pred);
  }
  return normalized_or_input(acc, ni, underflow);
}

// §9 crease indicator at i: the spatially weighted RMS angle between i's first-round
// normal and the normals its neighbours' jets predict at p_i. On a smooth surface, curved
// or not, the jets agree up to the noise; across a crease they split into two sides.
double predictor_spread_at(std::size_t i, const Points& points, const NeighborTable& table,
                           const std::vector<Jet>& jets, const Vec3& ni, const WeightModel& w) {
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  double sum = 0, wsum = 0;
  for (int m = 0; m < table.base(); ++m) {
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

// The further rounds' second family of predictors (§9): n_j bent by jet j's curvature from
// o_j to p_i, the first round's extrapolation applied to the current normal instead of the
// jet's: n_j - F (k1 x, k2 y, 0), with the jet aligned to n_j and (x, y) p_i's local
// coordinates.
Vec3 bent_normal(const Jet& jet, const Vec3& nj, const Vec3& pi) {
  const Jet jj = jet.aligned_to(nj);
  const Vec3 local = jj.frame.transpose() * (pi - jj.origin);
  return (nj - jj.frame * Vec3(jj.k1 * local.x(), jj.k2 * local.y(), 0.0)).normalized();
}

// Which predictors a later round uses (§9): the current normals as they are; in the
// further rounds, a blend of them and the bent ones, its share set in the first of them.
enum class RoundFamily { AsTheyAre, SetShare, AsShared };

// §9, a later normal round at i: predictors are the neighbours' current normals; the
// position term measures the distance of p_i from the plane (p_j, m_j). In the further
// rounds the bent predictors (bent_normal) are the second family, and the output is the
// blend (1 - s) mean_flat + s mean_bent of the two weighted means: `SetShare` computes s
// from their disagreements (bent_share) and records it in *share, `AsShared` reads it.
// `current` holds the previous round.
Vec3 normal_from_normals_at(std::size_t i, const Points& points, const NeighborTable& table,
                            const std::vector<Jet>& jets, const Points& current, RoundFamily family,
                            float* share, const WeightModel& w, const NormalRange& range,
                            bool* underflow) {
  const Vec3& ni = current[i];
  const Vec3& pi = points[i];
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  WeightedSum<Vec3> flat(Vec3::Zero()), curved(Vec3::Zero());
  for (int m = 0; m < table.base(); ++m) {
    const std::size_t j = std::size_t(row[m]);
    const Jet& jj = jets[j];
    const double spatial = w.spatial((pi - jj.origin).squaredNorm(), ri);
    const auto exponent = [&](const Vec3& m) {
      return w.total_exponent(
          jj, spatial + range.exponent(ni, m, std::abs(m.dot(pi - points[j]))) + w.shock(jj));
    };
    Vec3 pred = current[j];
    if (pred.dot(ni) < 0) pred = -pred;
    flat.add(exponent(pred), pred);
    if (family != RoundFamily::AsTheyAre) {
      Vec3 b = bent_normal(jj, current[j], pi);
      if (b.dot(ni) < 0) b = -b;
      curved.add(exponent(b), b);
    }
  }
  if (family == RoundFamily::AsTheyAre) return normalized_or_input(flat, ni, underflow);
  if (family == RoundFamily::SetShare) {
    const auto disagreement = [](const WeightedSum<Vec3>& f) {
      return f.empty() ? 0.0 : 1.0 - f.sum.norm() / f.wsum;
    };
    // Kept in float, as the kernels keep it: both paths blend with the same share.
    *share = float(detail::bent_share(disagreement(flat), disagreement(curved)));
  }
  // An empty family has no say; the blend is empty only where both are.
  double s = *share;
  if (curved.empty()) s = 0;
  if (flat.empty() && !curved.empty()) s = 1;
  WeightedSum<Vec3> blend(Vec3::Zero());
  if (!flat.empty() || !curved.empty()) {
    if (!flat.empty()) blend.sum += (1 - s) / flat.wsum * flat.sum;
    if (!curved.empty()) blend.sum += s / curved.wsum * curved.sum;
    blend.wsum = 1;
  }
  return normalized_or_input(blend, ni, underflow);
}

// §8, drifting point filter at i: the weighted mean of the vertical projections
// pi_j(i), influence |p_i - pi_j(i)| (and, robust, the angle between n_i and n_j).
Vec3 drifting_point_at(std::size_t i, const Points& points, const NeighborTable& table,
                       const std::vector<Jet>& jets, const WeightModel& w, const NormalRange& range,
                       bool* underflow) {
  const Vec3& pi = points[i];
  const Vec3 ni = jets[i].normal();
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  WeightedSum<Vec3> acc(Vec3::Zero());
  for (int m = 0; m < table.base(); ++m) {
    const Jet& jj = jets[std::size_t(row[m])];
    const Vec3 proj = vertical_projection(jj, pi).point;
    const Vec3 nj = jj.normal().dot(ni) < 0 ? Vec3(-jj.normal()) : jj.normal();
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent(ni, nj, (pi - proj).norm()) + w.shock(jj);
    acc.add(w.total_exponent(jj, e), proj);
  }
  if (acc.empty()) {
    *underflow = true;
    return pi;
  }
  return acc.sum / acc.wsum;
}

// §8, non-drifting point filter at i: the ray p_i + t n_i (n_i = i's filtered normal)
// meets each jet's quadric at t_j; the point moves by the weighted mean of t_j along n_i
// only, so its tangential displacement is exactly zero. A missed ray has no weight.
Vec3 non_drifting_point_at(std::size_t i, const Points& points, const NeighborTable& table,
                           const std::vector<Jet>& jets, const WeightModel& w,
                           const NormalRange& range, bool* underflow, std::size_t* missed) {
  const Vec3& pi = points[i];
  const Vec3 ni = jets[i].normal();
  const double ri = neighbourhood_radius(table, i);
  const Index* row = table.row(i);
  WeightedSum<double> acc(0.0);
  for (int m = 0; m < table.base(); ++m) {
    const Jet& jj = jets[std::size_t(row[m])];
    const std::optional<double> hit = intersect_ray_jet(jj, pi, ni);
    if (!hit) {
      ++*missed;
      continue;
    }
    const double t = *hit;
    const Vec3 nj = jj.normal().dot(ni) < 0 ? Vec3(-jj.normal()) : jj.normal();
    const double e = w.spatial((pi - jj.origin).squaredNorm(), ri) +
                     range.exponent(ni, nj, std::abs(t)) + w.shock(jj);
    acc.add(w.total_exponent(jj, e), t);
  }
  if (acc.empty()) {
    *underflow = true;
    return pi;
  }
  return pi + (acc.sum / acc.wsum) * ni;
}

// ---- Stage plumbing ------------------------------------------------------------------

void check_sizes(const Points& points, const NeighborTable& table, const JetSet& jets,
                 const char* stage) {
  if (table.n != points.size() || jets.jets.size() != points.size() || table.k < 1 ||
      table.base() > table.k || table.index.size() != table.n * std::size_t(table.k) ||
      table.radius.size() != table.n)
    throw InputError(std::string(stage) + ": points (" + std::to_string(points.size()) +
                     "), neighbour table (" + std::to_string(table.n) + ") and jets (" +
                     std::to_string(jets.jets.size()) + ") disagree");
}

// The counts of §13 from per-point flags.
FilterCounts counts_of(std::vector<std::uint8_t> flags) {
  FilterCounts c;
  for (const std::uint8_t f : flags) {
    c.underflowed += (f & kFlagKeptInput) != 0;
    c.missed_rays += (f & kFlagMissedRay) != 0;
  }
  c.flags = std::move(flags);
  return c;
}

// Runs per_point(i, &underflow, &missed) over the cloud and returns the counts.
template <class PerPoint>
FilterCounts for_each_point(std::size_t n, const RunOptions& run, const char* stage,
                            PerPoint per_point) {
  std::vector<std::uint8_t> flags(n, 0);
  detail::parallel_for(
      n, run.threads,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          bool under = false;
          std::size_t missed = 0;
          per_point(i, &under, &missed);
          flags[i] = std::uint8_t((under ? kFlagKeptInput : 0) | (missed ? kFlagMissedRay : 0));
        }
      },
      run.progress, stage);
  return counts_of(std::move(flags));
}

// The median over the cloud of ||Gamma_j - Gamma_i||_F (j != i, aligned), over the
// sample of core/stage_setup.hpp. The robust curvature range is measured in it (§8).
double median_gamma_difference(const NeighborTable& table, const std::vector<Jet>& jets) {
  const detail::MedianSampling plan = detail::gamma_difference_sampling(table.n, table.base());
  if (plan.samples() == 0) return 0;
  std::vector<double> d;
  d.reserve(plan.samples());
  for (std::size_t i = 0; i < table.n; i += plan.stride) {
    const Index* row = table.row(i);
    const Vec3 ni = jets[i].normal();
    const Mat3 Gi = jets[i].gamma();
    for (int m = 1; m < table.base(); ++m) {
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

FilterCounts filter_curvature_in_place(const Points& points, const NeighborTable& table,
                                       JetSet& jets, const FilterParams& params,
                                       const PassScales& scales, const RunOptions& run) {
  const char* stage = "curvature";
  check_sizes(points, table, jets, stage);
  const detail::CurvatureSetup setup = detail::curvature_setup(params, scales, table.base());
  const WeightModel w(setup.weights);
  const double median = !setup.needs_median            ? -1.0
                        : scales.curvature_median >= 0 ? scales.curvature_median
                                                       : median_gamma_difference(table, jets.jets);
  const RangeKernel range(setup.range_for(median));

  // Every point's result from the unchanged jets first (64 bytes per point), then written.
  std::vector<CurvatureResult> out(points.size());
  FilterCounts counts =
      for_each_point(points.size(), run, stage, [&](std::size_t i, bool* under, std::size_t*) {
        out[i] = curvature_at(i, points, table, jets.jets, w, range, under);
      });
  counts.median = median;
  for (std::size_t i = 0; i < out.size(); ++i) {
    Jet& j = jets.jets[i];
    j.frame.col(0) = out[i].ex;
    j.frame.col(1) = out[i].ey;
    j.k1 = out[i].k1;
    j.k2 = out[i].k2;
  }
  return counts;
}

Filtered<JetSet> filter_curvature(const Points& points, const NeighborTable& table,
                                  const JetSet& jets, const FilterParams& params,
                                  const PassScales& scales, const RunOptions& run) {
  Filtered<JetSet> out{jets, {}};
  out.counts = filter_curvature_in_place(points, table, out.value, params, scales, run);
  return out;
}

Filtered<Points> filter_normals(const Points& points, const NeighborTable& table,
                                const JetSet& jets, const FilterParams& params,
                                const PassScales& scales, NormalFilter variant,
                                const RunOptions& run) {
  const char* stage = "normals";
  check_sizes(points, table, jets, stage);
  const detail::NormalSetup setup = detail::normal_setup(params, scales, table.base(), variant);
  const WeightModel w(setup.weights);
  const NormalRange range(setup.angle, setup.position);
  const int rounds = setup.rounds;

  const std::size_t n = points.size();
  std::vector<std::uint8_t> flags(n, 0);  // kFlagKeptInput where any round kept n_i
  Points current(n);
  for_each_point(n, run, stage, [&](std::size_t i, bool*, std::size_t*) {
    bool under = false;
    const Vec3 ni = jets.jets[i].normal();
    current[i] = normal_from_jets_at(i, points, table, jets.jets, ni, w, range, &under);
    if (under) current[i] = ni;  // §7: the input value stays
    flags[i] = under ? kFlagKeptInput : 0;
  });

  // §9 feature-aware rounds: every point runs base_rounds rounds; the further ones only
  // the points whose first-round predictor spread exceeds crease_spread x its median
  // over the cloud (scale- and noise-free); the others keep their normal.
  std::vector<char> active(n, 1);
  double median = -1;
  if (rounds > 1 && setup.crease_spread > 0) {
    std::vector<double> spread(n);
    detail::parallel_for(n, run.threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        spread[i] = predictor_spread_at(i, points, table, jets.jets, current[i], w);
    });
    if (scales.spread_median >= 0) {
      median = scales.spread_median;
    } else {
      std::vector<double> sorted = spread;
      auto mid = sorted.begin() + std::ptrdiff_t(n / 2);
      std::nth_element(sorted.begin(), mid, sorted.end());
      median = *mid;
    }
    const double limit = setup.crease_spread * median;
    for (std::size_t i = 0; i < n; ++i) active[i] = spread[i] > limit;
  }

  // The second buffer only now: the spread array above is gone.
  Points next(rounds > 1 ? n : 0);
  // §9: each point's share of the bent family in the further rounds, set in the first.
  const bool choose_family = setup.curved_further && rounds > setup.base_rounds;
  std::vector<float> share(choose_family ? n : 0, 0.0f);
  for (int round = 1; round < rounds; ++round) {
    const RoundFamily family = !choose_family || round < setup.base_rounds ? RoundFamily::AsTheyAre
                               : round == setup.base_rounds                ? RoundFamily::SetShare
                                                                           : RoundFamily::AsShared;
    for_each_point(n, run, stage, [&](std::size_t i, bool*, std::size_t*) {
      if (!active[i] && round >= setup.base_rounds) {
        next[i] = current[i];
        return;
      }
      bool under = false;
      next[i] = normal_from_normals_at(i, points, table, jets.jets, current, family,
                                       choose_family ? &share[i] : nullptr, w, range, &under);
      if (under) flags[i] = kFlagKeptInput;
    });
    current.swap(next);
  }
  Filtered<Points> out{std::move(current), {}};
  out.counts = counts_of(std::move(flags));
  out.counts.median = median;
  return out;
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

Filtered<Points> filter_points(const Points& points, const NeighborTable& table, const JetSet& jets,
                               const FilterParams& params, const PassScales& scales,
                               PointFilter variant, const RunOptions& run) {
  const char* stage = "points";
  check_sizes(points, table, jets, stage);
  const detail::PointSetup setup = detail::point_setup(params, scales, table.base());
  const WeightModel w(setup.weights);
  const NormalRange range(setup.angle, setup.position);
  Filtered<Points> out{Points(points.size()), {}};
  out.counts = for_each_point(
      points.size(), run, stage, [&](std::size_t i, bool* under, std::size_t* missed) {
        out.value[i] =
            variant == PointFilter::Drifting
                ? drifting_point_at(i, points, table, jets.jets, w, range, under)
                : non_drifting_point_at(i, points, table, jets.jets, w, range, under, missed);
      });
  return out;
}

}  // namespace pointjet
