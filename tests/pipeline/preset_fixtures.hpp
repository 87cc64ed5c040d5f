// Shared by the preset tests: noisy analytic clouds and their ground-truth measures.
#pragma once
#include <pointjet/neighbors.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include "support/test_support.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace pjtest {

// A shape sampled with n points and Gaussian noise of noise x s_d (s_d by §1 on
// the clean samples, as the benchmark protocol says).
struct NoisyShape {
  std::unique_ptr<pointjet::Shape> shape;
  pointjet::Cloud cloud;
  double sd = 0;

  NoisyShape(std::unique_ptr<pointjet::Shape> s, std::size_t n, double noise,
             std::uint64_t seed = 3)
      : shape(std::move(s)) {
    cloud.positions = shape->sample(n, seed).points;
    sd = pointjet::sampling_distance(pointjet::build_neighbors(cloud.positions, 25));
    pointjet::add_gaussian_noise(cloud.positions, noise * sd, seed + 100);
  }

  std::vector<double> distances(const pointjet::Points& pts) const {
    std::vector<double> d;
    d.reserve(pts.size());
    for (const auto& p : pts) d.push_back(shape->distance(p));
    return d;
  }
  double rms_distance(const pointjet::Points& pts) const { return rms(distances(pts)); }

  // Unoriented normal error in degrees of each point's normal against the surface's.
  std::vector<double> normal_errors(const pointjet::Cloud& c) const {
    std::vector<double> e;
    e.reserve(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      const double d = std::abs(shape->normal_at_closest(c.positions[i]).dot(c.normals[i]));
      e.push_back(std::acos(std::min(1.0, d)) * 180.0 / M_PI);
    }
    return e;
  }
};

// Distance from a point near the surface of a box centred at 0 with half extents h to
// the nearest edge: the second-smallest of h_a - |p_a| (the smallest is ~0, its face).
inline double distance_to_box_edge(const pointjet::Vec3& p, const pointjet::Vec3& h) {
  double d[3];
  for (int a = 0; a < 3; ++a) d[a] = std::abs(h[a] - std::abs(p[a]));
  std::sort(d, d + 3);
  return d[1];
}

}  // namespace pjtest
