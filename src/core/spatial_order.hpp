// Internal: the Hilbert keys behind spatial_order (neighbors.hpp).
#pragma once
#include <pointjet/cloud.hpp>

#include <cstdint>
#include <vector>

namespace pointjet::detail {

// Per point, its cell's index along a Hilbert curve over the cloud's bounding cube
// (2^21 cells per axis). Equal points get equal keys; spatial_order sorts by them.
// Keys computed on `threads` threads (0 = all cores); the same for any count.
std::vector<std::uint64_t> hilbert_keys(const PointsView& points, int threads = 1);

// The Hilbert index of a cell with integer coordinates x[0..2] < 2^21 (x is overwritten).
std::uint64_t hilbert_key(std::uint32_t x[3]);

}  // namespace pointjet::detail
