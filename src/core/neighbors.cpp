// k nearest neighbours (docs/method.md §1): a KD-tree in float proposes the candidates,
// their distances are computed again in double, and the rows are made from those.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include "core/float_kdtree.hpp"
#include "core/parallel.hpp"
#include "core/sheet_neighbors.hpp"
#include "core/spatial_order.hpp"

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

// The squared distance in double from query q to point p: the table's distances (the
// tree's float ones only choose the candidates).
double squared_distance(const Vec3& q, const Vec3& p) {
  double s = 0;
  for (int d = 0; d < 3; ++d) {
    const double diff = q[d] - p[d];
    s += diff * diff;
  }
  return s;
}

// Queries ask for one more than k: enough to see whether the last slot ties (the loop
// below then asks again for twice as many). A margin of 4 cost 8% more k-NN time for
// the same table.
constexpr int kTieMargin = 1;

// A squared distance within which the `want` nearest of q likely lie, from the previous
// query's farthest (of its want nearest): sqrt(previous_far) + |q - previous| would be
// certain (triangle inequality), but consecutive queries are neighbours in the Hilbert
// order and the neighbourhoods overlap, so a fraction of the step is enough nearly
// always. It only prunes: a bound that leaves the set short (1.7% of the queries of
// 1M armadillo at 2k = 50 candidates, 0.8% with the whole step) runs the search again
// without it. 0.4 of the step: 9% less sheet-table time than the whole step (0.3 and
// 0.5 within the noise of 0.4, 0.15 slower).
constexpr double kBoundStep = 0.4;
float query_bound(const float* q, const float* previous, float previous_far) {
  const double step = Eigen::Vector3d(double(q[0]) - previous[0], double(q[1]) - previous[1],
                                      double(q[2]) - previous[2])
                          .norm();
  const double r = std::sqrt(double(previous_far)) + kBoundStep * step;
  return float(r * r * (1 + 1e-6));
}

struct Candidate {
  double d2;
  Index index;  // original (caller's) index
  bool operator<(const Candidate& o) const { return d2 != o.d2 ? d2 < o.d2 : index < o.index; }
};

// Insertion sort: linear on the tree's results, which are sorted by float distance and
// out of (double distance, index) order only among distances equal within float
// rounding (std::sort took 7% of the k-NN).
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
      order = spatial_order(points, threads);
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
    std::unique_ptr<detail::FloatKdTree> tree;
    auto search = [&](bool watch) {
      if (!tree) {
        tree = std::make_unique<detail::FloatKdTree>(sorted, threads);
        tree->prepare(std::min(n, std::size_t(candidates) + kTieMargin));
      }
      detail::parallel_for(
          n, threads,
          [&](std::size_t begin, std::size_t end) {
            detail::FloatKdTree::Scratch found_scratch;
            const std::vector<std::uint64_t>& found = found_scratch.keys;
            std::vector<Candidate> others;
            const auto selector = make_selector();
            RowScratch scratch;
            const std::size_t first_want = std::min(n, std::size_t(candidates) + kTieMargin);
            float previous_far = 0, q[3] = {0, 0, 0}, previous[3] = {0, 0, 0};
            for (std::size_t r = begin; r < end; ++r) {
              if (watch && coincident.load(std::memory_order_relaxed)) return;
              const Index self = order[r];
              std::copy(q, q + 3, previous);
              tree->to_float(sorted[r], q);
              bool met = false;
              std::size_t want = first_want;
              for (;;) {
                std::size_t got = 0;
                if (want == first_want && r > begin)
                  got =
                      tree->search(q, want, query_bound(q, previous, previous_far), found_scratch);
                if (got < want)
                  got =
                      tree->search(q, want, std::numeric_limits<float>::infinity(), found_scratch);
                const float farthest = detail::FloatKdTree::key_distance(found[got - 1]);
                if (want == first_want) previous_far = farthest;
                // Written field by field: a Candidate built on the stack and copied whole
                // stalled on store forwarding (5% of the k-NN).
                others.resize(got);
                std::size_t count = 0;
                for (std::size_t j = 0; j < got; ++j) {
                  const std::uint32_t rank = detail::FloatKdTree::key_index(found[j]);
                  const Index idx = order[rank];
                  if (idx == self) continue;
                  const double d2 = squared_distance(sorted[r], sorted[rank]);
                  others[count].d2 = d2;
                  others[count].index = idx;
                  ++count;
                  met = met || d2 == 0;
                }
                others.resize(count);
                if (watch && met) break;
                // The float search returns them by distance already: only ties and
                // distances within float rounding are out of order.
                sort_nearly_sorted(others);
                // Done when every point as close as the last kept one was returned: either
                // all points were asked for, or the last kept one is strictly closer than
                // any point the search left out can be. Otherwise a tie (or a distance
                // within float rounding) may continue outside: ask for more.
                if (want == n ||
                    (others.size() >= need && others[need - 1].d2 < tree->certain_d2(farthest)))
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
      tree.reset();
      const std::size_t nu = groups.unique.size();
      const detail::FloatKdTree unique_tree(groups.unique, threads);
      // need + 1 candidates serve every member of a group: each member's own entry is the
      // only one its row skips. A group contributes its need + 1 lowest indices at most.
      const std::size_t keep = need + 1;
      detail::parallel_for(
          nu, threads,
          [&](std::size_t begin, std::size_t end) {
            detail::FloatKdTree::Scratch found_scratch;
            const std::vector<std::uint64_t>& found = found_scratch.keys;
            std::vector<Candidate> found_candidates;
            const auto selector = make_selector();
            RowScratch scratch;
            for (std::size_t u = begin; u < end; ++u) {
              std::size_t want = std::min(nu, std::size_t(candidates) + kTieMargin);
              for (;;) {
                float q[3];
                unique_tree.to_float(groups.unique[u], q);
                const std::size_t got = unique_tree.search(
                    q, want, std::numeric_limits<float>::infinity(), found_scratch);
                const float farthest = detail::FloatKdTree::key_distance(found[got - 1]);
                found_candidates.clear();
                for (std::size_t j = 0; j < got; ++j) {
                  const std::size_t v = detail::FloatKdTree::key_index(found[j]);
                  const double d2 = squared_distance(groups.unique[u], groups.unique[v]);
                  const std::size_t m = std::min(keep, groups.first[v + 1] - groups.first[v]);
                  for (std::size_t t = 0; t < m; ++t)
                    found_candidates.push_back({d2, groups.member[groups.first[v] + t]});
                }
                std::sort(found_candidates.begin(), found_candidates.end());
                if (want == nu ||
                    (found_candidates.size() >= keep &&
                     found_candidates[keep - 1].d2 < unique_tree.certain_d2(farthest)))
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
