#include "pipeline/output_normals.hpp"

#include "core/float_kdtree.hpp"
#include "core/local_pca.hpp"
#include "core/method_constants.hpp"
#include "core/parallel.hpp"

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pointjet::detail {

void validate_output_normals(const OutputNormalParams& p) {
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(p.smooth_energy) || !finite(p.energy_from) || !finite(p.energy_to) ||
      !(p.smooth_energy >= 0) || !(p.energy_from >= p.smooth_energy) ||
      !(p.energy_to > p.energy_from))
    throw InputError(
        "output normals: the energies must be finite, 0 <= smooth_energy <= energy_from < "
        "energy_to");
  if (!finite(p.linearity_from) || !finite(p.linearity_to) || !(p.linearity_from >= 0) ||
      !(p.linearity_to > p.linearity_from) || !(p.linearity_to <= 1))
    throw InputError("output normals: the linearity ramp must satisfy 0 <= from < to <= 1");
  if (p.line_neighbors < 3 || p.min_line_points < 3 || p.min_line_points > p.line_neighbors)
    throw InputError(
        "output normals: line_neighbors >= 3 and 3 <= min_line_points <= line_neighbors");
}

double energy_of_log_quality(double log_quality) {
  if (!(log_quality > -std::numeric_limits<double>::infinity()))
    return std::numeric_limits<double>::infinity();
  return 1.0 - kQualityTau * std::min(0.0, log_quality);
}

void relative_to_median(std::vector<float>& energy) {
  std::vector<float> finite;
  finite.reserve(energy.size());
  for (const float e : energy)
    if (std::isfinite(e)) finite.push_back(e);
  if (finite.empty()) return;
  auto mid = finite.begin() + std::ptrdiff_t(finite.size() / 2);
  std::nth_element(finite.begin(), mid, finite.end());
  const float median = std::max(1.0f, *mid);
  for (float& e : energy) e /= median;
}

double falling_ramp(double x, double from, double to) {
  if (!(x > from)) return 1.0;
  if (x >= to) return 0.0;
  return (to - x) / (to - from);
}

Vec3 blend_normals(const Vec3& robust, const Vec3& plain, double w) {
  if (!(w > 0)) return robust;
  const Vec3 aligned = plain.dot(robust) < 0 ? Vec3(-plain) : plain;
  const Vec3 sum = w * aligned + (1.0 - w) * robust;
  const double len = sum.norm();
  if (!(len > 1e-12) || !std::isfinite(len)) return robust;
  return sum / len;
}

std::vector<float> plain_normal_share(const Points& points, const std::vector<float>& energy,
                                      const OutputNormalParams& p, int threads,
                                      const ProgressCallback& progress) {
  const std::size_t n = points.size();
  if (energy.size() != n) throw InputError("plain_normal_share: one energy per point expected");
  std::vector<float> share(n, 0.0f);
  std::vector<std::size_t> asks;  // the points whose share depends on their misfit set
  for (std::size_t i = 0; i < n; ++i) {
    const double e = energy[i];
    if (e <= p.smooth_energy)
      share[i] = 1.0f;
    else if (e < p.energy_to)
      asks.push_back(i);
  }
  if (asks.empty()) return share;
  const std::size_t want = std::min(n, std::size_t(p.line_neighbors));
  FloatKdTree tree(points, threads);
  tree.prepare(want);
  parallel_for(
      asks.size(), threads,
      [&](std::size_t begin, std::size_t end) {
        FloatKdTree::Scratch scratch;
        float q[3];
        std::vector<Vec3> misfit;  // offsets from point i (small beside the coordinates)
        std::vector<double> ones;
        for (std::size_t s = begin; s < end; ++s) {
          const std::size_t i = asks[s];
          tree.to_float(points[i], q);
          const std::size_t found =
              tree.search(q, want, std::numeric_limits<float>::infinity(), scratch);
          misfit.clear();
          for (std::size_t m = 0; m < found; ++m) {
            const std::size_t j = FloatKdTree::key_index(scratch.keys[m]);
            if (double(energy[j]) > p.smooth_energy) misfit.push_back(points[j] - points[i]);
          }
          double linearity = 0;
          if (int(misfit.size()) >= p.min_line_points) {
            ones.assign(misfit.size(), 1.0);
            const Vec3 l = weighted_pca(misfit.data(), ones.data(), int(misfit.size())).eigenvalues;
            if (l(2) > 0) linearity = std::clamp((l(2) - l(1)) / l(2), 0.0, 1.0);
          }
          const double w = std::min(falling_ramp(linearity, p.linearity_from, p.linearity_to),
                                    falling_ramp(double(energy[i]), p.energy_from, p.energy_to));
          share[i] = float(w);
        }
      },
      progress, "output normals", 256);
  return share;
}

}  // namespace pointjet::detail
