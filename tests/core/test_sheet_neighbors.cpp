// Sheet-aware neighbourhoods (docs/method.md §1) against constructed ground truth: two
// parallel noisy sheets closer than the neighbourhood, and single sheets (a noisy plane,
// a sphere) where the selection must leave the k nearest neighbours alone.
#include <pointjet/neighbors.hpp>

#include "core/local_pca.hpp"
#include "core/sheet_neighbors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace pointjet;

namespace {

constexpr int kK = 25;
constexpr int kCandidates = 2 * kK;
constexpr double kSeparation = 3.0;  // the pipeline's default (NeighborParams)

// n points on each of the planes z = 0 and z = gap over [0, 1]^2 with Gaussian noise.
Points two_sheets(std::size_t n, double gap, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, sigma);
  Points p;
  for (std::size_t i = 0; i < 2 * n; ++i)
    p.emplace_back(u(rng), u(rng), (i < n ? 0.0 : gap) + g(rng));
  return p;
}

// n points uniform on the unit sphere.
Points sphere(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Points p;
  while (p.size() < n) {
    const Vec3 v(g(rng), g(rng), g(rng));
    if (v.norm() > 1e-6) p.push_back(v.normalized());
  }
  return p;
}

bool on_lower(std::size_t i, std::size_t n) { return i < n; }

struct Counts {
  double own_share = 0;        // of the selected entries, those on the row's own sheet
  double separated_share = 0;  // rows where a second sheet was left out
  double unchanged_share = 0;  // rows equal to the k nearest
};

Counts select_all(const Points& p, std::size_t n_lower) {
  const NeighborTable wide = build_neighbors(p, kCandidates);
  detail::SheetSelector selector(kCandidates, kK, kSeparation);
  std::vector<int> chosen(kK);
  std::size_t own = 0, total = 0, separated = 0, unchanged = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Index* cand = wide.row(i);
    separated += selector.select(p, cand, chosen.data()) ? 1 : 0;
    EXPECT_EQ(chosen[0], 0);  // the point itself stays first
    bool same = true;
    for (int m = 0; m < kK; ++m) {
      const int c = chosen[std::size_t(m)];
      same = same && c == m;
      own += on_lower(std::size_t(cand[c]), n_lower) == on_lower(i, n_lower);
      ++total;
    }
    unchanged += same;
  }
  return {double(own) / double(total), double(separated) / double(p.size()),
          double(unchanged) / double(p.size())};
}

// The selection as docs/method.md §1 "Sheets" states it, one split at a time in scalar
// code: the selector computes the splits' separations on vector lanes and must choose
// the same entries, bit for bit.
// One plane of the §1 rule: the PCA plane of the nearest `support` candidates, the best
// split of the offsets, the reach test. True with the own group in `own` on a split.
bool reference_split(const std::vector<Vec3>& u, int support, double separation,
                     std::vector<char>& own) {
  const std::size_t K = u.size();
  const int min_group = std::max(4, int(K) / 8);
  const std::vector<double> ones(K, 1.0);
  const detail::LocalPca pca = detail::weighted_pca(u.data(), ones.data(), support, false);
  const Vec3 n = pca.frame.col(2);
  std::vector<double> z(K);
  for (std::size_t m = 0; m < K; ++m) z[m] = n.dot(u[m] - pca.centroid);
  std::vector<double> s = z, prefix(K + 1, 0.0), prefix2(K + 1, 0.0);
  std::sort(s.begin(), s.end());
  for (std::size_t m = 0; m < K; ++m) {
    prefix[m + 1] = prefix[m] + s[m];
    prefix2[m + 1] = prefix2[m] + s[m] * s[m];
  }
  double best = 0, cut = 0;
  for (std::size_t j = std::size_t(min_group); j + std::size_t(min_group) <= K; ++j) {
    const double n1 = double(j), n2 = double(K - j);
    const double m1 = prefix[j] / n1, m2 = (prefix[K] - prefix[j]) / n2;
    const double v1 = std::max(0.0, prefix2[j] / n1 - m1 * m1);
    const double v2 = std::max(0.0, (prefix2[K] - prefix2[j]) / n2 - m2 * m2);
    const double pooled = (n1 * v1 + n2 * v2) / double(K);
    if (!(pooled > 0)) continue;
    const double d = (m2 - m1) / std::sqrt(pooled);
    if (d > best) {
      best = d;
      cut = 0.5 * (s[j - 1] + s[j]);
    }
  }
  if (best < separation) return false;
  const bool upper = z[0] > cut;
  double rho_own = 0, rho_other = 0;
  int n_own = 0, n_other = 0;
  for (std::size_t m = 0; m < K; ++m) {
    const double rho2 = (u[m] - pca.centroid).squaredNorm() - z[m] * z[m];
    own[m] = (z[m] > cut) == upper;
    (own[m] ? rho_own : rho_other) += rho2;
    ++(own[m] ? n_own : n_other);
  }
  return n_own > 0 && n_other > 0 && rho_other / n_other <= rho_own / n_own;
}

std::vector<int> reference_selection(const Points& p, const Index* cand) {
  const std::size_t K = kCandidates;
  std::vector<Vec3> u(K);
  for (std::size_t m = 0; m < K; ++m) u[m] = p[std::size_t(cand[m])] - p[std::size_t(cand[0])];
  // The nearest half's plane, else that of all candidates at 0.5 more separation.
  std::vector<char> own(K, 1);
  const bool split = reference_split(u, std::max(7, kK / 2), kSeparation, own) ||
                     reference_split(u, int(K), kSeparation + 0.5, own);
  std::vector<int> out;
  if (!split) {
    for (int m = 0; m < kK; ++m) out.push_back(m);
    return out;
  }
  int missing = kK - int(std::count(own.begin(), own.end(), char(1)));
  for (std::size_t m = 0; m < K && missing > 0; ++m)
    if (!own[m]) {
      own[m] = 1;
      --missing;
    }
  for (std::size_t m = 0; m < K && int(out.size()) < kK; ++m)
    if (own[m]) out.push_back(int(m));
  return out;
}

TEST(SheetNeighbors, TheSelectionIsTheDocumentedRuleBitForBit) {
  // Gaps from well apart to blended, so that the best split's separation falls on both
  // sides of the threshold, and a sphere (one curved sheet).
  std::size_t rows = 0, separated = 0;
  std::vector<Points> clouds;
  for (const double gap : {0.02, 0.05, 0.08, 0.12})
    clouds.push_back(two_sheets(1500, gap, 0.01, 7));
  clouds.push_back(sphere(3000, 8));
  for (const Points& p : clouds) {
    const NeighborTable wide = build_neighbors(p, kCandidates);
    detail::SheetSelector selector(kCandidates, kK, kSeparation);
    std::vector<int> chosen(kK);
    for (std::size_t i = 0; i < p.size(); ++i) {
      separated += selector.select(p, wide.row(i), chosen.data());
      ASSERT_EQ(chosen, reference_selection(p, wide.row(i))) << "row " << i;
      ++rows;
    }
  }
  // Both outcomes occur often enough for the comparison to mean something.
  EXPECT_GT(separated, rows / 10);
  EXPECT_LT(separated, rows * 9 / 10);
}

TEST(SheetNeighbors, TwoSheetsCloserThanTheNeighbourhoodAreSeparated) {
  // Spacing ~0.01 per sheet. The plain 25-NN (3D radius ~0.028 on one sheet) reaches the
  // other sheet at gap 0.02, while the nearest k/2, which give the local plane, mostly
  // stay on the own one: the window the selection is made for (docs/method.md §1).
  const std::size_t n = 10000;
  const double gap = 0.02, sigma = 0.0015;  // gap / sigma ~ 13
  const Points p = two_sheets(n, gap, sigma, 3);
  const NeighborTable plain = build_neighbors(p, kK);
  std::size_t own_plain = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int m = 0; m < kK; ++m)
      own_plain += on_lower(std::size_t(plain.row(i)[m]), n) == on_lower(i, n);
  const double plain_share = double(own_plain) / double(p.size() * kK);
  ASSERT_LT(plain_share, 0.9) << "the test case must mix the sheets without selection";
  const Counts c = select_all(p, n);
  // Plain rows: about 77% of their entries on the own sheet. Selected: above 90%, the
  // rest in rows near the square's border and in the few rows whose nearest half already
  // mixes the sheets.
  EXPECT_GT(c.own_share, 0.9);
  EXPECT_GT(c.separated_share, 0.75);
}

TEST(SheetNeighbors, SheetsSoCloseThatTheNearestHalfMixesThemAreSeparated) {
  // Gap 1.5 x spacing: the nearest 12 hold about a third of the other sheet, so their
  // plane tilts towards the sheets' normal and its offsets blur. The plane of all
  // candidates still lies along the sheets (docs/method.md §1, step 2).
  const std::size_t n = 10000;
  const double gap = 0.015, sigma = 0.002;  // spacing ~0.01; gap / sigma 7.5
  const Points p = two_sheets(n, gap, sigma, 13);
  const NeighborTable plain = build_neighbors(p, kK);
  std::size_t own_plain = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int m = 0; m < kK; ++m)
      own_plain += on_lower(std::size_t(plain.row(i)[m]), n) == on_lower(i, n);
  ASSERT_LT(double(own_plain) / double(p.size() * kK), 0.7) << "the rows must mix the sheets";
  // Measured: plain rows hold 66% of their entries on the own sheet; the nearest half's
  // plane alone splits 54% of the rows (76% own entries), both planes 89% (88%).
  const Counts c = select_all(p, n);
  EXPECT_GT(c.separated_share, 0.8);
  EXPECT_GT(c.own_share, 0.85);
}

TEST(SheetNeighbors, ASingleNoisyPlaneKeepsItsNearestNeighbours) {
  const Points p = two_sheets(20000, 0.0, 0.003, 5);  // one plane (both halves at z = 0)
  const Counts c = select_all(p, p.size());
  // A split of one noisy sheet is a chance event of the noise: measured 17% of the rows
  // at this noise (0.3 x spacing); docs/method.md §1 states at most a quarter.
  EXPECT_GT(c.unchanged_share, 0.75);
}

TEST(SheetNeighbors, ACleanSphereKeepsItsNearestNeighbours) {
  // Curvature splits the offsets of a single sheet by distance, not by side: not a sheet.
  const Points p = sphere(20000, 7);
  const Counts c = select_all(p, p.size());
  EXPECT_GT(c.unchanged_share, 0.99);
}

TEST(SheetNeighbors, TheTableKeepsTheRowLayoutAndMatchesThePlainOneWithoutSelection) {
  const Points p = two_sheets(5000, 0.022, 0.002, 11);  // spacing ~0.014: the window above
  const NeighborTable plain = build_neighbors(p, kK);
  const detail::SheetNeighbors off = detail::build_sheet_neighbors(p, kK, 0.0);
  EXPECT_EQ(off.table.index, plain.index);
  EXPECT_EQ(off.table.radius, plain.radius);
  EXPECT_EQ(off.separated, 0u);
  const detail::SheetNeighbors on = detail::build_sheet_neighbors(p, kK, kSeparation, 2);
  EXPECT_GT(on.separated, p.size() / 2);
  EXPECT_DOUBLE_EQ(on.table.spacing, plain.spacing);  // s_d: the nearest others, any sheet
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Index* row = on.table.row(i);
    EXPECT_EQ(row[0], Index(i));
    double far = 0;
    for (int m = 1; m < kK; ++m) {
      EXPECT_NE(row[m], row[m - 1]);
      far = std::max(far, (p[std::size_t(row[m])] - p[i]).norm());
    }
    EXPECT_NEAR(on.table.radius[i], far, 1e-6 * far);
    if (HasFailure()) break;
  }
  // The same table for any thread count.
  EXPECT_EQ(detail::build_sheet_neighbors(p, kK, kSeparation, 1).table.index, on.table.index);
}

}  // namespace

namespace {

// The selector sorts its offsets with this network: for every candidate count up to 2 x
// 100, random values (with repeats and zeros of both signs) come out as std::sort orders
// them, and every 0-1 input of up to 16 values comes out sorted (the 0-1 principle:
// then the network sorts any input of that size).
TEST(SheetNeighbors, TheSortingNetworkSorts) {
  std::mt19937_64 rng(4);
  std::uniform_int_distribution<int> pick(-3, 3);
  std::normal_distribution<double> g(0, 1);
  for (int n = 1; n <= 100; ++n) {
    const auto net = detail::sorting_network(n);
    for (const auto& [a, b] : net) {
      ASSERT_LT(a, b);
      ASSERT_LT(b, n);
    }
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<double> v(static_cast<std::size_t>(n));
      for (double& x : v) x = trial % 2 ? g(rng) : 0.5 * pick(rng);
      std::vector<double> expected = v;
      std::sort(expected.begin(), expected.end());
      for (const auto& [a, b] : net)
        if (v[std::size_t(b)] < v[std::size_t(a)]) std::swap(v[std::size_t(a)], v[std::size_t(b)]);
      ASSERT_EQ(v, expected) << "n = " << n;
    }
    if (n > 16) continue;
    for (unsigned bits = 0; bits < (1u << n); ++bits) {
      std::vector<int> v(static_cast<std::size_t>(n));
      for (int m = 0; m < n; ++m) v[std::size_t(m)] = (bits >> m) & 1;
      for (const auto& [a, b] : net)
        if (v[std::size_t(b)] < v[std::size_t(a)]) std::swap(v[std::size_t(a)], v[std::size_t(b)]);
      ASSERT_TRUE(std::is_sorted(v.begin(), v.end())) << "n = " << n << ", input " << bits;
    }
  }
}

// The selector on odd and even candidate counts (its two columns differ in length when K
// is odd) against the documented rule: the same rows as build_neighbors + a scalar sort.
TEST(SheetNeighbors, OddCandidateCountsSelectAsEvenOnes) {
  const Points p = two_sheets(1500, 0.05, 0.01, 9);
  for (const int K : {49, 51, 70, 71}) {
    const NeighborTable wide = build_neighbors(p, K);
    detail::SheetSelector selector(K, kK, kSeparation);
    std::vector<int> chosen(kK);
    std::size_t separated = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      separated += selector.select(p, wide.row(i), chosen.data());
      // The reference: the same rule with std::sort, on these K candidates.
      std::vector<Vec3> u(static_cast<std::size_t>(K));
      for (int m = 0; m < K; ++m) u[std::size_t(m)] = p[wide.row(i)[m]] - p[i];
      std::vector<char> own(std::size_t(K), 1);
      const bool split = reference_split(u, std::max(7, kK / 2), kSeparation, own) ||
                         reference_split(u, K, kSeparation + 0.5, own);
      std::vector<int> expected;
      if (!split) {
        for (int m = 0; m < kK; ++m) expected.push_back(m);
      } else {
        int missing = kK - int(std::count(own.begin(), own.end(), char(1)));
        for (int m = 0; m < K && missing > 0; ++m)
          if (!own[std::size_t(m)]) {
            own[std::size_t(m)] = 1;
            --missing;
          }
        for (int m = 0; m < K && int(expected.size()) < kK; ++m)
          if (own[std::size_t(m)]) expected.push_back(m);
      }
      ASSERT_EQ(chosen, expected) << "K = " << K << ", row " << i;
    }
    EXPECT_GT(separated, p.size() / 10) << "K = " << K;
  }
}

}  // namespace
