// k-NN table (docs/method.md §1): against brute force, ties and duplicates, thread-count
// determinism, sampling distances with known answers, validation errors, spatial order.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include "core/spatial_order.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>

using namespace pointjet;

namespace {

Points random_points(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Points p(n);
  for (auto& x : p) x = Vec3(u(rng), u(rng), u(rng));
  return p;
}

// The row docs/method.md §1 defines, by brute force: i first, then the others by (distance, index).
std::vector<Index> brute_row(const Points& p, std::size_t i, int k) {
  std::vector<std::pair<double, Index>> d;
  for (std::size_t j = 0; j < p.size(); ++j)
    if (j != i) d.push_back({(p[j] - p[i]).squaredNorm(), Index(j)});
  std::sort(d.begin(), d.end());
  std::vector<Index> row{Index(i)};
  for (int m = 0; m < k - 1; ++m) row.push_back(d[m].second);
  return row;
}

void expect_matches_brute_force(const Points& p, int k) {
  const NeighborTable t = build_neighbors(p, k, 2);
  ASSERT_EQ(t.n, p.size());
  ASSERT_EQ(t.k, k);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto expected = brute_row(p, i, k);
    mismatches += !std::equal(expected.begin(), expected.end(), t.row(i));
    EXPECT_NEAR(t.radius[i], (p[std::size_t(t.row(i)[k - 1])] - p[i]).norm(), 1e-6);
  }
  EXPECT_EQ(mismatches, 0u);
  // The 3D s_d (docs/method.md §2) from the same rows by hand: the mean of each row's 6 nearest
  // others.
  double total = 0;
  const int others = std::min(6, k - 1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    double s = 0;
    for (int m = 1; m <= others; ++m) s += (p[std::size_t(t.row(i)[m])] - p[i]).norm();
    total += s / others;
  }
  EXPECT_NEAR(sampling_distance(t), total / double(p.size()), 1e-6 * total / double(p.size()));
}

TEST(Neighbors, RandomCloudMatchesBruteForce) {
  expect_matches_brute_force(random_points(2000, 1), 25);
}

// A regular grid: many exact ties at every distance. Rows must follow (distance, index).
TEST(Neighbors, GridTiesAreBrokenByIndex) {
  Points p;
  for (int x = 0; x < 12; ++x)
    for (int y = 0; y < 12; ++y)
      for (int z = 0; z < 3; ++z) p.emplace_back(x, y, z);
  expect_matches_brute_force(p, 25);
}

// Exact duplicates: the point itself is first even when 30 copies share its position.
TEST(Neighbors, DuplicatesKeepSelfFirst) {
  Points p = random_points(300, 2);
  for (int c = 0; c < 30; ++c) p.push_back(p[5]);
  for (int c = 0; c < 30; ++c) p.push_back(p[7]);
  expect_matches_brute_force(p, 25);
}

// Groups larger than k, ties between whole groups (a grid of stacks), a group as large as
// the cloud's rest, and groups whose members are scattered over the index range.
TEST(Neighbors, LargeDuplicateGroupsMatchBruteForce) {
  Points p = random_points(400, 12);
  for (int c = 0; c < 200; ++c) p.push_back(Vec3::Zero());
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y)
      for (int c = 0; c < 9; ++c) p.emplace_back(2.0 + x, 2.0 + y, 0.0);
  for (int c = 0; c < 40; ++c) p.insert(p.begin() + 3 * c, p[100 + 2 * c]);
  expect_matches_brute_force(p, 25);
  expect_matches_brute_force(p, 7);
  // Fewer distinct positions than k: rows made of duplicates only.
  Points q;
  for (int c = 0; c < 60; ++c) q.emplace_back(double(c % 3), 0.0, 0.0);
  expect_matches_brute_force(q, 25);
}

// Duplicates cost no more than distinct points: 40k copies of one point (a scan's zero
// returns) beside a 20k-point cloud took 75 s when every copy was in the tree.
TEST(Neighbors, ManyDuplicatesStayFast) {
  Points p = random_points(20000, 13);
  p.resize(60000, Vec3::Zero());
  const auto t0 = std::chrono::steady_clock::now();
  const NeighborTable t = build_neighbors(p, 25, 2);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 10.0);
  // A copy's row: itself, then the 24 lowest-indexed other copies, radius 0.
  const std::size_t i = 50000;
  EXPECT_EQ(t.row(i)[0], Index(i));
  for (int m = 1; m < 25; ++m) EXPECT_EQ(t.row(i)[m], Index(20000 + m - 1));
  EXPECT_EQ(t.radius[i], 0.0f);
  const std::size_t j = 20003;  // among the first 25 copies: skips itself
  std::vector<Index> expected{Index(j)};
  for (Index m = 20000; expected.size() < 25; ++m)
    if (m != Index(j)) expected.push_back(m);
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), t.row(j)));
}

// Coordinates whose squared distances underflow (1e-160): the same rows as the cloud at
// unit scale and the scaled s_d (radii are float: they underflow to 0). Where they would
// overflow (1e160) the radii leave the float range: an error that says so, not a crash.
TEST(Neighbors, ExtremeScales) {
  const Points p = random_points(3000, 14);
  const NeighborTable ref = build_neighbors(p, 25, 2);
  const double tiny = std::ldexp(1.0, -530);
  Points q = p;
  for (Vec3& x : q) x *= tiny;
  for (const bool ordered : {false, true}) {
    const NeighborTable t = build_neighbors(q, 25, 2, {}, ordered);
    EXPECT_EQ(t.index, ref.index);
    EXPECT_NEAR(t.spacing / tiny, ref.spacing, 1e-6 * ref.spacing);
  }
  Points big = p;
  for (Vec3& x : big) x *= 1e160;
  EXPECT_THROW(build_neighbors(big, 25, 2), InputError);
  big = p;
  for (Vec3& x : big) x *= 1e308;  // differences overflow
  EXPECT_THROW(build_neighbors(big, 25, 2), InputError);
}

TEST(Neighbors, NEqualsKUsesEveryPoint) {
  const Points p = random_points(25, 3);
  const NeighborTable t = build_neighbors(p, 25, 2);
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::set<Index> s(t.row(i), t.row(i) + 25);
    EXPECT_EQ(s.size(), 25u);
    EXPECT_EQ(t.row(i)[0], Index(i));
  }
}

TEST(Neighbors, SameTableForAnyThreadCount) {
  // 100,000 points: the tree's top subtrees are built on their own threads too.
  const Points p = random_points(100000, 4);
  const NeighborTable a = build_neighbors(p, 25, 1), b = build_neighbors(p, 25, 2),
                      c = build_neighbors(p, 25, 7);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.index, c.index);
  EXPECT_EQ(a.radius, c.radius);
  EXPECT_EQ(a.spacing, c.spacing);
}

TEST(Neighbors, SpatiallyOrderedHintGivesTheSameTable) {
  // The hint only skips the Hilbert sort: on sorted points (what the pipeline passes) and
  // on unsorted ones (where it is wrong, and only slower) the table is the same, ties in a
  // grid included.
  Points p = random_points(20000, 5);
  for (int i = 0; i < 2000; ++i) p.push_back(Vec3(double(i % 40), double(i / 40), 0.0) * 0.01);
  const std::vector<Index> order = spatial_order(p);
  Points sorted(p.size());
  for (std::size_t r = 0; r < p.size(); ++r) sorted[r] = p[std::size_t(order[r])];
  for (const Points* q : {&sorted, &p}) {
    const NeighborTable a = build_neighbors(*q, 25, 2), b = build_neighbors(*q, 25, 2, {}, true);
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.radius, b.radius);
    EXPECT_EQ(a.spacing, b.spacing);
  }
}

// Each query's search is bounded by a guess from the previous query (its farthest
// neighbour plus 0.4 of the step between the two points; where fewer points lie within,
// the query runs again unbounded). In the caller's order of a random cloud, passed as if
// sorted, the steps are as long as the cloud: the guesses are useless but the rows exact.
TEST(Neighbors, QueryBoundsHoldInAnyPointOrder) {
  const Points p = random_points(3000, 21);
  std::size_t mismatches = 0;
  for (const bool ordered : {false, true}) {
    const NeighborTable t = build_neighbors(p, 25, 2, {}, ordered);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto expected = brute_row(p, i, 25);
      mismatches += !std::equal(expected.begin(), expected.end(), t.row(i));
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

// The tree searches in float and the rows follow the double distances: where distances
// differ by less than float rounding (a grid jittered by 1e-9 of its spacing: in float,
// ties everywhere; in double, none), the rows are still the double ones. Also far from
// the origin (the float copy is centred) and with copies among the jittered points.
TEST(Neighbors, DistancesBelowFloatResolutionFollowTheDoubleOrder) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> jitter(-1e-9, 1e-9);
  Points grid;
  for (int x = 0; x < 12; ++x)
    for (int y = 0; y < 12; ++y)
      for (int z = 0; z < 3; ++z)
        grid.emplace_back(x + jitter(rng), y + jitter(rng), z + jitter(rng));
  expect_matches_brute_force(grid, 25);
  expect_matches_brute_force(grid, 9);
  Points far = grid;
  for (Vec3& x : far) x += Vec3(1e6, -3e6, 2e5);
  expect_matches_brute_force(far, 25);
  Points copies = grid;
  for (std::size_t i = 0; i < grid.size(); i += 5) copies.push_back(grid[i]);
  expect_matches_brute_force(copies, 25);
  // Two clusters 1e4 apart, points 2e-3 apart within each: the float copy's rounding
  // (5e-4 at that extent) is a quarter of the spacing, so the float search proposes
  // wrong candidates near the border of every row; the rows stay the double ones.
  Points clusters = random_points(1500, 23);
  for (std::size_t i = 0; i < clusters.size(); ++i)
    clusters[i] = clusters[i] * 0.01 + Vec3(i % 2 ? 1e4 : 0.0, 0.0, 0.0);
  expect_matches_brute_force(clusters, 25);
}

// Copies are looked for only once a query meets a point at distance 0 or a tie at its
// last place: on a grid (ties everywhere) with copies of some of its points the search
// stops at the first tie, finds the copies and runs grouped; without copies it runs again
// in full. Both match brute force.
TEST(Neighbors, CopiesOnAGridWithTiesMatchBruteForce) {
  Points grid;
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 10; ++y)
      for (int z = 0; z < 3; ++z) grid.emplace_back(x, y, z);
  Points copies = grid;
  for (std::size_t i = 0; i < grid.size(); i += 7) copies.push_back(grid[i]);
  expect_matches_brute_force(grid, 25);
  expect_matches_brute_force(copies, 25);
}

// A grid stops the first search at its first tie and searches again (above): the stopped
// search reports nothing more, so the progress reaches 1 once, at the real end.
TEST(Neighbors, ProgressReachesOneOnceWhenTheSearchRunsAgain) {
  Points grid;
  for (int x = 0; x < 60; ++x)
    for (int y = 0; y < 60; ++y) grid.emplace_back(x, y, 0.0);
  int ones = 0;
  double last = 0;
  const NeighborTable t = build_neighbors(grid, 9, 2, [&](std::string_view, double f) {
    ones += f == 1.0;
    last = f;
    return true;
  });
  EXPECT_EQ(ones, 1);
  EXPECT_DOUBLE_EQ(last, 1.0);
  EXPECT_EQ(t.row(61)[0], Index(61));  // an interior point: itself, then its 8 around
  const std::vector<Index> expected{61, 1, 60, 62, 121, 0, 2, 120, 122};
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), t.row(61)));
}

// Square grid of spacing h: the 6 nearest others of an interior point are 4 at h and 2 at
// h sqrt(2), so s_d = (4 + 2 sqrt 2) h / 6; the tangent-plane version is the same.
TEST(Neighbors, SamplingDistanceOfAGrid) {
  const double h = 0.01;
  Points p;
  for (int x = 0; x < 60; ++x)
    for (int y = 0; y < 60; ++y) p.emplace_back(x * h, y * h, 0.0);
  const NeighborTable t = build_neighbors(p, 25, 2);
  const double expected = (4 + 2 * std::sqrt(2.0)) * h / 6;
  // Interior points only for the mean (edge points see farther neighbours).
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int x = int(i) / 60, y = int(i) % 60;
    if (x < 3 || y < 3 || x > 56 || y > 56) continue;
    double s = 0;
    for (int m = 1; m <= 6; ++m) s += (p[std::size_t(t.row(i)[m])] - p[i]).norm();
    sum += s / 6;
    ++count;
  }
  EXPECT_NEAR(sum / count, expected, 1e-9);
  const double tangent = tangent_sampling_distance(p, t, 2);  // a median: an interior value
  pjtest::report("grid tangent s_d / expected", tangent / expected);
  EXPECT_NEAR(tangent, expected, 1e-6 * expected);
  // The cloud-wide mean includes the border rows, which see farther neighbours.
  const double sd = sampling_distance(t);
  EXPECT_GT(sd, expected);
  EXPECT_LT(sd, 1.05 * expected);
}

TEST(Neighbors, SamplingDistanceWithSmallK) {
  // Points on a line at spacing 1: with k = 3 the two others are at distance 1.
  Points p;
  for (int i = 0; i < 10; ++i) p.emplace_back(i, 0, 0);
  const NeighborTable t = build_neighbors(p, 3, 1);
  // Interior: 1, 1; the ends: 1, 2. Mean = (8 * 1 + 2 * 1.5) / 10.
  EXPECT_NEAR(sampling_distance(t), 1.1, 1e-6);
}

// docs/benchmarks.md section 3 (peak memory): the table keeps one index per entry and
// nothing else per entry (no distances), so that it costs k x 4 bytes and a few bytes per
// row: at most 104 bytes per point at k = 25.
TEST(Neighbors, TableHoldsIndicesOnly) {
  const Points p = random_points(20000, 6);
  const NeighborTable t = build_neighbors(p, 25, 2);
  const double per_point = double(t.bytes()) / double(p.size());
  pjtest::report("neighbour table bytes per point at k = 25", per_point);
  EXPECT_LE(per_point, 104.0);
  EXPECT_EQ(t.index.size(), p.size() * 25u);
  EXPECT_EQ(t.radius.size(), p.size());
}

TEST(Validation, ClearErrors) {
  const Points p = random_points(30, 5);
  EXPECT_THROW(build_neighbors(Points{}, 25), InputError);
  EXPECT_THROW(build_neighbors(p, 2), InputError);
  EXPECT_THROW(build_neighbors(p, 31), InputError);
  EXPECT_NO_THROW(build_neighbors(p, 30));
  Points bad = p;
  bad[17].y() = std::numeric_limits<double>::quiet_NaN();
  bad[21].x() = std::numeric_limits<double>::infinity();
  try {
    validate_points(bad, 25);
    FAIL() << "no error for a NaN coordinate";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point 17 "), std::string::npos) << e.what();
  }
  EXPECT_EQ(drop_non_finite(bad), 2u);
  EXPECT_EQ(bad.size(), 28u);
  EXPECT_NO_THROW(validate_points(bad, 25));
}

TEST(SpatialOrder, IsAPermutationThatKeepsNeighboursClose) {
  const Points p = random_points(50000, 6);
  const std::vector<Index> order = spatial_order(p);
  std::vector<Index> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<Index> identity(p.size());
  std::iota(identity.begin(), identity.end(), 0);
  ASSERT_EQ(sorted, identity);
  // Consecutive points along a Hilbert curve are about one cell apart; in random order
  // they are a typical pair distance (~0.66 x the cube side) apart.
  std::vector<double> step;
  for (std::size_t r = 1; r < order.size(); ++r)
    step.push_back((p[std::size_t(order[r])] - p[std::size_t(order[r - 1])]).norm());
  const double cell = 2.0 / std::cbrt(double(p.size()));
  pjtest::report("Hilbert order: median step / cell", pjtest::median(step) / cell);
  EXPECT_LT(pjtest::median(step), 1.5 * cell);
  EXPECT_EQ(spatial_order(p), order);  // deterministic
}

TEST(SpatialOrder, TheSameOrderOnAnyNumberOfThreads) {
  // 200,000 points: the sort runs in up to 3 slices, merged.
  const Points p = random_points(200000, 9);
  const std::vector<Index> one = spatial_order(p, 1);
  EXPECT_EQ(spatial_order(p, 2), one);
  EXPECT_EQ(spatial_order(p, 3), one);
}

TEST(SpatialOrder, HilbertKeysWalkACubeOneCellAtATime) {
  // The curve starts at the origin and fills each octant before the next, so the first
  // 16^3 keys are the 16^3 cells of the cube at the origin, and consecutive keys are
  // cells that share a face.
  constexpr std::uint32_t side = 16;
  std::vector<std::pair<std::uint64_t, std::array<int, 3>>> cells;
  for (std::uint32_t x = 0; x < side; ++x)
    for (std::uint32_t y = 0; y < side; ++y)
      for (std::uint32_t z = 0; z < side; ++z) {
        std::uint32_t c[3] = {x, y, z};
        cells.push_back({detail::hilbert_key(c), {int(x), int(y), int(z)}});
      }
  std::sort(cells.begin(), cells.end());
  std::size_t face_steps = 0;
  for (std::size_t r = 0; r < cells.size(); ++r) {
    ASSERT_EQ(cells[r].first, r);
    if (r == 0) continue;
    int l1 = 0;
    for (int a = 0; a < 3; ++a) l1 += std::abs(cells[r].second[a] - cells[r - 1].second[a]);
    face_steps += l1 == 1;
  }
  EXPECT_EQ(face_steps, cells.size() - 1);
}

TEST(Neighbors, ProgressAndCancellation) {
  const Points p = random_points(20000, 7);
  double last = 0;
  build_neighbors(p, 25, 2, [&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "knn");
    last = f;
    return true;
  });
  EXPECT_DOUBLE_EQ(last, 1.0);
  EXPECT_THROW(build_neighbors(p, 25, 2, [](std::string_view, double) { return false; }),
               Cancelled);
}

}  // namespace
