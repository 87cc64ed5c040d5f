// Jet::gamma and Jet::aligned_to (§3 orientation, §6), determinism over thread
// counts, progress and cancellation, and the errors of estimate_jets.
#include <pointjet/errors.hpp>

#include "reference/jet_test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

using namespace pointjet;

namespace {

Jet example_jet() {
  Jet j;
  j.frame = Eigen::AngleAxisd(0.9, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
  j.origin = Vec3(0.3, -1, 2);
  j.k1 = 1.5;
  j.k2 = -0.4;
  j.offset = 0.25;
  j.set_quality(0.8);
  return j;
}

TEST(Jet, GammaIsTheCurvatureTensor) {
  const Jet j = example_jet();
  const Mat3 G = j.gamma();
  EXPECT_NEAR((G - G.transpose()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((G * j.normal()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((G * G).trace(), (j.k1 * j.k1 + j.k2 * j.k2) / 4, 1e-14);
  // n . p = p^T Gamma p for tangent offsets p (§6): the height of the Monge quadric.
  const double x = 0.2, y = -0.7;
  const Vec3 p = x * j.ex() + y * j.ey();
  EXPECT_NEAR(p.dot(G * p), 0.5 * j.k1 * x * x + 0.5 * j.k2 * y * y, 1e-15);
}

TEST(Jet, AlignedToFlipsIntoAnEquivalentJet) {
  const Jet j = example_jet();
  EXPECT_EQ(j.aligned_to(j.normal()).frame, j.frame);  // already aligned: unchanged
  const Jet f = j.aligned_to(-j.normal() + 0.1 * j.ex());
  EXPECT_EQ(f.normal(), -j.normal());
  EXPECT_EQ(f.k1, -j.k2);
  EXPECT_EQ(f.k2, -j.k1);
  EXPECT_GE(f.k1, f.k2);
  EXPECT_EQ(f.ex(), j.ey());
  EXPECT_EQ(f.ey(), j.ex());
  EXPECT_NEAR(f.frame.determinant(), 1.0, 1e-12);
  EXPECT_NEAR((f.gamma() + j.gamma()).norm(), 0.0, 1e-15);  // Gamma changes sign
  EXPECT_EQ(f.origin, j.origin);
  EXPECT_EQ(f.offset, -j.offset);  // origin = p + c e_z still holds
  EXPECT_EQ(f.quality, j.quality);
}

TEST(EstimateJets, SameResultForAnyThreadCount) {
  Points p = make_torus(1.0, 0.35)->sample(8000, 3).points;
  add_gaussian_noise(p, 0.002, 4);
  const NeighborTable t = build_neighbors(p, 25, 2);
  const double sd = tangent_sampling_distance(p, t, 2);
  for (Profile profile : {Profile::Paper, Profile::Robust}) {
    JetParams params;
    params.profile = profile;
    RunOptions one, three;
    one.threads = 1;
    three.threads = 3;
    const double sigma = noise_level(jet_noise_samples(p, t, params, one));
    EXPECT_EQ(sigma, noise_level(jet_noise_samples(p, t, params, three)));
    const JetSet a = estimate_jets(p, t, params, sd, sigma, one);
    const JetSet b = estimate_jets(p, t, params, sd, sigma, three);
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(a.jets[i].frame, b.jets[i].frame);
      ASSERT_EQ(a.jets[i].k1, b.jets[i].k1);
      ASSERT_EQ(a.jets[i].quality, b.jets[i].quality);
    }
  }
}

TEST(EstimateJets, ProgressCancellationAndErrors) {
  const Points p = make_sphere(1.0)->sample(5000, 5).points;
  const NeighborTable t = build_neighbors(p, 25, 2);
  RunOptions run;
  run.threads = 2;
  double last = 0;
  run.progress = [&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "jets");
    last = f;
    return true;
  };
  estimate_jets(p, t, JetParams{}, 0.01, 0.0, run);
  EXPECT_DOUBLE_EQ(last, 1.0);
  run.progress = [](std::string_view, double) { return false; };
  EXPECT_THROW(estimate_jets(p, t, JetParams{}, 0.01, 0.0, run), Cancelled);

  const Points fewer(p.begin(), p.begin() + 100);
  EXPECT_THROW(estimate_jets(fewer, t, JetParams{}, 0.01, 0.0), InputError);
  JetParams bad;
  bad.frame_iterations = -1;
  EXPECT_THROW(estimate_jets(p, t, bad, 0.01, 0.0), InputError);
  bad = JetParams{};
  bad.robust_c = 0;
  EXPECT_THROW(estimate_jets(p, t, bad, 0.01, 0.0), InputError);
  EXPECT_THROW(estimate_jets(p, t, JetParams{}, -1.0, 0.0), InputError);
  EXPECT_THROW(estimate_jets(p, t, JetParams{}, 0.01, NAN), InputError);
}

TEST(NoiseLevel, IgnoresMissingSamples) {
  EXPECT_EQ(noise_level(std::vector<double>{}), 0.0);
  EXPECT_EQ(noise_level({-1, -1}), 0.0);
  EXPECT_DOUBLE_EQ(noise_level({-1, 1, 2, 3, -1}), 2.0);
  EXPECT_EQ(offset_level({}), 0.0);
  EXPECT_DOUBLE_EQ(offset_level({-1, 1, 2, 3, -1}), 1.4826 * 2);
}

}  // namespace
