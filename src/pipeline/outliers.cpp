// Outlier scores from the jets (outliers.hpp): one k-NN table, the §2 scales and one set
// of robust jets on the reference path, then two numbers per point.
#include "core/parallel.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/outliers.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace pointjet {
namespace {

// The 6 nearest others measure the spacing, as §1's sampling distance does.
constexpr int kSpacingNeighbors = 6;

void validate(const OutlierParams& p) {
  if (p.k < kSpacingNeighbors + 1)
    throw InputError("outliers: k must be at least " + std::to_string(kSpacingNeighbors + 1));
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw InputError(std::string("outliers: ") + name + " must be a positive finite number");
  };
  positive(p.distance_threshold, "distance_threshold");
  positive(p.spacing_threshold, "spacing_threshold");
  positive(p.noise_floor, "noise_floor");
}

// Signed height of p above jet j's quadric, along the jet's normal: the vertical distance
// of §8, which is what a filter that trusts jet j would move p by.
double height_above(const Jet& jet, const Vec3& p) {
  const Vec3 u = jet.frame.transpose() * (p - jet.origin);
  return u.z() - 0.5 * (jet.k1 * u.x() * u.x() + jet.k2 * u.y() * u.y());
}

}  // namespace

OutlierResult detect_outliers(const Points& points, const OutlierParams& params,
                              const RunOptions& run) {
  validate(params);
  validate_points(points, params.k);
  const std::size_t n = points.size();
  const int k = params.k;

  const NeighborTable table = build_neighbors(points, k, run.threads, run.progress);
  OutlierResult r;
  r.sd = tangent_sampling_distance(points, table, run.threads);
  if (!(r.sd > 0) || !std::isfinite(r.sd))
    throw InputError("outliers: the points have no spacing (all neighbourhoods coincide)");
  JetParams jp = params.jets;
  jp.profile = Profile::Robust;
  r.sigma_n = noise_level(jet_noise_samples(points, table, jp, run));
  if (!std::isfinite(r.sigma_n)) r.sigma_n = 0;
  r.unit = std::max(r.sigma_n, params.noise_floor * r.sd);
  // The jets' robust weights are in units of the noise, floored as the pipeline does.
  const JetSet jets = estimate_jets(points, table, jp, r.sd, r.unit, run);

  r.score.assign(n, 0.f);
  r.mask.assign(n, 0);
  r.distance.assign(n, 0.f);
  r.spacing.assign(n, 0.f);
  detail::parallel_for(
      n, run.threads,
      [&](std::size_t begin, std::size_t end) {
        std::vector<double> d(std::size_t(k - 1));
        for (std::size_t i = begin; i < end; ++i) {
          const Index* row = table.row(i);
          const Vec3& p = points[i];
          // The median over the neighbours' jets (not the point's own): an outlier pulls
          // its own jet towards itself, and a few of its neighbours may be outliers too.
          for (int m = 1; m < k; ++m) d[m - 1] = std::abs(height_above(jets.jets[row[m]], p));
          const auto mid = d.begin() + (k - 1) / 2;
          std::nth_element(d.begin(), mid, d.end());
          double spacing = 0;
          for (int m = 1; m <= kSpacingNeighbors; ++m) spacing += (points[row[m]] - p).norm();
          spacing /= kSpacingNeighbors * r.sd;
          const double distance = *mid / r.unit;
          const double score =
              std::max(distance / params.distance_threshold, spacing / params.spacing_threshold);
          r.distance[i] = float(distance);
          r.spacing[i] = float(spacing);
          r.score[i] = float(score);
          r.mask[i] = score > 1.0 ? 1 : 0;
        }
      },
      run.progress, "outliers");
  r.outliers = std::size_t(std::count(r.mask.begin(), r.mask.end(), std::uint8_t(1)));
  return r;
}

void flag_outliers(Cloud& cloud, const OutlierResult& result) {
  if (result.mask.size() != cloud.size() || result.score.size() != cloud.size())
    throw InputError("flag_outliers: the result has " + std::to_string(result.mask.size()) +
                     " points, the cloud " + std::to_string(cloud.size()));
  auto set = [&](const char* name, const char* type, std::vector<double> values) {
    for (ExtraProperty& e : cloud.extras)
      if (e.name == name) {
        e.type = type;
        e.values = std::move(values);
        return;
      }
    cloud.extras.push_back({name, type, std::move(values)});
  };
  set("outlier", "uchar", std::vector<double>(result.mask.begin(), result.mask.end()));
  set("outlier_score", "float", std::vector<double>(result.score.begin(), result.score.end()));
}

std::size_t remove_masked(Cloud& cloud, const std::vector<std::uint8_t>& mask) {
  const std::size_t n = cloud.size();
  if (mask.size() != n)
    throw InputError("remove_masked: the mask has " + std::to_string(mask.size()) +
                     " entries, the cloud " + std::to_string(n) + " points");
  auto keep = [&](auto& v) {
    if (v.size() != n) return;  // an absent field
    std::size_t out = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (!mask[i]) v[out++] = v[i];
    v.resize(out);
  };
  keep(cloud.positions);
  keep(cloud.normals);
  keep(cloud.k1);
  keep(cloud.k2);
  keep(cloud.d1);
  keep(cloud.quality);
  for (ExtraProperty& e : cloud.extras) keep(e.values);
  return n - cloud.size();
}

}  // namespace pointjet
