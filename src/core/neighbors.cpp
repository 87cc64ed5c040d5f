// k nearest neighbours with nanoflann (docs/method.md §1). Written against nanoflann 1.4.3
// using only knnSearch and the adaptor concept, so that newer versions compile too (NOTES.md).
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include "core/parallel.hpp"
#include "core/sheet_neighbors.hpp"
#include "core/spatial_order.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <string_view>
#include <utility>

namespace pointjet {

namespace {

// The tree searches in float (half the memory traffic of double: 35% less search time);
// each candidate's squared distance is then computed again in double from the caller's
// points, and the rows are made from those, so the table is the one a search in double
// gives. The float copy is centred and scaled by a power of two into [-1, 1]^3, so that
// every coordinate is within kFloatUlp of the double one (absolute, in that frame).
struct FloatCloud {
  std::vector<float> xyz;  // 3 per point
  Vec3 origin = Vec3::Zero();
  int exponent = 0;  // float coordinates are (p - origin) / 2^exponent
  double error = 0;  // bound on |float - exact| per coordinate, in the float frame

  explicit FloatCloud(const Points& points) : xyz(3 * points.size()) {
    Vec3 lo = points[0], hi = points[0];
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    origin = 0.5 * lo + 0.5 * hi;
    const double half = (0.5 * hi - 0.5 * lo).maxCoeff();
    // The centring's own rounding: half an ulp of the largest coordinate, scaled like it.
    const double extent = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
    exponent = half > 0 ? std::ilogb(half) + 1 : 0;  // |coordinate| < 1 in the float frame
    for (std::size_t i = 0; i < points.size(); ++i)
      for (int d = 0; d < 3; ++d)
        xyz[3 * i + std::size_t(d)] = float(std::ldexp(points[i][d] - origin[d], -exponent));
    error = std::ldexp(1.0, -24) + std::ldexp(extent, -52 - exponent);
  }
  const float* point(std::size_t i) const { return xyz.data() + 3 * i; }
  // A squared distance (in the caller's frame) below which every point lies that a search
  // returned no farther than float squared distance `far` left out: a point outside has
  // a float distance of at least sqrt(far) (less the tree's pruning slack, relative
  // kPruneSlack), and its exact distance differs from that by at most the coordinates'
  // error (2 sqrt(3) error: both ends) plus the float distance's own rounding.
  double certain_d2(float far) const {
    constexpr double kRelative = 0x1p-16;  // rounding of the distance and of the pruning
    const double r = std::sqrt(double(far)) * (1 - kRelative) - 4 * error;
    return r > 0 ? std::ldexp(r * r, 2 * exponent) * (1 - 1e-12) : 0.0;
  }
};

struct FloatAdaptor {
  const FloatCloud& cloud;
  std::size_t kdtree_get_point_count() const { return cloud.xyz.size() / 3; }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return cloud.xyz[3 * i + dim]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, FloatAdaptor, float, std::uint32_t>, FloatAdaptor, 3,
    std::uint32_t>;

// The squared distance as nanoflann's L2_Simple_Adaptor computes it in double (the same
// operations in the same order), from query q to point p.
double squared_distance(const Vec3& q, const Vec3& p) {
  double s = 0;
  for (int d = 0; d < 3; ++d) {
    const double diff = q[d] - p[d];
    s += diff * diff;
  }
  return s;
}

constexpr std::size_t kLeafSize = 16;
// Queries ask for one more than k: enough to see whether the last slot ties (the loop
// below then asks again for twice as many). A margin of 4 cost 8% more k-NN time for
// the same table.
constexpr int kTieMargin = 1;

// nanoflann's k-NN result set (sorted by distance, insertion as in its KNNResultSet) with
// a bound: only points nearer than `bound` are taken, which prunes the search from the
// start instead of once `capacity` points are found.
struct BoundedKnn {
  using DistanceType = float;
  using IndexType = std::uint32_t;
  std::uint32_t* index;
  float* d2;
  std::size_t capacity;
  float bound;
  std::size_t count = 0;
  std::size_t size() const { return count; }
  bool full() const { return count == capacity; }
  float worstDist() const { return full() ? std::min(bound, d2[capacity - 1]) : bound; }
  bool addPoint(float dist, std::uint32_t i) {
    std::size_t j = count;
    for (; j > 0 && d2[j - 1] > dist; --j)
      if (j < capacity) {
        d2[j] = d2[j - 1];
        index[j] = index[j - 1];
      }
    if (j < capacity) {
      d2[j] = dist;
      index[j] = i;
    }
    if (count < capacity) ++count;
    return true;
  }
};

// A squared distance within which the `want` nearest of q lie, from the previous query's
// farthest (of its want nearest): they lie within sqrt(previous_far) + |q - previous| of
// q. Consecutive queries are neighbours in the Hilbert order, which makes it a tight
// bound (10% less search time at 2k = 50 candidates). It only prunes: a bound that
// rounding made too small leaves the set short, and the search runs again without it.
float query_bound(const float* q, const float* previous, float previous_far) {
  const double step = Eigen::Vector3d(double(q[0]) - previous[0], double(q[1]) - previous[1],
                                      double(q[2]) - previous[2])
                          .norm();
  const double r = std::sqrt(double(previous_far)) + step;
  return float(r * r * (1 + 1e-6));
}

struct Candidate {
  double d2;
  Index index;  // original (caller's) index
  bool operator<(const Candidate& o) const { return d2 != o.d2 ? d2 < o.d2 : index < o.index; }
};

// Insertion sort: linear on the tree's results, which are sorted by distance and out of
// (distance, index) order only among equal distances (std::sort took 7% of the k-NN).
void sort_nearly_sorted(std::vector<Candidate>& c) {
  for (std::size_t i = 1; i < c.size(); ++i) {
    const Candidate x = c[i];
    std::size_t j = i;
    for (; j > 0 && x < c[j - 1]; --j) c[j] = c[j - 1];
    c[j] = x;
  }
}

// Squared distances of coordinates beyond about 1e154 overflow, and below 1e-154 they
// underflow. Past 2^±200 the queries run on a copy scaled by a power of two: exact, so
// the table is the one the unscaled points would give with exact arithmetic.
int range_exponent(const Points& points) {
  double m = 0;
  for (const Vec3& p : points) m = std::max(m, p.cwiseAbs().maxCoeff());
  if (!(m > 0)) return 0;
  const int e = std::ilogb(m);
  return e > 200 || e < -200 ? e : 0;
}

// Points with exactly equal coordinates, grouped: the tree holds each position once, so
// that a query never sees more than k copies of one (with every copy in the tree, k-NN
// among m duplicates costs O(m^2): each query ties with all of them).
struct DuplicateGroups {
  Points unique;                   // one position per group
  std::vector<std::size_t> first;  // group u's members: member[first[u] .. first[u + 1])
  std::vector<Index> member;       // original indices, ascending within a group
};

// Empty when no two points coincide. `sorted[r]` is the point of original index order[r],
// in Hilbert order: equal points have equal keys, so only runs of equal keys are compared.
DuplicateGroups find_duplicates(const Points& sorted, const std::vector<Index>& order) {
  DuplicateGroups g;
  const std::size_t n = sorted.size();
  const std::vector<std::uint64_t> key = detail::hilbert_keys(sorted);
  auto coordinates_less = [&](std::size_t a, std::size_t b) {
    const Vec3 &p = sorted[a], &q = sorted[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return order[a] < order[b];
  };
  bool any = false;
  std::vector<std::size_t> run;
  for (std::size_t a = 0; a < n && !any;) {
    std::size_t b = a + 1;
    while (b < n && key[b] == key[a]) ++b;
    if (b - a > 1) {
      run.resize(b - a);
      std::iota(run.begin(), run.end(), a);
      std::sort(run.begin(), run.end(), coordinates_less);
      for (std::size_t j = 1; j < run.size() && !any; ++j)
        any = sorted[run[j]] == sorted[run[j - 1]];
    }
    a = b;
  }
  if (!any) return g;
  g.member.reserve(n);
  g.first.push_back(0);
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a + 1;
    while (b < n && key[b] == key[a]) ++b;
    run.resize(b - a);
    std::iota(run.begin(), run.end(), a);
    if (run.size() > 1) std::sort(run.begin(), run.end(), coordinates_less);
    for (std::size_t j = 0; j < run.size(); ++j) {
      if (j > 0 && sorted[run[j]] != sorted[run[j - 1]]) g.first.push_back(g.member.size());
      if (j == 0 || sorted[run[j]] != sorted[run[j - 1]]) g.unique.push_back(sorted[run[j]]);
      g.member.push_back(order[run[j]]);
    }
    g.first.push_back(g.member.size());
    a = b;
  }
  return g;
}

// radius r_i in world units: `unit` undoes the power-of-two range scaling.
float world_radius(double d2, double unit) {
  const double r = std::sqrt(d2) * unit;
  if (!(r <= double(std::numeric_limits<float>::max())))
    throw InputError(
        "the points are too far apart for the neighbourhood radii (beyond 3e38): scale the "
        "cloud down");
  return float(r);
}

}  // namespace

namespace {

// The k-NN behind build_neighbors and build_sheet_neighbors: each query asks for the
// `candidates` nearest (candidates >= k); without a sheet separation (min_separation <= 0)
// the row is their first k.
NeighborTable build_table(const Points& points, int k, int candidates, double min_separation,
                          int threads, const ProgressCallback& progress, bool spatially_ordered,
                          std::size_t* separated) {
  validate_points(points, k);
  const std::size_t n = points.size();
  if (n > std::size_t(INT32_MAX)) throw InputError("more than 2^31 - 1 points");

  NeighborTable table;
  table.n = n;
  table.k = k;
  table.index.resize(n * std::size_t(k));
  table.radius.resize(n);
  const bool select = min_separation > 0 && candidates > k;
  if (!select) candidates = k;
  candidates = int(std::min<std::size_t>(std::size_t(candidates), n));
  // Others besides the point itself that a query must deliver (all candidates).
  const std::size_t need = std::size_t(candidates) - 1;
  std::atomic<std::size_t> separated_rows{0};
  // Per row (docs/method.md §1): the mean distance to the 6 nearest others (all k - 1 when k
  // < 7), summed over rows in index order below (a scalar, not n x k distances, is kept).
  const int spacing_others = std::min(6, k - 1);
  std::vector<double> row_spacing(n);
  const int exponent = range_exponent(points);
  const double unit = std::ldexp(1.0, exponent);

  // Writes the row of `self` from candidates sorted by (d2, index) that hold at least
  // `need` others (self among them or not). With a selector, the row is the k of the
  // candidates that it picks (the point itself first, as always).
  struct RowScratch {
    std::vector<Index> index;
    std::vector<double> d2;
    std::vector<int> chosen;
  };
  auto write_row = [&](Index self, const std::vector<Candidate>& sorted_candidates,
                       detail::SheetSelector* selector, RowScratch& scratch) {
    scratch.index.assign(1, self);
    scratch.d2.assign(1, 0.0);
    double s = 0;
    for (const Candidate& c : sorted_candidates) {
      if (scratch.index.size() == need + 1) break;
      if (c.index == self) continue;
      scratch.index.push_back(c.index);
      scratch.d2.push_back(c.d2);
      // Distances as float, as the table stores them (in the scaled frame: exact).
      if (int(scratch.index.size()) - 1 <= spacing_others)
        s += double(float(std::sqrt(c.d2))) * unit;
    }
    if (scratch.index.size() != need + 1)
      throw InputError("the points are too far apart for a neighbour search");
    Index* row = table.index.data() + std::size_t(self) * std::size_t(k);
    double last_d2 = 0;
    if (selector) {
      scratch.chosen.resize(std::size_t(k));
      if (selector->select(points, scratch.index.data(), scratch.chosen.data())) ++separated_rows;
      for (int m = 0; m < k; ++m) {
        const std::size_t c = std::size_t(scratch.chosen[std::size_t(m)]);
        row[m] = scratch.index[c];
        last_d2 = std::max(last_d2, scratch.d2[c]);
      }
    } else {
      for (int m = 0; m < k; ++m) row[m] = scratch.index[std::size_t(m)];
      last_d2 = scratch.d2[std::size_t(k) - 1];
    }
    table.radius[std::size_t(self)] = world_radius(last_d2, unit);
    row_spacing[std::size_t(self)] = s / spacing_others;
  };
  auto make_selector = [&]() -> std::unique_ptr<detail::SheetSelector> {
    if (!select) return nullptr;
    return std::make_unique<detail::SheetSelector>(candidates, k, min_separation);
  };

  {
    // The tree and the queries run on a Hilbert-sorted copy: queries that follow each
    // other then touch the same leaves (NOTES.md). Results go back to the caller's
    // indices. The copy and the tree are freed when this block ends.
    std::vector<Index> order(n);
    Points copy;
    if (spatially_ordered) {
      std::iota(order.begin(), order.end(), Index(0));
      if (exponent != 0) copy = points;
    } else {
      order = spatial_order(points);
      copy.resize(n);
      for (std::size_t r = 0; r < n; ++r) copy[r] = points[std::size_t(order[r])];
    }
    if (exponent != 0)
      for (Vec3& p : copy)
        p = Vec3(std::ldexp(p.x(), -exponent), std::ldexp(p.y(), -exponent),
                 std::ldexp(p.z(), -exponent));
    const Points& sorted = spatially_ordered && exponent == 0 ? points : copy;

    // Points with equal coordinates take the grouped search below. Finding the groups
    // costs a sort by Hilbert key; it runs only once a query has met another point at
    // distance 0 or a tie at its last place (then the rows so far are dropped; without
    // copies, as on a grid or where a distance underflowed, the search runs again).
    std::atomic<bool> coincident{false};
    // Once the watched search stops, its remaining chunks report nothing (no jump to 1.0
    // before the search that follows reports from the start).
    const ProgressCallback watched_progress = [&](std::string_view stage, double fraction) {
      return coincident.load() || progress(stage, fraction);
    };
    std::unique_ptr<FloatCloud> cloud;
    auto search = [&](bool watch) {
      if (!cloud) cloud = std::make_unique<FloatCloud>(sorted);
      const FloatAdaptor adaptor{*cloud};
      const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
      detail::parallel_for(
          n, threads,
          [&](std::size_t begin, std::size_t end) {
            std::vector<std::uint32_t> found;
            std::vector<float> found_d2;
            std::vector<Candidate> others;
            const auto selector = make_selector();
            RowScratch scratch;
            const std::size_t first_want = std::min(n, std::size_t(candidates) + kTieMargin);
            float previous_far = 0;
            for (std::size_t r = begin; r < end; ++r) {
              if (watch && coincident.load(std::memory_order_relaxed)) return;
              const Index self = order[r];
              const float* q = cloud->point(r);
              bool met = false;
              std::size_t want = first_want;
              for (;;) {
                found.resize(want);
                found_d2.resize(want);
                std::size_t got = 0;
                if (want == first_want && r > begin) {
                  BoundedKnn set{found.data(), found_d2.data(), want,
                                 query_bound(q, cloud->point(r - 1), previous_far)};
                  tree.radiusSearchCustomCallback(q, set);
                  got = set.count;
                }
                if (got < want) got = tree.knnSearch(q, want, found.data(), found_d2.data());
                if (want == first_want) previous_far = found_d2[got - 1];
                others.clear();
                float farthest = 0;
                for (std::size_t j = 0; j < got; ++j) {
                  farthest = std::max(farthest, found_d2[j]);
                  const Index idx = order[found[j]];
                  if (idx == self) continue;
                  const double d2 = squared_distance(sorted[r], sorted[found[j]]);
                  others.push_back({d2, idx});
                  met = met || d2 == 0;
                }
                if (watch && met) break;
                // The float search returns them by distance already: only ties and
                // distances within float rounding are out of order.
                sort_nearly_sorted(others);
                // Done when every point as close as the last kept one was returned: either
                // all points were asked for, or the last kept one is strictly closer than
                // any point the search left out can be. Otherwise a tie (or a distance
                // within float rounding) may continue outside: ask for more.
                if (want == n ||
                    (others.size() >= need && others[need - 1].d2 < cloud->certain_d2(farthest)))
                  break;
                // A tie at the last place may be a group of copies (the asks for more would
                // then cost O(copies^2)): check for them first.
                met = met || watch;
                if (met) break;
                want = std::min(n, 2 * want);
              }
              if (watch && met) {
                coincident = true;
                return;
              }
              write_row(self, others, selector.get(), scratch);
            }
          },
          watch && progress ? watched_progress : progress, "knn");
    };
    search(true);
    DuplicateGroups groups;
    if (coincident) {
      separated_rows = 0;
      groups = find_duplicates(sorted, order);
      if (groups.unique.empty()) search(false);
    }
    if (!groups.unique.empty()) {
      copy = Points{};  // the tree holds the unique positions only
      cloud.reset();
      const std::size_t nu = groups.unique.size();
      const FloatCloud unique_cloud(groups.unique);
      const FloatAdaptor adaptor{unique_cloud};
      const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
      // need + 1 candidates serve every member of a group: each member's own entry is the
      // only one its row skips. A group contributes its need + 1 lowest indices at most.
      const std::size_t keep = need + 1;
      detail::parallel_for(
          nu, threads,
          [&](std::size_t begin, std::size_t end) {
            std::vector<std::uint32_t> found;
            std::vector<float> found_d2;
            std::vector<Candidate> found_candidates;
            const auto selector = make_selector();
            RowScratch scratch;
            for (std::size_t u = begin; u < end; ++u) {
              std::size_t want = std::min(nu, std::size_t(candidates) + kTieMargin);
              for (;;) {
                found.resize(want);
                found_d2.resize(want);
                const std::size_t got =
                    tree.knnSearch(unique_cloud.point(u), want, found.data(), found_d2.data());
                found_candidates.clear();
                float farthest = 0;
                for (std::size_t j = 0; j < got; ++j) {
                  farthest = std::max(farthest, found_d2[j]);
                  const std::size_t v = found[j];
                  const double d2 = squared_distance(groups.unique[u], groups.unique[v]);
                  const std::size_t m = std::min(keep, groups.first[v + 1] - groups.first[v]);
                  for (std::size_t t = 0; t < m; ++t)
                    found_candidates.push_back({d2, groups.member[groups.first[v] + t]});
                }
                std::sort(found_candidates.begin(), found_candidates.end());
                if (want == nu ||
                    (found_candidates.size() >= keep &&
                     found_candidates[keep - 1].d2 < unique_cloud.certain_d2(farthest)))
                  break;
                want = std::min(nu, 2 * want);
              }
              for (std::size_t t = groups.first[u]; t < groups.first[u + 1]; ++t)
                write_row(groups.member[t], found_candidates, selector.get(), scratch);
            }
          },
          progress, "knn");
    }
  }
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) total += row_spacing[i];
  table.spacing = total / double(n);
  if (separated) *separated = separated_rows.load();
  return table;
}

}  // namespace

NeighborTable build_neighbors(const Points& points, int k, int threads,
                              const ProgressCallback& progress, bool spatially_ordered) {
  return build_table(points, k, k, 0.0, threads, progress, spatially_ordered, nullptr);
}

namespace detail {

SheetNeighbors build_sheet_neighbors(const Points& points, int k, double min_separation,
                                     int threads, const ProgressCallback& progress,
                                     bool spatially_ordered) {
  SheetNeighbors out;
  out.table = build_table(points, k, kSheetCandidateFactor * k, min_separation, threads, progress,
                          spatially_ordered, &out.separated);
  return out;
}

}  // namespace detail

double sampling_distance(const NeighborTable& table) {
  if (table.n == 0 || table.k < 2)
    throw InputError("no sampling distance: the neighbour table is empty");
  return table.spacing;
}

}  // namespace pointjet
