// evaluate(): distances and normal errors against a reference surface (docs/peers.md, "Protocol").
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/neighbors.hpp>

#include "core/parallel.hpp"
#include "eval/spacing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace pointjet {
namespace {

// Nearest rank, as tests/support's quantile: index round(q (n - 1)) of the sorted values.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const std::size_t i = std::size_t(q * double(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(i), v.end());
  return v[i];
}

}  // namespace

std::vector<double> point_distances(const Points& points, const Shape& surface, int threads) {
  std::vector<double> d(points.size());
  detail::parallel_for(points.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) d[i] = surface.distance(points[i]);
  });
  return d;
}

std::vector<double> normal_errors_deg(const Points& points, const Points& normals,
                                      const Shape& surface, int threads) {
  if (normals.size() != points.size())
    throw InputError("" + std::to_string(normals.size()) + " normals for " +
                     std::to_string(points.size()) + " points");
  std::vector<double> err(points.size());
  detail::parallel_for(points.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) err[i] = surface.normal_error_deg(points[i], normals[i]);
  });
  return err;
}

Metrics evaluate(const Points& points, const Points& normals, const Shape& surface,
                 const EvaluateOptions& options) {
  if (points.empty()) throw InputError("no points to measure");
  if (!normals.empty() && normals.size() != points.size())
    throw InputError(std::to_string(normals.size()) + " normals for " +
                     std::to_string(points.size()) + " points");
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw InputError("point " + std::to_string(i) + " is not finite");

  Metrics m;
  m.points = points.size();
  m.sd = options.sd;
  if (!(m.sd > 0.0)) {
    // The protocol's s_d: clean samples of the reference, as many as the points.
    const std::size_t n = std::max<std::size_t>(points.size(), 8);
    m.sd = detail::scaled_sampling_distance(surface.sample(n, 1).points, 7, options.threads);
  }
  m.diagonal = surface.bounding_box().diagonal().norm();

  const std::vector<double> d = point_distances(points, surface, options.threads);
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d[i]))
      throw InputError("the distance from point " + std::to_string(i) +
                       " to the reference surface is not finite (the point is too far from it)");
    m.max = std::max(m.max, d[i]);
  }
  // In units of the largest distance: squares of distances near 1e155 overflow.
  const double unit = m.max > 0 ? m.max : 1.0;
  double sum = 0, sum2 = 0;
  for (double x : d) {
    sum += x / unit;
    sum2 += (x / unit) * (x / unit);
  }
  m.mean = sum / double(d.size()) * unit;
  m.rms = std::sqrt(sum2 / double(d.size())) * unit;
  m.rms_sd = m.rms / m.sd;
  m.mean_sd = m.mean / m.sd;
  m.max_sd = m.max / m.sd;
  m.rms_diagonal = m.rms / m.diagonal;
  m.mean_diagonal = m.mean / m.diagonal;
  m.max_diagonal = m.max / m.diagonal;

  if (!normals.empty()) {
    const std::vector<double> err = normal_errors_deg(points, normals, surface, options.threads);
    double s = 0;
    for (double x : err) s += x;
    m.has_normals = true;
    m.normal_mean_deg = s / double(err.size());
    m.normal_p95_deg = quantile(err, 0.95);
  }
  return m;
}

Metrics evaluate(const Points& points, const Points& normals, const Mesh& surface,
                 const EvaluateOptions& options) {
  return evaluate(points, normals, *make_mesh_surface(surface), options);
}

std::string to_string(const Metrics& m) {
  char buf[256];
  if (m.has_normals)
    std::snprintf(buf, sizeof buf,
                  "rms %.4g sd, mean %.4g sd, max %.4g sd, normals %.3g / %.3g deg (mean / p95)",
                  m.rms_sd, m.mean_sd, m.max_sd, m.normal_mean_deg, m.normal_p95_deg);
  else
    std::snprintf(buf, sizeof buf, "rms %.4g sd, mean %.4g sd, max %.4g sd", m.rms_sd, m.mean_sd,
                  m.max_sd);
  return buf;
}

}  // namespace pointjet
