#include "core/sheet_neighbors.hpp"

#include <pointjet/errors.hpp>

#include "core/local_pca.hpp"

#include <algorithm>
#include <cmath>

namespace pointjet::detail {

namespace {
// The local plane is the PCA plane of the nearest half of the neighbourhood (at least 7
// points): near a thin wall the nearest candidates lie mostly on the point's own sheet.
constexpr int kMinPlaneSupport = 7;
// A group holds at least this share of the candidates (and 4 points): a few stray
// offsets in the tail of the noise are no sheet.
constexpr int kMinGroupDivisor = 8;
// The plane of all candidates asks for this much more separation. The best split of K = 50
// Gaussian offsets reaches 3 pooled standard deviations in 39% of the draws and 3.5 in
// 3% (simulated; docs/sweep.md, "Sheets: the plane of all candidates").
constexpr double kAllCandidatesExtraSeparation = 0.5;
}  // namespace

SheetSelector::SheetSelector(int candidates, int k, double min_separation)
    : K_(candidates),
      k_(k),
      plane_support_(std::min(candidates, std::max(kMinPlaneSupport, k / 2))),
      min_group_(std::max(4, candidates / kMinGroupDivisor)),
      min_separation_(min_separation),
      u_(std::size_t(candidates)),
      z_(std::size_t(candidates)),
      sorted_(std::size_t(candidates)),
      prefix_(std::size_t(candidates) + 1),
      prefix2_(std::size_t(candidates) + 1),
      own_(std::size_t(candidates)),
      ones_(std::size_t(candidates), 1.0) {
  if (k < 1 || candidates < k) throw InputError("sheet selection needs at least k candidates");
}

bool SheetSelector::split_offsets(int support, double min_separation) {
  const std::size_t K = std::size_t(K_);
  const LocalPca pca = weighted_pca(u_.data(), ones_.data(), support, false);
  const Vec3 n = pca.frame.col(2);
  for (std::size_t m = 0; m < K; ++m) z_[m] = n.dot(u_[m] - pca.centroid);

  // The best split of the sorted offsets: separation of the two means in units of the
  // pooled standard deviation.
  sorted_ = z_;
  std::sort(sorted_.begin(), sorted_.end());
  prefix_[0] = prefix2_[0] = 0;
  for (std::size_t m = 0; m < K; ++m) {
    prefix_[m + 1] = prefix_[m] + sorted_[m];
    prefix2_[m + 1] = prefix2_[m] + sorted_[m] * sorted_[m];
  }
  double best = 0, cut = 0;
  for (std::size_t s = std::size_t(min_group_); s + std::size_t(min_group_) <= K; ++s) {
    const double n1 = double(s), n2 = double(K - s);
    const double m1 = prefix_[s] / n1, m2 = (prefix_[K] - prefix_[s]) / n2;
    const double v1 = std::max(0.0, prefix2_[s] / n1 - m1 * m1);
    const double v2 = std::max(0.0, (prefix2_[K] - prefix2_[s]) / n2 - m2 * m2);
    const double pooled = (n1 * v1 + n2 * v2) / double(K);
    if (!(pooled > 0)) continue;
    const double d = (m2 - m1) / std::sqrt(pooled);
    if (d > best) {
      best = d;
      cut = 0.5 * (sorted_[s - 1] + sorted_[s]);
    }
  }
  if (best < min_separation) return false;
  // Both groups must reach as far out along the plane: mean squared tangential distance
  // of the other group at most that of the own group.
  const bool upper = z_[0] > cut;
  double rho_own = 0, rho_other = 0;
  int n_own = 0, n_other = 0;
  for (std::size_t m = 0; m < K; ++m) {
    const double rho2 = (u_[m] - pca.centroid).squaredNorm() - z_[m] * z_[m];
    own_[m] = (z_[m] > cut) == upper;
    if (own_[m]) {
      rho_own += rho2;
      ++n_own;
    } else {
      rho_other += rho2;
      ++n_other;
    }
  }
  return n_own > 0 && n_other > 0 && rho_other / n_other <= rho_own / n_own;
}

bool SheetSelector::select(const Points& points, const Index* cand, int* out) {
  const std::size_t K = std::size_t(K_);
  const Vec3& p = points[std::size_t(cand[0])];
  for (std::size_t m = 0; m < K; ++m) u_[m] = points[std::size_t(cand[m])] - p;

  // The nearest half first; where two sheets lie so close that the nearest half mixes
  // them, its plane tilts and the offsets blur, and the plane of all candidates (which
  // reach farther along the sheets than across) takes over, with a stricter separation:
  // a second look at one noisy sheet is a second chance for a split by chance.
  bool split = false;
  if (min_separation_ > 0 && K_ >= 2 * min_group_) {
    split = split_offsets(plane_support_, min_separation_);
    if (!split && K_ > plane_support_)
      split = split_offsets(K_, min_separation_ + kAllCandidatesExtraSeparation);
  }

  if (!split) {
    for (int m = 0; m < k_; ++m) out[m] = m;
    return false;
  }
  // The k nearest of the own group; too few there, the nearest of the others fill up.
  int missing = k_ - int(std::count(own_.begin(), own_.end(), char(1)));
  for (std::size_t m = 0; m < K && missing > 0; ++m)
    if (!own_[m]) {
      own_[m] = 1;
      --missing;
    }
  int filled = 0;
  for (std::size_t m = 0; m < K && filled < k_; ++m)
    if (own_[m]) out[filled++] = int(m);
  return true;
}

}  // namespace pointjet::detail
