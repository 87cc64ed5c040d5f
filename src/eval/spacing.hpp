// Internal: the sampling distance of a cloud at any scale (docs/method.md section 0).
#pragma once
#include <pointjet/neighbors.hpp>

#include <algorithm>
#include <cmath>

namespace pointjet::detail {

// s_d measured on the cloud centred and divided by its largest half extent, then scaled
// back: the neighbour table stores radii as float, which coordinates near 1e155 overflow.
inline double scaled_sampling_distance(const Points& points, int k, int threads = 0) {
  Vec3 lo = points.empty() ? Vec3::Zero() : points[0], hi = lo;
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 centre = 0.5 * lo + 0.5 * hi;
  double scale = (0.5 * hi - 0.5 * lo).maxCoeff();
  if (!(scale > 0) || !std::isfinite(scale)) scale = 1;
  Points unit(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) unit[i] = (points[i] - centre) / scale;
  return sampling_distance(build_neighbors(unit, k, threads)) * scale;
}

}  // namespace pointjet::detail
