// Internal: the depth-buffered discs.
#pragma once
#include "render/camera.hpp"

#include <vector>

namespace pointjet::detail {

// Each point is a disc of `radius` (world units) in the plane of its unit normal. Returns,
// per pixel of a width x height plot (row-major, top row first), the index of the nearest
// disc that covers the pixel's centre, or -1. A disc always covers the pixel that holds
// its centre, so that discs seen edge-on still show. Points are drawn in index order and a
// tie in depth keeps the earlier point: the result is deterministic.
std::vector<Index> splat_discs(const Camera& camera, const Points& positions, const Points& normals,
                               double radius, int width, int height);

}  // namespace pointjet::detail
