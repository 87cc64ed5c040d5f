// The robust profile (§14, §2-§4) against known noise: spacing, noise level, crease
// quality and normals near the edges of a noisy cube. k = 25, fixed seeds.
#include "reference/jet_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace pointjet;
using pjtest::angle_deg;

namespace {

// §2 + §2 on a unit sphere with noise of alpha x s_d (§1 s_d of the clean samples).
class NoiseScales : public ::testing::TestWithParam<double> {};

TEST_P(NoiseScales, TangentSpacingAndNoiseLevelMatchTheTruth) {
  const double alpha = GetParam();
  const SurfaceSample s = make_sphere(1.0)->sample(20000, 21);
  const NeighborTable clean_table = build_neighbors(s.points, pjtest::kK, pjtest::kThreads);
  const double sd_clean = sampling_distance(clean_table);
  const double sd_tangent_clean =
      tangent_sampling_distance(s.points, clean_table, pjtest::kThreads);

  Points noisy = s.points;
  const double sigma = alpha * sd_clean;
  add_gaussian_noise(noisy, sigma, 99);
  const NeighborTable table = build_neighbors(noisy, pjtest::kK, pjtest::kThreads);
  const double sd_3d = sampling_distance(table);
  const double sd_tangent = tangent_sampling_distance(noisy, table, pjtest::kThreads);
  JetParams params;
  RunOptions run;
  run.threads = pjtest::kThreads;
  const double sigma_n = noise_level(jet_noise_samples(noisy, table, params, run));

  const std::string tag = "noise " + std::to_string(alpha).substr(0, 3) + " s_d: ";
  pjtest::report(tag + "3D s_d / clean - 1", sd_3d / sd_clean - 1);
  pjtest::report(tag + "tangent s_d / clean tangent s_d - 1", sd_tangent / sd_tangent_clean - 1);
  pjtest::report(tag + "sigma_n / true sigma - 1", sigma_n / sigma - 1);
  EXPECT_NEAR(sd_tangent / sd_tangent_clean, 1.0, 0.05);
  EXPECT_NEAR(sigma_n / sigma, 1.0, 0.15);
}

INSTANTIATE_TEST_SUITE_P(Alpha, NoiseScales, ::testing::Values(0.2, 0.5, 1.0),
                         [](const auto& info) {
                           return "alpha" + std::to_string(int(info.param * 10));
                         });

// §4: the robust quality is normalised by the weight sum, so its range does not depend on
// k; the paper quality sums over the neighbourhood and falls as k grows. Noisy sphere,
// 0.5 s_d, k = 25 / 40 / 60.
TEST(RobustJets, QualityRangeDoesNotDependOnK) {
  Points p = make_sphere(1.0)->sample(20000, 3).points;
  add_gaussian_noise(p, 0.5 * sampling_distance(build_neighbors(p, pjtest::kK, pjtest::kThreads)),
                     4);
  RunOptions run;
  run.threads = pjtest::kThreads;
  std::vector<double> mean_q[2];
  for (int k : {25, 40, 60}) {
    const NeighborTable t = build_neighbors(p, k, pjtest::kThreads);
    for (Profile profile : {Profile::Paper, Profile::Robust}) {
      JetParams params;
      params.profile = profile;
      const bool robust = profile == Profile::Robust;
      const double sd =
          robust ? tangent_sampling_distance(p, t, pjtest::kThreads) : sampling_distance(t);
      const double sigma = robust ? noise_level(jet_noise_samples(p, t, params, run)) : 0.0;
      const JetSet jets = estimate_jets(p, t, params, sd, sigma, run);
      std::vector<double> q;
      for (const Jet& j : jets.jets) q.push_back(j.quality);
      mean_q[robust].push_back(pjtest::mean(q));
      pjtest::report(std::string(pjtest::name(profile)) +
                         " noisy sphere mean quality, k = " + std::to_string(k),
                     mean_q[robust].back());
    }
  }
  const auto spread = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
  };
  EXPECT_LT(spread(mean_q[1]), 0.1);
  EXPECT_GT(spread(mean_q[0]), 0.3);  // what normalising removes
}

// A unit cube with noise 0.5 s_d, and for each point its distance (on the clean surface)
// to the nearest edge.
struct NoisyCube {
  SurfaceSample clean;
  Points noisy;
  std::vector<double> edge_distance;
  double sd = 0;
};

NoisyCube make_noisy_cube(std::size_t n, double alpha) {
  NoisyCube c;
  const Vec3 size(1, 1, 1);
  c.clean = make_box(size)->sample(n, 17);
  c.sd = sampling_distance(build_neighbors(c.clean.points, pjtest::kK, pjtest::kThreads));
  c.noisy = c.clean.points;
  add_gaussian_noise(c.noisy, alpha * c.sd, 23);
  for (const Vec3& p : c.clean.points) {
    // On the face of axis a (|p_a| = 1/2) the edges are where another axis reaches 1/2.
    int a = 0;
    (p.cwiseAbs() - 0.5 * size).cwiseAbs().minCoeff(&a);
    double d = 1e300;
    for (int b = 0; b < 3; ++b)
      if (b != a) d = std::min(d, 0.5 * size[b] - std::abs(p[b]));
    c.edge_distance.push_back(d);
  }
  return c;
}

TEST(RobustJets, QualitySeparatesCreasesFromFacesOnANoisyCube) {
  const NoisyCube cube = make_noisy_cube(30000, 0.5);
  double ratio[2] = {0, 0};
  for (Profile profile : {Profile::Paper, Profile::Robust}) {
    const auto f = pjtest::fit_cloud(cube.noisy, profile);
    std::vector<double> crease, face;
    for (std::size_t i = 0; i < cube.noisy.size(); ++i) {
      const double d = cube.edge_distance[i] / cube.sd;
      if (d <= 1.0) crease.push_back(f.jets.jets[i].quality);
      if (d >= 3.0) face.push_back(f.jets.jets[i].quality);
    }
    const std::string p = pjtest::name(profile);
    pjtest::report(p + " cube: mean quality within 1 s_d of a crease", pjtest::mean(crease));
    pjtest::report(p + " cube: mean quality on faces (>= 3 s_d from a crease)", pjtest::mean(face));
    ratio[profile == Profile::Robust] = pjtest::mean(crease) / pjtest::mean(face);
    pjtest::report(p + " cube: crease / face quality", ratio[profile == Profile::Robust]);
  }
  EXPECT_LE(ratio[1], 0.5);
  EXPECT_LT(ratio[1], ratio[0]);
}

// Robust jets near an edge fit their own face rather than a blend of both (§3). The
// medians must improve; the tail need not: a point within a noise width of the edge can
// lock onto the other face, which costs up to 90 degrees where a blend costs 45.
class EdgeNormals : public ::testing::TestWithParam<double> {};

TEST_P(EdgeNormals, RobustNormalsNearEdgesStayCloserToTheirFace) {
  const double alpha = GetParam();
  const NoisyCube cube = make_noisy_cube(30000, alpha);
  double median_err[2];
  for (Profile profile : {Profile::Paper, Profile::Robust}) {
    const auto f = pjtest::fit_cloud(cube.noisy, profile);
    std::vector<double> err;
    for (std::size_t i = 0; i < cube.noisy.size(); ++i)
      if (cube.edge_distance[i] <= cube.sd)
        err.push_back(angle_deg(f.jets.jets[i].normal(), cube.clean.normals[i]));
    const int r = profile == Profile::Robust;
    median_err[r] = pjtest::median(err);
    const std::string tag = std::string(pjtest::name(profile)) + " cube " +
                            std::to_string(alpha).substr(0, 3) +
                            " s_d: normal error within 1 s_d of an edge (deg), ";
    pjtest::report(tag + "p25", pjtest::quantile(err, 0.25));
    pjtest::report(tag + "median", median_err[r]);
    pjtest::report(tag + "p75", pjtest::quantile(err, 0.75));
    pjtest::report(tag + "p90", pjtest::quantile(err, 0.9));
    pjtest::report(tag + "mean", pjtest::mean(err));
  }
  EXPECT_LT(median_err[1], median_err[0]);
  // With little noise the side selection is clear-cut: measured 16.9 vs 33.
  if (alpha <= 0.2) {
    EXPECT_LT(median_err[1], 0.7 * median_err[0]);
  }
}

INSTANTIATE_TEST_SUITE_P(Alpha, EdgeNormals, ::testing::Values(0.2, 0.5), [](const auto& info) {
  return "alpha" + std::to_string(int(info.param * 10));
});

}  // namespace
