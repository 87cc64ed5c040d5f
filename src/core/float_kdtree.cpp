#include "core/float_kdtree.hpp"

#include "core/parallel.hpp"
#include "core/sheet_neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <thread>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pointjet::detail {

namespace {
// Points per leaf at most; leaves are blocks of 4 (one SSE2 vector, one cache line).
constexpr std::uint32_t kLeafSize = 16;
constexpr std::uint32_t kLeaf = 3;  // Node::axis of a leaf
}  // namespace

FloatKdTree::FloatKdTree(const Points& points, int threads) : n_(points.size()) {
  if (points.empty()) return;
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_ = 0.5 * lo + 0.5 * hi;
  const double half = (0.5 * hi - 0.5 * lo).maxCoeff();
  exponent_ = half > 0 ? std::ilogb(half) + 1 : 0;  // |coordinate| < 1 in the float frame
  // Rounding to float (half an ulp of 1 at most), plus the centring's own rounding (half
  // an ulp of the largest coordinate, scaled like it).
  const double extent = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  error_ = std::ldexp(1.0, -24) + std::ldexp(extent, -52 - exponent_);
  // The build partitions the records themselves (not indices into them): 2x faster.
  std::vector<Record> records(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    to_float(points[i], records[i].c);
    records[i].id = std::uint32_t(i);
  }
  Part tree;
  build_parallel(records.data(), std::uint32_t(n_), resolve_threads(threads), tree);
  nodes_ = std::move(tree.nodes);
  blocks_ = std::move(tree.blocks);
}

void FloatKdTree::to_float(const Vec3& p, float q[3]) const {
  for (int d = 0; d < 3; ++d) q[d] = float(std::ldexp(p[d] - origin_[d], -exponent_));
}

namespace {
// Below this many points a subtree is built on the thread that reaches it.
constexpr std::uint32_t kMinParallelPoints = 1u << 15;
}  // namespace

// Median splits along the widest axis: the depth stays log2(n / 16) for any cloud (also
// with many equal coordinates). Left: coordinates <= split; right: >= split. Returns the
// split's axis and value, with the records partitioned at count / 2.
std::pair<std::uint32_t, float> FloatKdTree::split(Record* r, std::uint32_t count) {
  float lo[3], hi[3];
  for (int d = 0; d < 3; ++d) lo[d] = hi[d] = r[0].c[d];
  for (std::uint32_t m = 1; m < count; ++m)
    for (int d = 0; d < 3; ++d) {
      const float c = r[m].c[d];
      lo[d] = std::min(lo[d], c);
      hi[d] = std::max(hi[d], c);
    }
  std::uint32_t axis = 0;
  for (std::uint32_t d = 1; d < 3; ++d)
    if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
  const std::uint32_t mid = count / 2;
  std::nth_element(r, r + mid, r + count, [axis](const Record& a, const Record& b) {
    return a.c[axis] != b.c[axis] ? a.c[axis] < b.c[axis] : a.id < b.id;
  });
  return {axis, r[mid].c[axis]};
}

void FloatKdTree::build(Record* r, std::uint32_t count, Part& out) {
  const std::uint32_t self = std::uint32_t(out.nodes.size());
  out.nodes.push_back({});
  if (count <= kLeafSize) {
    const std::uint32_t a = std::uint32_t(out.blocks.size());
    // Padding: NaN distances, which no comparison takes.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::uint32_t m = 0; m < count; m += 4) {
      Block bl;
      for (std::uint32_t i = 0; i < 4; ++i) {
        const bool real = m + i < count;
        const float* c = real ? r[m + i].c : nullptr;
        bl.x[i] = real ? c[0] : nan;
        bl.y[i] = real ? c[1] : nan;
        bl.z[i] = real ? c[2] : nan;
        bl.id[i] = real ? r[m + i].id : 0;
      }
      out.blocks.push_back(bl);
    }
    out.nodes[self] = {0.0f, kLeaf, a, std::uint32_t(out.blocks.size())};
    return;
  }
  const auto [axis, value] = split(r, count);
  const std::uint32_t mid = count / 2;
  build(r, mid, out);
  const std::uint32_t right = std::uint32_t(out.nodes.size());
  build(r + mid, count - mid, out);
  out.nodes[self] = {value, axis, right, 0};
}

// The top levels' two subtrees are built at once, each into a Part of its own, and then
// laid out as the serial build lays them out (root, left subtree, right subtree), their
// indices shifted: the same arrays for any number of tasks.
void FloatKdTree::build_parallel(Record* r, std::uint32_t count, int tasks, Part& out) {
  if (tasks < 2 || count < kMinParallelPoints) {
    out.blocks.reserve(count / 4 + count / (kLeafSize / 2) + 1);
    out.nodes.reserve(4 * (count / kLeafSize + 1));
    build(r, count, out);
    return;
  }
  const auto [axis, value] = split(r, count);
  const std::uint32_t mid = count / 2;
  Part left, right;
  std::exception_ptr failed;
  std::thread other([&, tasks] {
    try {
      build_parallel(r + mid, count - mid, tasks / 2, right);
    } catch (...) {
      failed = std::current_exception();
    }
  });
  try {
    build_parallel(r, mid, tasks - tasks / 2, left);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (failed) std::rethrow_exception(failed);
  const std::uint32_t left_nodes = std::uint32_t(left.nodes.size());
  const std::uint32_t left_blocks = std::uint32_t(left.blocks.size());
  out.nodes.reserve(1 + left.nodes.size() + right.nodes.size());
  out.nodes.push_back({value, axis, 1 + left_nodes, 0});
  auto append = [&](const Part& part, std::uint32_t node_shift, std::uint32_t block_shift) {
    for (Node nd : part.nodes) {
      if (nd.axis == kLeaf) {
        nd.a += block_shift;
        nd.b += block_shift;
      } else {
        nd.a += node_shift;
      }
      out.nodes.push_back(nd);
    }
  };
  append(left, 1, 0);
  append(right, 1 + left_nodes, left_blocks);
  out.blocks = std::move(left.blocks);
  out.blocks.insert(out.blocks.end(), right.blocks.begin(), right.blocks.end());
}

// The result set: keys appended unsorted while they are nearer than `worst`; when the
// buffer (2 want) is full, the `want` smallest are kept and `worst` shrinks to the
// largest of them. (Sorted insertion was half the search time, std::nth_element then
// a sort of the nearest a fifth of it; a branch-free network on the whole buffer less.)
struct FloatKdTree::Search {
  const FloatKdTree& tree;
  float q[3];
  std::uint64_t* keys;
  double* columns;
  std::size_t want, capacity;
  float bound;
  std::size_t count = 0;
  float worst;

  void keep_nearest() {
    count = tree.nearest_sorted(keys, count, want, columns);
    worst = std::min(bound, key_distance(keys[want - 1]));
  }

  void append(std::uint32_t d_bits, std::uint32_t id) {
    keys[count++] = std::uint64_t(d_bits) << 32 | id;
    if (count == capacity) keep_nearest();
  }

  // Blocks [a, b) of one leaf.
  void leaf(std::uint32_t a, std::uint32_t b) {
    const Block* block = tree.blocks_.data();
#if defined(__SSE2__)
    const __m128 qx = _mm_set1_ps(q[0]), qy = _mm_set1_ps(q[1]), qz = _mm_set1_ps(q[2]);
    for (std::uint32_t s = a; s < b; ++s) {
      const Block& bl = block[s];
      const __m128 dx = _mm_sub_ps(qx, _mm_load_ps(bl.x));
      const __m128 dy = _mm_sub_ps(qy, _mm_load_ps(bl.y));
      const __m128 dz = _mm_sub_ps(qz, _mm_load_ps(bl.z));
      const __m128 d =
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
      int mask = _mm_movemask_ps(_mm_cmplt_ps(d, _mm_set1_ps(worst)));
      if (!mask) continue;
      alignas(16) std::uint32_t bits[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(bits), _mm_castps_si128(d));
      while (mask) {
        const int i = __builtin_ctz(unsigned(mask));
        mask &= mask - 1;
        const std::size_t before = count;
        append(bits[i], bl.id[i]);
        // The buffer was cut down: the rest of the block against the new worst.
        if (count < before) mask &= _mm_movemask_ps(_mm_cmplt_ps(d, _mm_set1_ps(worst)));
      }
    }
#else
    for (std::uint32_t s = a; s < b; ++s)
      for (int i = 0; i < 4; ++i) {
        const Block& bl = block[s];
        const float dx = q[0] - bl.x[i], dy = q[1] - bl.y[i], dz = q[2] - bl.z[i];
        const float d = (dx * dx + dy * dy) + dz * dz;
        if (d < worst) {
          std::uint32_t d_bits;
          std::memcpy(&d_bits, &d, sizeof d_bits);
          append(d_bits, bl.id[i]);
        }
      }
#endif
  }

  // mindist: the squared distance from q to the node's cell (the sum of dists[axis] over
  // the axes), a lower bound for every point in it.
  void visit(std::uint32_t node, float mindist, float dists[3]) {
    const Node& nd = tree.nodes_[node];
    if (nd.axis == kLeaf) {
      leaf(nd.a, nd.b);
      return;
    }
    const float diff = q[nd.axis] - nd.split;
    const std::uint32_t near = diff < 0 ? node + 1 : nd.a, far = diff < 0 ? nd.a : node + 1;
    visit(near, mindist, dists);
    const float cut = diff * diff;
    const float far_dist = mindist + cut - dists[nd.axis];
    if (far_dist < worst) {
      const float saved = dists[nd.axis];
      dists[nd.axis] = cut;
      visit(far, far_dist, dists);
      dists[nd.axis] = saved;
    }
  }
};

std::size_t FloatKdTree::search(const float q[3], std::size_t want, float bound,
                                Scratch& scratch) const {
  if (n_ == 0 || want == 0) return 0;
  scratch.keys.resize(2 * want);
  scratch.columns.resize(2 * want + 2);
  Search s{*this,
           {q[0], q[1], q[2]},
           scratch.keys.data(),
           scratch.columns.data(),
           want,
           2 * want,
           bound,
           0,
           bound};
  float dists[3] = {0, 0, 0};
  s.visit(0, 0.0f, dists);
  return nearest_sorted(scratch.keys.data(), s.count, want, scratch.columns.data());
}

void FloatKdTree::prepare(std::size_t want) {
  // Beyond, the networks (one per 4 rows) would hold megabytes: std::partial_sort.
  constexpr std::size_t kMaxWant = 256;
  networks_.clear();
  network_want_ = 0;
  if (want > kMaxWant) return;
  network_want_ = want;
  // 2 want keys in two columns of want rows; fewer keys take the network of the next
  // multiple of 4 rows (its first rows: the comparators among them, in the same order).
  for (std::size_t rows = 0; rows < want + 4; rows += 4)
    networks_.push_back(sorting_network(int(std::min(rows, want))));
}

// Keys below 2^63 whose upper half is a finite float's bits are finite non-negative
// doubles as bits, which order as the keys do: sorted as doubles, two columns on the
// SSE2 lanes by the network, then merged (as the sheet selection's offsets).
std::size_t FloatKdTree::nearest_sorted(std::uint64_t* keys, std::size_t count, std::size_t want,
                                        double* c) const {
  const std::size_t kept = std::min(count, want);
  if (want != network_want_ || count > 2 * want) {
    std::partial_sort(keys, keys + kept, keys + count);
    return kept;
  }
  const std::size_t bucket = ((count + 1) / 2 + 3) / 4;
  const std::size_t rows = std::min(4 * bucket, want);
  const auto& network = networks_[bucket];
  std::memcpy(c, keys, count * sizeof(double));
  const double inf = std::numeric_limits<double>::infinity();
  std::fill(c + count, c + 2 * rows + 2, inf);
  sort_column_pairs(c, network);
  std::size_t i = 0, j = 0;
  for (std::size_t m = 0; m < kept; ++m) {
    const double x = c[2 * i], y = c[2 * j + 1];
    const bool right = y < x;
    std::memcpy(keys + m, right ? &c[2 * j + 1] : &c[2 * i], sizeof(double));
    j += right;
    i += !right;
  }
  return kept;
}

float FloatKdTree::key_distance(std::uint64_t key) {
  const std::uint32_t bits = std::uint32_t(key >> 32);
  float d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

// A point left out has a float squared distance of at least `far`, less the pruning's
// rounding (the cells' distances are sums of float squares along the path: relative
// 2^-24 per level, covered by kRelative up to a depth far beyond log2(2^31 / 16)). Its
// exact distance differs from the float one by at most the coordinates' error at both
// ends (2 sqrt(3) error_, taken as 4) plus the float distance's own rounding (relative,
// in kRelative). tests/core/test_neighbors.cpp fails without either term.
double FloatKdTree::certain_d2(float far) const {
  constexpr double kRelative = 0x1p-16;
  const double r = std::sqrt(double(far)) * (1 - kRelative) - 4 * error_;
  return r > 0 ? std::ldexp(r * r, 2 * exponent_) * (1 - 1e-12) : 0.0;
}

}  // namespace pointjet::detail
