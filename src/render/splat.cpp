// A disc is drawn through the affine map of the picture at its centre: the pixel offset
// (dx, dy) is the world offset (a, b) across the view, which meets the disc's plane at the
// depth offset dz = -(n_x a + n_y b) / n_z. The pixel is covered when a^2 + b^2 + dz^2 <=
// r^2, and its depth is the disc's there, so that overlapping discs of one surface blend
// along their intersection instead of stacking by centre.
#include "render/splat.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pointjet::detail {
namespace {

// A disc seen within ~3 degrees of edge-on is drawn as if at that angle: its depth offsets
// stay bounded by the disc itself, and it still covers a sliver.
constexpr double kMinFacing = 0.05;

}  // namespace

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
    const Vec3 n = camera.axes() * normals[i];
    double nz = n.z();
    if (std::abs(nz) < kMinFacing) nz = nz < 0 ? -kMinFacing : kMinFacing;
    const double extent = radius * p.pixels_per_unit;  // the disc's largest reach, pixels
    // Off the picture (this also keeps the casts below in range).
    if (!(p.x + extent >= 0 && p.y + extent >= 0 && p.x - extent < width && p.y - extent < height))
      continue;
    const int x0 = std::max(0, int(std::floor(p.x - extent)));
    const int x1 = std::min(width - 1, int(std::floor(p.x + extent)));
    const int y0 = std::max(0, int(std::floor(p.y - extent)));
    const int y1 = std::min(height - 1, int(std::floor(p.y + extent)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double a = (x + 0.5 - p.x) / p.pixels_per_unit;
        const double b = -(y + 0.5 - p.y) / p.pixels_per_unit;
        const double dz = -(n.x() * a + n.y() * b) / nz;
        if (a * a + b * b + dz * dz <= r2) cover(x, y, p.depth + dz, Index(i));
      }
    if (p.x >= 0 && p.y >= 0 && p.x < width && p.y < height)
      cover(int(p.x), int(p.y), p.depth, Index(i));
  }
  return front;
}

}  // namespace pointjet::detail
