#include "pipeline/residual_coherence.hpp"

#include "core/float_kdtree.hpp"
#include "core/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pointjet::detail {
namespace {

// The partner of each point: among this many nearest others of the output.
constexpr std::size_t kPartnerCandidates = 8;
// The statistic is of medians: beyond this many points it reads every s-th point (in the
// caller's order, spatial in the pipeline), s the least that keeps it under.
constexpr std::size_t kMeasuredPoints = 250000;
// Median of chi^2 with one degree of freedom, and the MAD's Gaussian consistency factor.
constexpr double kChi2Median = 0.454936423119572;
constexpr double kMadToSigma = 1.482602218505602;

double median_of(std::vector<double> v) {
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

double residual_coherence(const Points& output, const std::vector<Eigen::Vector3f>& normals,
                          const std::vector<double>& residual,
                          const std::function<bool(std::size_t, std::size_t)>& same_input,
                          int threads, const ProgressCallback& progress,
                          const std::vector<std::uint8_t>& measured) {
  const std::size_t n = output.size();
  if (n < 10 || normals.size() != n || residual.size() != n) return 0;
  if (!measured.empty() && measured.size() != n) return 0;
  std::vector<std::size_t> which;  // the points measured, when not all of them
  if (!measured.empty())
    for (std::size_t i = 0; i < n; ++i)
      if (measured[i]) which.push_back(i);
  const std::size_t candidates = measured.empty() ? n : which.size();
  if (candidates < 10) return 0;
  // The candidates only: their float distances are enough to pick a partner, and a query
  // asks for one more than it needs (the point itself is among its own nearest).
  FloatKdTree tree(output, threads);
  tree.prepare(kPartnerCandidates + 1);
  const std::size_t stride = (candidates + kMeasuredPoints - 1) / kMeasuredPoints;
  const std::size_t count = (candidates + stride - 1) / stride;
  constexpr double kNone = -1;
  std::vector<double> pair(count, kNone), spread(count);
  parallel_for(
      count, threads,
      [&](std::size_t begin, std::size_t end) {
        FloatKdTree::Scratch scratch;
        float q[3];
        for (std::size_t s = begin; s < end; ++s) {
          const std::size_t i = which.empty() ? s * stride : which[s * stride];
          spread[s] = residual[i];
          tree.to_float(output[i], q);
          const std::size_t found = tree.search(q, kPartnerCandidates + 1,
                                                std::numeric_limits<float>::infinity(), scratch);
          const Vec3 ni = normals[i].cast<double>();
          double best = std::numeric_limits<double>::infinity();
          std::size_t partner = n;
          for (std::size_t m = 0; m < found; ++m) {
            const std::size_t j = FloatKdTree::key_index(scratch.keys[m]);
            if (j == i || same_input(i, j)) continue;
            const Vec3 d = output[j] - output[i];
            const double h = d.dot(ni);
            const double t2 = d.squaredNorm() - h * h;  // squared distance in the tangent plane
            if (t2 < best) {
              best = t2;
              partner = j;
            }
          }
          if (partner == n) continue;
          const double aligned = normals[partner].cast<double>().dot(ni) < 0 ? -1.0 : 1.0;
          const double diff = residual[i] - aligned * residual[partner];
          pair[s] = diff * diff;
        }
      },
      progress, "residuals");
  pair.erase(std::remove_if(pair.begin(), pair.end(), [](double v) { return !(v >= 0); }),
             pair.end());
  if (pair.size() < 10) return 0;
  const double white = median_of(std::move(pair)) / (2 * kChi2Median);
  if (!(white > 0) || !std::isfinite(white)) return 0;
  const double centre = median_of(spread);
  for (double& r : spread) r = std::abs(r - centre);
  const double mad = kMadToSigma * median_of(std::move(spread));
  const double c = mad * mad / white;
  return std::isfinite(c) ? c : 0;
}

double residual_coherence(const Points& input, const Points& output, const Points& normals,
                          int threads, const ProgressCallback& progress) {
  const std::size_t n = output.size();
  if (input.size() != n || normals.size() != n) return 0;
  std::vector<double> residual(n);
  std::vector<Eigen::Vector3f> unit(n);
  for (std::size_t i = 0; i < n; ++i) {
    residual[i] = (input[i] - output[i]).dot(normals[i]);
    unit[i] = normals[i].cast<float>();
  }
  return residual_coherence(
      output, unit, residual, [&](std::size_t a, std::size_t b) { return input[a] == input[b]; },
      threads, progress);
}

}  // namespace pointjet::detail
