// Each pixel's ray is intersected with the disc's plane; the pixel is covered when the hit
// lies within the radius of the disc's centre, at the hit's depth. Exact for both
// projections, so overlapping discs of one surface meet along their intersection instead
// of stacking by centre, and a disc seen edge-on covers nothing past its centre's pixel.
#include "render/splat.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pointjet::detail {

std::vector<Index> splat_discs(const Camera& camera, const Points& positions, const Points& normals,
                               double radius, int width, int height) {
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  std::vector<Index> front(pixels, -1);
  std::vector<double> depth(pixels, std::numeric_limits<double>::infinity());
  const double r2 = radius * radius;

  const auto cover = [&](int x, int y, double z, Index i) {
    const std::size_t at = std::size_t(y) * std::size_t(width) + std::size_t(x);
    if (z < depth[at]) {
      depth[at] = z;
      front[at] = i;
    }
  };

  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Projected p = camera.project(positions[i]);
    if (!p.visible) continue;
    const Vec3 c = camera.to_camera(positions[i]);
    const Vec3 n = camera.axes() * normals[i];
    const double extent = std::min(camera.reach(p, radius), double(width + height));
    // Off the picture (this also keeps the casts below in range).
    if (!(p.x + extent >= 0 && p.y + extent >= 0 && p.x - extent < width && p.y - extent < height))
      continue;
    const int x0 = std::max(0, int(std::floor(p.x - extent)));
    const int x1 = std::min(width - 1, int(std::floor(p.x + extent)));
    const int y0 = std::max(0, int(std::floor(p.y - extent)));
    const int y1 = std::min(height - 1, int(std::floor(p.y + extent)));
    Vec3 origin, direction;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        camera.ray(x + 0.5, y + 0.5, origin, direction);
        const double facing = n.dot(direction);
        if (std::abs(facing) < 1e-12) continue;  // the ray runs in the disc's plane
        const double t = n.dot(c - origin) / facing;
        if ((origin + t * direction - c).squaredNorm() <= r2) cover(x, y, t, Index(i));
      }
    if (p.x >= 0 && p.y >= 0 && p.x < width && p.y < height)
      cover(int(p.x), int(p.y), p.depth, Index(i));
  }
  return front;
}

}  // namespace pointjet::detail
