// k nearest neighbours on the CPU (nanoflann) and the sampling distance s_d (§1, §2).
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/params.hpp>
#include <pointjet/types.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pointjet {

// N x k table of neighbour indices, row-major. Row i is N_k(i): the point itself first,
// then the others sorted by (distance, index), so that ties are reproducible. Per entry
// only the index is kept (4 bytes; no distances: callers that need one recompute it from
// the positions); per row the radius r_i, and the table's §1 sampling distance.
//
// Per-point scale (§3, "Scale"): a row may hold more entries than N_k(i). Then `base_k`
// is k of N_k(i), the neighbourhood of every stage but the jet fit (the noise samples and
// the filters read the first base() entries of each row), `radius` is measured to entry
// base() - 1, and `jet_wide` (when not empty) holds, per row, the share t in [0, 1] of the
// entries beyond N_k(i) in that row's jet fit (0: N_k(i) alone, 1: the whole row).
struct NeighborTable {
  std::size_t n = 0;
  int k = 0;                    // entries per row
  std::vector<Index> index;     // n * k
  std::vector<float> radius;    // n: r_i, the distance from point i to entry base() - 1
  double spacing = 0;           // §1 sampling distance of the rows (sampling_distance)
  int base_k = 0;               // k of N_k(i); 0: all k entries
  std::vector<float> jet_wide;  // n or empty (all 0): the jets' share of the wider rows

  const Index* row(std::size_t i) const { return index.data() + i * std::size_t(k); }
  int base() const { return base_k > 0 ? base_k : k; }
  float jet_share(std::size_t i) const { return jet_wide.empty() ? 0.0f : jet_wide[i]; }
  // Bytes held (the regression test of docs/benchmarks.md section 3 bounds it per point).
  std::size_t bytes() const {
    return index.capacity() * sizeof(Index) + radius.capacity() * sizeof(float) +
           jet_wide.capacity() * sizeof(float);
  }
};

// Per-point scale: makes the first `base_k` entries of each row N_k(i) (radius measured
// to entry base_k - 1 on `points`, the table's points) and clears jet_wide. 3 <= base_k <= k,
// else InputError.
void set_base_neighborhood(NeighborTable& table, const Points& points, int base_k);

// Throws InputError for an empty cloud, k < 3, fewer points than k, or a non-finite
// coordinate (the message names the first bad index).
void validate_points(const Points& points, int k);
void validate_points(const PointsView& points, int k);

// Removes points with a NaN or Inf coordinate; returns how many were dropped.
std::size_t drop_non_finite(Points& points);

// Builds the table with a KD-tree; queries run on `threads` threads (0 = all cores).
// Complexity O(N k log N). Deterministic for any thread count. The tree and the queries
// run in Hilbert order (spatial_order below), on a sorted copy; `spatially_ordered` says
// the points already are in such an order (the pipeline sorts once), which skips the sort
// and the copy. The table is the same either way.
NeighborTable build_neighbors(const Points& points, int k, int threads = 0,
                              const ProgressCallback& progress = {},
                              bool spatially_ordered = false);

// §1: mean over points of the mean distance to the 6 nearest other points
// (all k-1 others when k < 7). build_neighbors measures it (table.spacing) while the
// distances are at hand; this returns it, and throws InputError for an empty table.
double sampling_distance(const NeighborTable& table);

// §2: the same in each point's tangent plane (the PCA plane of its k neighbours; the 6
// of them nearest in that plane), median over points; noise barely inflates it. Measured
// on a sphere (k = 25) against the clean cloud's value: +0.3% / +0.5% / +3.3% at noise
// 0.2 / 0.5 / 1.0 s_d, where the 3D definition grows 4% / 19% / 44%. 0 when every
// neighbourhood is a single position.
double tangent_sampling_distance(const Points& points, const NeighborTable& table, int threads = 0);

// A permutation that sorts points along a Hilbert curve: order[r] = original index of
// the point at rank r. Sorting first makes k-NN and the gather kernels cache-friendly.
// O(N log N) on `threads` threads (0 = all cores); the same order for any count.
std::vector<Index> spatial_order(const Points& points, int threads = 0);
std::vector<Index> spatial_order(const PointsView& points, int threads = 0);

}  // namespace pointjet
