// Internal: the Hilbert keys behind spatial_order (neighbors.hpp).
#pragma once
#include <pointjet/cloud.hpp>

#include <cstdint>
#include <vector>

namespace pointjet::detail {

// Per point, its cell's index along a Hilbert curve over the cloud's bounding cube
// (2^21 cells per axis). Equal points get equal keys; spatial_order sorts by them.
std::vector<std::uint64_t> hilbert_keys(const PointsView& points);

}  // namespace pointjet::detail
