#include "core/sheet_neighbors.hpp"

#include <pointjet/errors.hpp>

#include "core/local_pca.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

std::vector<std::pair<int, int>> sorting_network(int n) {
  std::vector<std::pair<int, int>> net;
  int size = 1;
  while (size < n) size *= 2;
  for (int p = 1; p < size; p *= 2)
    for (int k = p; k >= 1; k /= 2)
      for (int j = k % p; j + k < size; j += 2 * k)
        for (int i = 0; i < k && i + j + k < size; ++i)
          if ((i + j) / (2 * p) == (i + j + k) / (2 * p) && i + j + k < n)
            net.emplace_back(i + j, i + j + k);
  return net;
}

void sort_column_pairs(double* c, const std::vector<std::pair<int, int>>& network) {
#if defined(__SSE2__)
  for (const auto& [a, b] : network) {
    const __m128d x = _mm_loadu_pd(c + 2 * a), y = _mm_loadu_pd(c + 2 * b);
    _mm_storeu_pd(c + 2 * a, _mm_min_pd(x, y));
    _mm_storeu_pd(c + 2 * b, _mm_max_pd(y, x));
  }
#else
  for (const auto& [a, b] : network)
    for (int lane = 0; lane < 2; ++lane) {
      const double x = c[2 * a + lane], y = c[2 * b + lane];
      c[2 * a + lane] = y < x ? y : x;
      c[2 * b + lane] = x > y ? x : y;
    }
#endif
}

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
      ones_(std::size_t(candidates), 1.0),
      separation_(std::size_t(candidates) + 1) {
  if (k < 1 || candidates < k) throw InputError("sheet selection needs at least k candidates");
  const int rows = (candidates + 1) / 2;
  columns_.assign(2 * std::size_t(rows + 1), std::numeric_limits<double>::infinity());
  network_ = sorting_network(rows);
  reciprocal_.resize(std::size_t(candidates) + 1, 0.0);
  for (int m = 1; m <= candidates; ++m) reciprocal_[std::size_t(m)] = 1.0 / m;
}

// The offsets in two columns, each sorted by the same network on the two SSE2 lanes, then
// merged: 4x faster than an insertion sort on 50 values (which was 60% of the selection).
// Sorting moves values only, so the result is that of any sort: only zeros of either
// sign could trade places, which changes no sum or comparison below. min(x, y) and
// max(y, x) keep both when x and y are zeros of opposite signs.
void SheetSelector::sort_offsets() {
  const std::size_t K = std::size_t(K_);
  double* c = columns_.data();
  for (std::size_t m = 0; m < K; ++m) c[m] = z_[m];
  // The odd column's last slot when K is odd, then the sentinel row (never written).
  if (K % 2) c[K] = std::numeric_limits<double>::infinity();
  sort_column_pairs(c, network_);
  // Merge the columns (each ends in +inf, and the offsets are finite), and sum them up.
  std::size_t i = 0, j = 0;
  prefix_[0] = prefix2_[0] = 0;
  for (std::size_t m = 0; m < K; ++m) {
    const double x = c[2 * i], y = c[2 * j + 1];
    const bool right = y < x;
    const double v = right ? y : x;
    sorted_[m] = v;
    prefix_[m + 1] = prefix_[m] + v;
    prefix2_[m + 1] = prefix2_[m] + v * v;
    j += right;
    i += !right;
  }
}

// Whether the best split of the sorted offsets can reach `min_separation`, from the
// prefix sums, with reciprocals of the group sizes and without roots: the exact
// separations below differ from these by rounding (relative 1e-15 of the terms), far
// inside the margins, so a false here is the exact rule's false. Most rows (one sheet)
// stop here: a division and a root per split cost 4x these multiplications.
bool SheetSelector::any_split_may_reach(double min_separation) const {
  const std::size_t K = std::size_t(K_);
  const std::size_t lo = std::size_t(min_group_), hi = K - std::size_t(min_group_);
  const double total = prefix_[K], total2 = prefix2_[K];
  const double t2 = min_separation * min_separation;
  // Margins: the pooled variance is known to kAbsolute x the mean square (its terms'
  // scale), the squared difference of the means to kRelative x the means' squares.
  constexpr double kRelative = 1e-12, kAbsolute = 1e-12;
  const double slack = kAbsolute * total2 / double(K);
  const double rk = 1.0 / double(K);
  std::size_t s = lo;
#if defined(__SSE2__)
  const __m128d zero = _mm_setzero_pd(), vt = _mm_set1_pd(total), vt2 = _mm_set1_pd(total2);
  const __m128d vrk = _mm_set1_pd(rk), vrel = _mm_set1_pd(1 + kRelative);
  const __m128d vrel2 = _mm_set1_pd(kRelative), vt2s = _mm_set1_pd(t2);
  const __m128d vslack = _mm_set1_pd(slack), vk = _mm_set1_pd(double(K));
  __m128d any = zero;
  for (; s + 1 <= hi; s += 2) {
    const __m128d n1 = _mm_set_pd(double(s + 1), double(s)), n2 = _mm_sub_pd(vk, n1);
    const __m128d r1 = _mm_loadu_pd(&reciprocal_[s]);
    const __m128d r2s = _mm_set_pd(reciprocal_[K - s - 1], reciprocal_[K - s]);
    const __m128d p = _mm_loadu_pd(&prefix_[s]), p2 = _mm_loadu_pd(&prefix2_[s]);
    const __m128d m1 = _mm_mul_pd(p, r1), m2 = _mm_mul_pd(_mm_sub_pd(vt, p), r2s);
    const __m128d v1 = _mm_max_pd(_mm_sub_pd(_mm_mul_pd(p2, r1), _mm_mul_pd(m1, m1)), zero);
    const __m128d v2 =
        _mm_max_pd(_mm_sub_pd(_mm_mul_pd(_mm_sub_pd(vt2, p2), r2s), _mm_mul_pd(m2, m2)), zero);
    const __m128d pooled = _mm_mul_pd(_mm_add_pd(_mm_mul_pd(n1, v1), _mm_mul_pd(n2, v2)), vrk);
    const __m128d d = _mm_sub_pd(m2, m1);
    const __m128d a =
        _mm_add_pd(_mm_mul_pd(_mm_mul_pd(d, d), vrel),
                   _mm_mul_pd(vrel2, _mm_add_pd(_mm_mul_pd(m1, m1), _mm_mul_pd(m2, m2))));
    any = _mm_or_pd(any, _mm_cmpge_pd(a, _mm_mul_pd(vt2s, _mm_sub_pd(pooled, vslack))));
  }
  if (_mm_movemask_pd(any)) return true;
#endif
  for (; s <= hi; ++s) {
    const double n1 = double(s), n2 = double(K - s);
    const double r1 = reciprocal_[s], r2 = reciprocal_[K - s];
    const double m1 = prefix_[s] * r1, m2 = (total - prefix_[s]) * r2;
    const double v1 = std::max(0.0, prefix2_[s] * r1 - m1 * m1);
    const double v2 = std::max(0.0, (total2 - prefix2_[s]) * r2 - m2 * m2);
    const double pooled = (n1 * v1 + n2 * v2) * rk;
    const double d = m2 - m1;
    if (d * d * (1 + kRelative) + kRelative * (m1 * m1 + m2 * m2) >= t2 * (pooled - slack))
      return true;
  }
  return false;
}

bool SheetSelector::split_offsets(int support, double min_separation) {
  const std::size_t K = std::size_t(K_);
  const LocalPca pca = weighted_pca(u_.data(), ones_.data(), support, false);
  const Vec3 n = pca.frame.col(2);
  for (std::size_t m = 0; m < K; ++m) z_[m] = n.dot(u_[m] - pca.centroid);

  // The best split of the sorted offsets: separation of the two means in units of the
  // pooled standard deviation.
  sort_offsets();
  const std::size_t lo = std::size_t(min_group_), hi = K - std::size_t(min_group_);
  const double total = prefix_[K], total2 = prefix2_[K];
  if (!any_split_may_reach(min_separation)) return false;
  // Every split's separation first, two at a time on SSE2 lanes (the same IEEE
  // operations in the same order, so the same values: the divisions and the root were
  // a third of the selection's time), then the first split of the largest.
  std::size_t s = lo;
#if defined(__SSE2__)
  const __m128d zero = _mm_setzero_pd(), vk = _mm_set1_pd(double(K));
  const __m128d vt = _mm_set1_pd(total), vt2 = _mm_set1_pd(total2);
  for (; s + 1 <= hi; s += 2) {
    const __m128d n1 = _mm_set_pd(double(s + 1), double(s));
    const __m128d n2 = _mm_sub_pd(vk, n1);
    const __m128d p = _mm_loadu_pd(&prefix_[s]), p2 = _mm_loadu_pd(&prefix2_[s]);
    const __m128d m1 = _mm_div_pd(p, n1), m2 = _mm_div_pd(_mm_sub_pd(vt, p), n2);
    // _mm_max_pd(x, 0) is std::max(0.0, x), NaN and signed zeros included.
    const __m128d v1 = _mm_max_pd(_mm_sub_pd(_mm_div_pd(p2, n1), _mm_mul_pd(m1, m1)), zero);
    const __m128d v2 =
        _mm_max_pd(_mm_sub_pd(_mm_div_pd(_mm_sub_pd(vt2, p2), n2), _mm_mul_pd(m2, m2)), zero);
    const __m128d pooled = _mm_div_pd(_mm_add_pd(_mm_mul_pd(n1, v1), _mm_mul_pd(n2, v2)), vk);
    const __m128d d = _mm_div_pd(_mm_sub_pd(m2, m1), _mm_sqrt_pd(pooled));
    _mm_storeu_pd(&separation_[s], _mm_and_pd(_mm_cmpgt_pd(pooled, zero), d));
  }
#endif
  for (; s <= hi; ++s) {
    const double n1 = double(s), n2 = double(K - s);
    const double m1 = prefix_[s] / n1, m2 = (total - prefix_[s]) / n2;
    const double v1 = std::max(0.0, prefix2_[s] / n1 - m1 * m1);
    const double v2 = std::max(0.0, (total2 - prefix2_[s]) / n2 - m2 * m2);
    const double pooled = (n1 * v1 + n2 * v2) / double(K);
    const double d = (m2 - m1) / std::sqrt(pooled);
    separation_[s] = pooled > 0 ? d : 0.0;
  }
  double best = 0, cut = 0;
  for (s = lo; s <= hi; ++s)
    if (separation_[s] > best) {
      best = separation_[s];
      cut = 0.5 * (sorted_[s - 1] + sorted_[s]);
    }
  if (best >= min_separation) {
    // Both groups must reach as far out along the plane: mean squared tangential
    // distance of the other group at most that of the own group.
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
  return false;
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
