// The test scene: the unit sphere sampled uniformly with its exact normals, half of them
// turned inward (jets' normals are unoriented), and the exact curvatures of each
// orientation (method.md §5: k = -1/r about an outward normal, +1/r about an inward one).
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/render.hpp>
#include <pointjet/shapes.hpp>

#include <cmath>
#include <cstdlib>

namespace pjtest {

inline pointjet::Cloud sphere_cloud(std::size_t n = 20000, double quality = 0.5) {
  const auto sphere = pointjet::make_sphere(1.0);
  const pointjet::SurfaceSample s = sphere->sample(n, 1);
  pointjet::Cloud c;
  c.positions = s.points;
  c.normals = s.normals;
  c.quality.assign(n, quality);
  c.k1.resize(n);
  c.k2.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool outward = c.normals[i].dot(c.positions[i]) > 0;
    const bool keep = i % 2 == 0;
    if (!keep) c.normals[i] = -c.normals[i];
    const double k = (outward == keep) ? -1.0 : 1.0;
    c.k1[i] = c.k2[i] = k;
  }
  return c;
}

// Colours equal within `levels` per channel.
inline bool near(const pointjet::Rgb& a, const pointjet::Rgb& b, int levels) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(a[c]) - int(b[c])) > levels) return false;
  return true;
}

inline pointjet::Rgb shaded(const pointjet::Rgb& c, double f) {
  return {std::uint8_t(std::lround(c[0] * f)), std::uint8_t(std::lround(c[1] * f)),
          std::uint8_t(std::lround(c[2] * f))};
}

}  // namespace pjtest
