// §3, frame refinement (steps 3-4 of the fit) improves normals over the PCA start. The
// degenerate-neighbourhood suite runs on every backend: tests/pipeline/test_degenerate.cpp.
#include "reference/jet_test_support.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace pointjet;
using pjtest::angle_deg;

namespace {

// §3 steps 3-4 against the PCA start (frame_iterations = 0). PCA's normal is biased
// where the surface bends within the neighbourhood and the samples sit unevenly around
// the point; the quadric fit removes that bias at the price of more variance, so the gain
// shows where curvature matters relative to noise: a torus of 5,000 points (r_i about a
// quarter of the minor radius) at 0.1 and 0.15 s_d of noise.
TEST(FrameRefinement, ImprovesNormalsOverThePcaStart) {
  const auto torus = make_torus(1.0, 0.35);
  const SurfaceSample s = torus->sample(5000, 4);
  const double sd = sampling_distance(build_neighbors(s.points, pjtest::kK, pjtest::kThreads));
  for (double alpha : {0.0, 0.1, 0.15}) {
    Points noisy = s.points;
    if (alpha > 0) add_gaussian_noise(noisy, alpha * sd, 5);
    double med[2];
    for (int iterations : {0, 4}) {
      const auto f = pjtest::fit_cloud(noisy, Profile::Paper, iterations);
      std::vector<double> err;
      for (std::size_t i = 0; i < noisy.size(); ++i)
        err.push_back(angle_deg(f.jets.jets[i].normal(), s.normals[i]));
      med[iterations > 0] = pjtest::median(err);
      pjtest::report("torus " + std::to_string(alpha).substr(0, 4) +
                         " s_d noise: median normal error (deg), frame_iterations = " +
                         std::to_string(iterations),
                     med[iterations > 0]);
    }
    EXPECT_LT(med[1], (alpha == 0 ? 0.2 : 0.85) * med[0]) << alpha;
  }
}

}  // namespace
