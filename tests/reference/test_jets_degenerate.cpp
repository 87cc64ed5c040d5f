// §3, degenerate neighbourhoods: never NaN/Inf, the right fallback, q = 0, counted.
// And §3 steps 3-4: the frame refinement improves normals over the PCA start.
#include "reference/jet_test_support.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

using namespace pointjet;
using pjtest::angle_deg;

namespace {

// Every jet finite, a right-handed orthonormal frame; degenerate ones flat with q = 0.
void expect_sane(const JetSet& set) {
  for (const Jet& j : set.jets) {
    ASSERT_TRUE(j.frame.allFinite() && j.origin.allFinite());
    ASSERT_TRUE(std::isfinite(j.k1) && std::isfinite(j.k2) && std::isfinite(j.quality));
    EXPECT_NEAR((j.frame.transpose() * j.frame - Mat3::Identity()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(j.frame.determinant(), 1.0, 1e-9);
    EXPECT_GE(j.quality, 0.0);
    EXPECT_LE(j.quality, 1.0);
    EXPECT_GE(j.k1, j.k2);
    if (j.degenerate) {
      EXPECT_EQ(j.k1, 0.0);
      EXPECT_EQ(j.k2, 0.0);
      EXPECT_EQ(j.quality, 0.0);
    }
  }
}

class Degenerate : public ::testing::TestWithParam<Profile> {};

TEST_P(Degenerate, CollinearPointsFallBackWithANormalAcrossTheLine) {
  Points p;
  const Vec3 dir = Vec3(1, 2, -1).normalized();
  for (int i = 0; i < 200; ++i) p.push_back(Vec3(0.5, 0, 1) + 0.01 * i * dir);
  const auto f = pjtest::fit_cloud(p, GetParam());
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(f.jets.jets[i].normal().dot(dir), 0.0, 1e-9);
    EXPECT_EQ(f.jets.jets[i].origin, p[i]);
  }
}

TEST_P(Degenerate, AllIdenticalPointsKeepTheirPosition) {
  const Points p(60, Vec3(1, -2, 3));
  const auto f = pjtest::fit_cloud(p, GetParam());
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
  EXPECT_EQ(f.sd, 0.0);
  for (const Jet& j : f.jets.jets) EXPECT_EQ(j.origin, p[0]);
}

// Two clusters of coincident points, 15 each: every neighbourhood holds two distinct
// positions only (a line), so every point falls back.
TEST_P(Degenerate, TwoCoincidentClustersAllFallBack) {
  Points p(15, Vec3(0, 0, 0));
  p.insert(p.end(), 15, Vec3(1, 1, 0));
  const auto f = pjtest::fit_cloud(p, GetParam());
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
}

// Two well-sampled planar patches far apart: no neighbourhood crosses, none degenerate.
TEST_P(Degenerate, TwoSeparateSurfacesFitNormally) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  Points p;
  for (int i = 0; i < 400; ++i) p.emplace_back(u(rng), u(rng), 0.0);
  for (int i = 0; i < 400; ++i) p.emplace_back(100 + u(rng), 0.0, u(rng));
  const auto f = pjtest::fit_cloud(p, GetParam());
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, 0u);
  for (std::size_t i = 0; i < p.size(); ++i)
    EXPECT_LT(angle_deg(f.jets.jets[i].normal(), i < 400 ? Vec3::UnitZ() : Vec3::UnitY()), 1e-6);
}

// Five distinct positions (six copies each) on the plane z = 2: a quadric is not
// determined, the PCA plane is: the fallback is that plane.
TEST_P(Degenerate, FewerThanSixDistinctPointsFallBackToThePlane) {
  const Vec3 spots[5] = {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}, {1, 1.5, 2}, {-0.5, 0.7, 2}};
  Points p;
  for (const Vec3& s : spots) p.insert(p.end(), 6, s);
  const auto f = pjtest::fit_cloud(p, GetParam());
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
  for (const Jet& j : f.jets.jets) {
    EXPECT_LT(angle_deg(j.normal(), Vec3::UnitZ()), 1e-6);
    EXPECT_NEAR(j.origin.z(), 2.0, 1e-12);
  }
}

// N = k: every neighbourhood is the whole cloud (a noisy cap of a sphere); all fit.
TEST_P(Degenerate, NEqualsKFits) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0, 1);
  Points p;
  while (p.size() < std::size_t(pjtest::kK)) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
    if (d.z() > 0.8) p.push_back(d);
  }
  const auto f = pjtest::fit_cloud(p, GetParam());
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, 0u);
  const Jet j = f.jets.jets[0].aligned_to(p[0]);
  pjtest::report(std::string(pjtest::name(GetParam())) + " N = k: normal error at p0 (deg)",
                 angle_deg(j.normal(), p[0]));
  EXPECT_LT(angle_deg(j.normal(), p[0]), 1.0);
}

INSTANTIATE_TEST_SUITE_P(Profiles, Degenerate, ::testing::Values(Profile::Paper, Profile::Robust),
                         [](const auto& info) { return std::string(pjtest::name(info.param)); });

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
