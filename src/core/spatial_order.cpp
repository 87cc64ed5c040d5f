// Hilbert-curve order of a cloud: neighbours in space become neighbours in memory, which
// is what makes k-NN queries and gather loops cache-friendly (3.3x on 1M points when it was
// introduced).
#include "core/spatial_order.hpp"

#include <pointjet/neighbors.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <thread>
#include <utility>

#include "core/parallel.hpp"

namespace pointjet {

namespace {

constexpr int kBits = 21;  // 3 x 21 = 63 bits of key

// Bit b of v moved to bit 3 b (v < 2^21): the interleave of a Morton code.
std::uint64_t spread_bits(std::uint32_t v) {
  std::uint64_t x = v & 0x1fffffu;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

}  // namespace

// Hilbert index of integer coordinates, J. Skilling, "Programming the Hilbert curve"
// (AIP Conf. Proc. 707, 2004): Gray-code the axes into the "transposed" index, then
// interleave its bits. Branch-free: whether bit q of an axis is set picks, by mask,
// between inverting the low bits of x[0] and exchanging them with the axis's.
std::uint64_t detail::hilbert_key(std::uint32_t x[3]) {
  const std::uint32_t top = 1u << (kBits - 1);
  // Inverse undo of excess work.
  int b = kBits - 1;
  for (std::uint32_t q = top; q > 1; q >>= 1, --b) {
    const std::uint32_t p = q - 1;
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t set = 0u - ((x[i] >> b) & 1u);  // all ones where bit q is set
      const std::uint32_t t = (x[0] ^ x[i]) & p & ~set;   // exchange (none for i = 0)
      x[0] ^= (p & set) | t;                              // invert, or exchange
      x[i] ^= t;
    }
  }
  // Gray encode.
  for (int i = 1; i < 3; ++i) x[i] ^= x[i - 1];
  std::uint32_t t = 0;
  b = kBits - 1;
  for (std::uint32_t q = top; q > 1; q >>= 1, --b) t ^= (q - 1) & (0u - ((x[2] >> b) & 1u));
  for (int i = 0; i < 3; ++i) x[i] ^= t;
  // Interleave: bit b of axis i goes to position 3 b + (2 - i).
  return spread_bits(x[0]) << 2 | spread_bits(x[1]) << 1 | spread_bits(x[2]);
}

std::vector<std::uint64_t> detail::hilbert_keys(const PointsView& points, int threads) {
  const std::size_t n = points.size();
  std::vector<std::uint64_t> key(n, 0);
  if (n < 2) return key;
  Vec3 lo = points[0], hi = points[0];
  for (std::size_t i = 1; i < n; ++i) {
    const Vec3 p = points[i];
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // One scale for all axes keeps the curve's cells cubes. Near the double range hi - lo
  // overflows: then halves are subtracted (the same cells up to rounding).
  const double extent = (hi - lo).maxCoeff();
  const bool halves = !std::isfinite(extent);
  const double span = halves ? (0.5 * hi - 0.5 * lo).maxCoeff() : extent;
  const double top = double((1u << kBits) - 1);
  const double scale = span > 0 ? top / span : 0.0;
  parallel_for(
      n, threads,
      [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          std::uint32_t x[3];
          const Vec3 p = points[i];
          for (int a = 0; a < 3; ++a) {
            const double d = halves ? 0.5 * p[a] - 0.5 * lo[a] : p[a] - lo[a];
            const double v = d * scale;  // non-finite -> 0 below
            x[a] = v > 0 ? std::uint32_t(std::min(v, top)) : 0u;
          }
          key[i] = hilbert_key(x);
        }
      },
      {}, {}, 4096);
  return key;
}

std::vector<Index> spatial_order(const Points& points, int threads) {
  return spatial_order(PointsView(points), threads);
}

std::vector<Index> spatial_order(const PointsView& points, int threads) {
  const std::size_t n = points.size();
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), Index(0));
  if (n < 2) return order;
  const std::vector<std::uint64_t> key = detail::hilbert_keys(points, threads);
  // Ties (duplicate cells) by index: the order is a pure function of the input, for any
  // number of threads (each sorts a slice, then the slices are merged).
  std::vector<std::pair<std::uint64_t, Index>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) keyed[i] = {key[i], Index(i)};
  constexpr std::size_t kMinSlice = 1 << 16;
  const std::size_t slices = std::max<std::size_t>(
      1, std::min<std::size_t>(detail::resolve_threads(threads), n / kMinSlice));
  std::vector<std::size_t> bound(slices + 1);
  for (std::size_t s = 0; s <= slices; ++s) bound[s] = n * s / slices;
  {
    std::vector<std::thread> pool;
    for (std::size_t s = 1; s < slices; ++s)
      pool.emplace_back([&, s] {
        std::sort(keyed.begin() + std::ptrdiff_t(bound[s]),
                  keyed.begin() + std::ptrdiff_t(bound[s + 1]));
      });
    std::sort(keyed.begin(), keyed.begin() + std::ptrdiff_t(bound[1]));
    for (auto& t : pool) t.join();
  }
  for (std::size_t s = 1; s < slices; ++s)
    std::inplace_merge(keyed.begin(), keyed.begin() + std::ptrdiff_t(bound[s]),
                       keyed.begin() + std::ptrdiff_t(bound[s + 1]));
  for (std::size_t r = 0; r < n; ++r) order[r] = keyed[r].second;
  return order;
}

}  // namespace pointjet
