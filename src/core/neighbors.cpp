// k nearest neighbours with nanoflann (SPEC 0). Written against nanoflann 1.4.3 using only
// knnSearch and the adaptor concept, so that newer versions compile too (NOTES.md).
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include "core/parallel.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>

namespace pointjet {

namespace {

// nanoflann's dataset adaptor over a vector of points.
struct PointsAdaptor {
  const Points& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][int(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, PointsAdaptor, double, std::uint32_t>, PointsAdaptor, 3,
    std::uint32_t>;

constexpr std::size_t kLeafSize = 16;
// Queries ask for one more than k: enough to see whether the last slot ties (the loop
// below then asks again for twice as many). A margin of 4 cost 8% more k-NN time for
// the same table.
constexpr int kTieMargin = 1;

struct Candidate {
  double d2;
  Index index;  // original (caller's) index
  bool operator<(const Candidate& o) const { return d2 != o.d2 ? d2 < o.d2 : index < o.index; }
};

}  // namespace

NeighborTable build_neighbors(const Points& points, int k, int threads,
                              const ProgressCallback& progress, bool spatially_ordered) {
  validate_points(points, k);
  const std::size_t n = points.size();
  if (n > std::size_t(INT32_MAX)) throw InputError("more than 2^31 - 1 points");

  NeighborTable table;
  table.n = n;
  table.k = k;
  table.index.resize(n * std::size_t(k));
  table.radius.resize(n);
  const std::size_t need = std::size_t(k) - 1;  // others besides the point itself
  // SPEC 0 per row: the mean distance to the 6 nearest others (all k - 1 when k < 7),
  // summed over rows in index order below (a scalar, not n x k distances, is kept).
  const int spacing_others = std::min(6, k - 1);
  std::vector<double> row_spacing(n);

  {
    // The tree and the queries run on a Hilbert-sorted copy: queries that follow each
    // other then touch the same leaves (NOTES.md). Results go back to the caller's
    // indices. The copy and the tree are freed when this block ends.
    std::vector<Index> order(n);
    Points copy;
    if (spatially_ordered) {
      std::iota(order.begin(), order.end(), Index(0));
    } else {
      order = spatial_order(points);
      copy.resize(n);
      for (std::size_t r = 0; r < n; ++r) copy[r] = points[std::size_t(order[r])];
    }
    const Points& sorted = spatially_ordered ? points : copy;
    const PointsAdaptor adaptor{sorted};
    const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));

    detail::parallel_for(
        n, threads,
        [&](std::size_t begin, std::size_t end) {
          std::vector<std::uint32_t> found;
          std::vector<double> found_d2;
          std::vector<Candidate> others;
          for (std::size_t r = begin; r < end; ++r) {
            const Index self = order[r];
            std::size_t want = std::min(n, std::size_t(k) + kTieMargin);
            for (;;) {
              found.resize(want);
              found_d2.resize(want);
              const std::size_t got =
                  tree.knnSearch(sorted[r].data(), want, found.data(), found_d2.data());
              others.clear();
              double farthest = 0;
              for (std::size_t j = 0; j < got; ++j) {
                farthest = std::max(farthest, found_d2[j]);
                const Index idx = order[found[j]];
                if (idx != self) others.push_back({found_d2[j], idx});
              }
              std::sort(others.begin(), others.end());
              // Done when every point as close as the last kept one was returned: either
              // all points were asked for, or the last kept one is strictly closer than
              // the farthest returned. Otherwise a tie may continue outside: ask for more.
              if (want == n || (others.size() >= need && others[need - 1].d2 < farthest)) break;
              want = std::min(n, 2 * want);
            }
            Index* row = table.index.data() + std::size_t(self) * std::size_t(k);
            row[0] = self;  // SPEC 0: the point itself first, even among exact duplicates
            for (std::size_t j = 0; j < need; ++j) row[j + 1] = others[j].index;
            // Distances as float, as the table used to store them (results unchanged).
            table.radius[std::size_t(self)] = float(std::sqrt(others[need - 1].d2));
            double s = 0;
            for (int j = 0; j < spacing_others; ++j)
              s += double(float(std::sqrt(others[std::size_t(j)].d2)));
            row_spacing[std::size_t(self)] = s / spacing_others;
          }
        },
        progress, "knn");
  }
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) total += row_spacing[i];
  table.spacing = total / double(n);
  return table;
}

double sampling_distance(const NeighborTable& table) {
  if (table.n == 0 || table.k < 2) throw InputError("sampling_distance: empty neighbour table");
  return table.spacing;
}

}  // namespace pointjet
