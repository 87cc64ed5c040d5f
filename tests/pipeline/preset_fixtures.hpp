// Shared by the preset tests: noisy analytic clouds and their ground-truth measures.
#pragma once
#include <pointjet/eval.hpp>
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

// A sphere of radius radius(theta, phi, u) in each direction u (polar angle theta, azimuth
// phi), on a lat-long mesh fine enough (200 x 400) that its facets lie well within the
// noise of the tests; the poles stay at radius 1.
template <class Radius>
pointjet::Mesh radial_sphere(Radius radius) {
  using pointjet::Index;
  using pointjet::Vec3;
  constexpr int kRings = 200, kSegments = 400;
  pointjet::Mesh m;
  m.vertices.push_back(Vec3(0, 0, 1));
  for (int i = 1; i < kRings; ++i) {
    const double theta = M_PI * i / kRings;
    for (int j = 0; j < kSegments; ++j) {
      const double phi = 2 * M_PI * j / kSegments;
      const Vec3 u(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                   std::cos(theta));
      m.vertices.push_back(radius(theta, phi, u) * u);
    }
  }
  m.vertices.push_back(Vec3(0, 0, -1));
  auto at = [](int ring, int segment) {
    return Index(1 + (ring - 1) * kSegments + segment % kSegments);
  };
  const Index south = Index(m.vertices.size() - 1);
  for (int j = 0; j < kSegments; ++j) m.faces.push_back({0, at(1, j), at(1, j + 1)});
  for (int i = 1; i < kRings - 1; ++i)
    for (int j = 0; j < kSegments; ++j) {
      m.faces.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
      m.faces.push_back({at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)});
    }
  for (int j = 0; j < kSegments; ++j)
    m.faces.push_back({south, at(kRings - 1, j + 1), at(kRings - 1, j)});
  return m;
}

// A unit sphere whose radius varies by amplitude x sin(waves theta) cos(waves phi): with
// 16 waves, bumps about 0.39 across (16 s_d at 20,000 points).
inline pointjet::Mesh bumpy_sphere(double amplitude, int waves) {
  return radial_sphere([=](double theta, double phi, const pointjet::Vec3&) {
    return 1 + amplitude * std::sin(waves * theta) * std::cos(waves * phi);
  });
}

// `denoise` of a copy of `noisy` with `params`: its RMS distance to `surface` and its report.
struct DenoiseOutcome {
  double rms = 0;
  pointjet::Report report;
};
inline DenoiseOutcome denoise_outcome(pointjet::Backend& backend, const pointjet::Shape& surface,
                                      const pointjet::Points& noisy,
                                      const pointjet::DenoiseParams& params) {
  pointjet::Cloud cloud;
  cloud.positions = noisy;
  DenoiseOutcome o;
  o.report = pointjet::denoise(cloud, params, backend);
  o.rms = rms(pointjet::point_distances(cloud.positions, surface));
  return o;
}

}  // namespace pjtest
