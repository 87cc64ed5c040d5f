// Internal: the KD-tree behind the k-NN table (docs/method.md §1), in float. It only
// proposes candidates: build_table recomputes their distances in double and asks again
// where float rounding could have hidden one (FloatKdTree::certain_d2).
#pragma once
#include <pointjet/types.hpp>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace pointjet::detail {

class FloatKdTree {
 public:
  // Copies the points, centred and scaled by a power of two into (-1, 1)^3, as float.
  // The subtrees of the top levels are built on up to `threads` threads (0 = all
  // cores): the same tree for any count.
  explicit FloatKdTree(const Points& points, int threads = 1);

  // The point's coordinates in the tree's float frame (the query for point i).
  void to_float(const Vec3& p, float q[3]) const;

  // One per thread.
  struct Scratch {
    std::vector<std::uint64_t> keys;
    std::vector<double> columns;
  };
  // The `want` points nearest to q by float squared distance, among those strictly
  // nearer than `bound` (float frame; +inf for no bound), in scratch.keys sorted
  // ascending: the float squared distance's bits above, the point's index below
  // (non-negative floats order as their bits do). Returns how many were found (fewer
  // than `want` when fewer lie within the bound).
  std::size_t search(const float q[3], std::size_t want, float bound, Scratch& scratch) const;
  // Prepares the branch-free sort of the results for searches of `want` points (others
  // take std::partial_sort).
  void prepare(std::size_t want);
  static std::uint32_t key_index(std::uint64_t key) { return std::uint32_t(key); }
  static float key_distance(std::uint64_t key);

  // A squared distance, in the caller's units, that every point a search of `want`
  // points left out exceeds (in exact arithmetic), when the farthest of the `want` it
  // returned is at float squared distance `far`.
  double certain_d2(float far) const;

 private:
  struct Node {
    float split;         // internal: the split coordinate
    std::uint32_t axis;  // internal: 0..2; leaf: 3
    std::uint32_t a, b;  // internal: the right child (the left one follows); leaf: blocks [a, b)
  };
  struct Search;
  struct Record {
    float c[3];
    std::uint32_t id;
  };

  std::size_t n_ = 0;
  Vec3 origin_ = Vec3::Zero();
  int exponent_ = 0;  // float coordinates are (p - origin) / 2^exponent
  double error_ = 0;  // bound on |float - exact| per coordinate, in the float frame
  // 4 points of a leaf (the last block of a leaf padded with NaN): one cache line. With
  // the nodes about 19 bytes per point (nanoflann: 4 bytes of index per point and its
  // nodes, and it searched the caller's doubles).
  struct alignas(64) Block {
    float x[4], y[4], z[4];
    std::uint32_t id[4];
  };
  std::vector<Block> blocks_;
  std::vector<Node> nodes_;
  // A subtree in preorder: its nodes (the root first) and its leaves' blocks, with indices
  // relative to these arrays.
  struct Part {
    std::vector<Node> nodes;
    std::vector<Block> blocks;
  };
  static std::pair<std::uint32_t, float> split(Record* records, std::uint32_t count);
  static void build(Record* records, std::uint32_t count, Part& out);
  static void build_parallel(Record* records, std::uint32_t count, int tasks, Part& out);
  std::size_t network_want_ = 0;
  std::vector<std::vector<std::pair<int, int>>> networks_;  // per 4 rows
  // Sorts the `count` keys and keeps the `want` smallest; returns how many were kept.
  std::size_t nearest_sorted(std::uint64_t* keys, std::size_t count, std::size_t want,
                             double* columns) const;
};

}  // namespace pointjet::detail
