// Internal: neighbourhoods that stay on one sheet of the surface (docs/method.md §1).
#pragma once
#include <pointjet/neighbors.hpp>
#include <pointjet/progress.hpp>
#include <pointjet/types.hpp>

#include <cstddef>
#include <utility>
#include <vector>

namespace pointjet::detail {

// Candidates per neighbourhood that the sheet selection chooses from: kSheetCandidateFactor x k.
constexpr int kSheetCandidateFactor = 2;

struct SheetNeighbors {
  NeighborTable table;
  std::size_t separated = 0;  // rows where a second sheet was left out
};

// build_neighbors whose rows are the k nearest points on each point's own sheet, chosen
// by a SheetSelector among its kSheetCandidateFactor x k nearest. Same row layout and
// determinism as build_neighbors; min_separation <= 0 gives build_neighbors' table.
SheetNeighbors build_sheet_neighbors(const Points& points, int k, double min_separation,
                                     int threads = 0, const ProgressCallback& progress = {},
                                     bool spatially_ordered = false);

// Chooses, for one point, the k of its K candidates (the point itself first, then by
// distance) that lie on the point's own sheet, and writes their positions in the
// candidate list to `out`, in candidate order (so out[0] = 0, the point itself). Returns
// true when a second sheet was found and left out.
//
// Two sheets closer than the neighbourhood (a thin wall, the far face of a crease) show
// as two groups of candidates along the normal of the local plane: the offsets from the
// plane split into two groups whose means lie at least `min_separation` pooled standard
// deviations apart (the best split of the sorted offsets, as in Otsu's method), and both
// groups reach as far out along the plane as each other. The local plane is that of the
// nearest half of the candidates, else (no split there) that of all of them, with a
// stricter separation. A single curved sheet splits its
// offsets too, but its high group is the outer ring of the neighbourhood: that split is
// not taken. Without a second sheet, `out` is the k nearest candidates.
// The comparators (a < b: the smaller value to a) of Batcher's odd-even merge sort for n
// values, in order: the network of the next power of two without the comparators that
// touch a position from n on (a +inf there never moves).
std::vector<std::pair<int, int>> sorting_network(int n);
// Runs `network` on two interleaved columns at once (the two SSE2 lanes): c[2 m] and
// c[2 m + 1] are row m of the even and the odd column. min(x, y) and max(y, x), so that
// two zeros of opposite signs keep both.
void sort_column_pairs(double* c, const std::vector<std::pair<int, int>>& network);

class SheetSelector {
 public:
  SheetSelector(int candidates, int k, double min_separation);
  bool select(const Points& points, const Index* candidates, int* out);

 private:
  // Splits the candidates' offsets from the PCA plane of the nearest `support` of them;
  // true, with the own group in own_, where they show a second sheet at `min_separation`.
  bool split_offsets(int support, double min_separation);

  // Sorts z_ into sorted_ (the same values in the same order as any sort), with the
  // prefix sums of the values and of their squares.
  void sort_offsets();
  // False where no split of the sorted offsets reaches min_separation (a cheap
  // conservative test ahead of the exact one).
  bool any_split_may_reach(double min_separation) const;

  int K_, k_, plane_support_, min_group_;
  double min_separation_;
  std::vector<Vec3> u_;
  std::vector<double> z_, sorted_, prefix_, prefix2_;
  // The offsets as two interleaved columns (z_[2i] and z_[2i + 1] side by side), each
  // ended by +inf, and the comparators (a, b) of the sorting network for one column.
  std::vector<double> columns_;
  std::vector<std::pair<int, int>> network_;
  std::vector<char> own_;
  std::vector<double> ones_;        // unit weights of the plane's PCA
  std::vector<double> separation_;  // per split of the sorted offsets
  std::vector<double> reciprocal_;  // 1 / m for m = 1..K
};

}  // namespace pointjet::detail
