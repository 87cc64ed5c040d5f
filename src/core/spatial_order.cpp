// Hilbert-curve order of a cloud: neighbours in space become neighbours in memory, which
// is what makes k-NN queries and gather loops cache-friendly (NOTES.md: 3.3x on 1M points).
#include "core/spatial_order.hpp"

#include <pointjet/neighbors.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace pointjet {

namespace {

constexpr int kBits = 21;  // 3 x 21 = 63 bits of key

// Hilbert index of integer coordinates, J. Skilling, "Programming the Hilbert curve"
// (AIP Conf. Proc. 707, 2004): Gray-code the axes into the "transposed" index, then
// interleave its bits.
std::uint64_t hilbert_key(std::uint32_t x[3]) {
  const std::uint32_t top = 1u << (kBits - 1);
  // Inverse undo of excess work.
  for (std::uint32_t q = top; q > 1; q >>= 1) {
    const std::uint32_t p = q - 1;
    for (int i = 0; i < 3; ++i) {
      if (x[i] & q) {
        x[0] ^= p;  // invert
      } else {
        const std::uint32_t t = (x[0] ^ x[i]) & p;  // exchange
        x[0] ^= t;
        x[i] ^= t;
      }
    }
  }
  // Gray encode.
  for (int i = 1; i < 3; ++i) x[i] ^= x[i - 1];
  std::uint32_t t = 0;
  for (std::uint32_t q = top; q > 1; q >>= 1)
    if (x[2] & q) t ^= q - 1;
  for (int i = 0; i < 3; ++i) x[i] ^= t;
  // Interleave: bit b of axis i goes to position 3 b + (2 - i).
  std::uint64_t key = 0;
  for (int b = kBits - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i) key = (key << 1) | ((x[i] >> b) & 1u);
  return key;
}

}  // namespace

std::vector<std::uint64_t> detail::hilbert_keys(const PointsView& points) {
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
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t x[3];
    const Vec3 p = points[i];
    for (int a = 0; a < 3; ++a) {
      const double d = halves ? 0.5 * p[a] - 0.5 * lo[a] : p[a] - lo[a];
      const double v = d * scale;  // non-finite -> 0 below
      x[a] = v > 0 ? std::uint32_t(std::min(v, top)) : 0u;
    }
    key[i] = hilbert_key(x);
  }
  return key;
}

std::vector<Index> spatial_order(const Points& points) { return spatial_order(PointsView(points)); }

std::vector<Index> spatial_order(const PointsView& points) {
  const std::size_t n = points.size();
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), Index(0));
  if (n < 2) return order;
  const std::vector<std::uint64_t> key = detail::hilbert_keys(points);
  // Ties (duplicate cells) by index: the order is a pure function of the input.
  std::sort(order.begin(), order.end(),
            [&](Index a, Index b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
  return order;
}

}  // namespace pointjet
