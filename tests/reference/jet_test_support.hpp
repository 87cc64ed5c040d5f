// Helpers shared by the reference jet tests: build a table, fit, measure against truth.
#pragma once
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/shapes.hpp>

#include <Eigen/Geometry>

#include "support/test_support.hpp"

#include <algorithm>
#include <cmath>

namespace pjtest {

constexpr int kK = 25;
constexpr int kThreads = 2;

// Jets of a cloud with the profile's own scales: s_d (§1) for paper, tangent s_d
// (§2) and sigma_n (§2) for robust.
struct Fitted {
  pointjet::NeighborTable table;
  pointjet::JetSet jets;
  double sd = 0, sigma_n = 0;
};

inline Fitted fit_cloud(const pointjet::Points& pts, pointjet::Profile profile,
                        int frame_iterations = 4) {
  using namespace pointjet;
  Fitted f;
  f.table = build_neighbors(pts, kK, kThreads);
  JetParams params;
  params.profile = profile;
  params.frame_iterations = frame_iterations;
  RunOptions run;
  run.threads = kThreads;
  if (profile == Profile::Paper) {
    f.sd = sampling_distance(f.table);
  } else {
    f.sd = tangent_sampling_distance(pts, f.table, kThreads);
    // Floored at 1e-2 s_d as the pipeline does (jets.hpp: on clean data the measured
    // sigma_n is the jets' own misfit).
    f.sigma_n = std::max(noise_level(jet_noise_samples(pts, f.table, params, run)), 1e-2 * f.sd);
  }
  f.jets = estimate_jets(pts, f.table, params, f.sd, f.sigma_n, run);
  return f;
}

// Unoriented angle between two directions, degrees.
inline double angle_deg(const pointjet::Vec3& a, const pointjet::Vec3& b) {
  const double c = std::abs(a.normalized().dot(b.normalized()));
  // atan2 keeps tiny angles accurate where acos(1 - eps) would not.
  return std::atan2(a.normalized().cross(b.normalized()).norm(), c) * 180.0 / M_PI;
}

inline const char* name(pointjet::Profile p) { return pointjet::to_string(p); }

}  // namespace pjtest
