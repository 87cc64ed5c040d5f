// §12, residual coherence: where denoise's residuals are more coherent than white noise,
// it runs again with smaller neighbourhoods. The statistic on residuals whose make-up is
// known (white noise, white noise plus a smooth bias, exact copies), the rule on its own,
// then on ground truth: a sparse sphere with bumps finer than its neighbourhoods, where
// the rule must bring the points nearer the surface; sparse CAD meshes at 0.4 s_d, where
// denoise must not end further from the surface than its input; and a plain sphere and
// plane, whose residuals must read white.
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include "pipeline/pass_runner.hpp"
#include "pipeline/residual_coherence.hpp"
#include "preset_fixtures.hpp"
#include "support/backend_cases.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <tuple>

using namespace pointjet;
using pjtest::NoisyShape;

namespace {

// Points of the unit square in z = 0 (the outputs), their normals +z, and inputs offset
// along z by Gaussian noise of sigma plus bias(x).
struct PlaneResiduals {
  Points input, output, normals;
};

template <class Bias>
PlaneResiduals plane_residuals(std::size_t n, double sigma, Bias bias, unsigned seed = 5) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, sigma);
  PlaneResiduals r;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 f(u(rng), u(rng), 0.0);
    r.output.push_back(f);
    r.normals.push_back(Vec3::UnitZ());
    r.input.push_back(f + Vec3(0, 0, g(rng) + bias(f.x())));
  }
  return r;
}

double coherence(const PlaneResiduals& r) {
  return detail::residual_coherence(r.input, r.output, r.normals, 2);
}

constexpr std::size_t kPoints = 20000;  // s_d ~ 0.007 on the unit square
constexpr double kSigma = 0.002;

TEST(ResidualCoherence, WhiteResidualsReadOne) {
  const double c = coherence(plane_residuals(kPoints, kSigma, [](double) { return 0.0; }));
  EXPECT_GT(c, 0.9);
  EXPECT_LT(c, 1.1);
}

TEST(ResidualCoherence, ASmoothBiasAddsItsVarianceOverTheNoise) {
  // A bias of amplitude sigma and wavelength 0.2 (about 30 s_d): variance sigma^2 / 2, the
  // same at neighbouring points. C = (sigma^2 + sigma^2 / 2) / sigma^2 = 1.5.
  const double c = coherence(plane_residuals(
      kPoints, kSigma, [](double x) { return kSigma * std::sin(2 * M_PI * x / 0.2); }));
  EXPECT_GT(c, 1.35);
  EXPECT_LT(c, 1.65);
}

TEST(ResidualCoherence, NormalOrientationDoesNotMatter) {
  PlaneResiduals r = plane_residuals(kPoints, kSigma, [](double) { return 0.0; });
  const double before = coherence(r);
  for (std::size_t i = 0; i < r.normals.size(); i += 3) r.normals[i] = -r.normals[i];
  EXPECT_NEAR(coherence(r), before, 0.02 * before);
}

TEST(ResidualCoherence, ExactCopiesAreNoPartners) {
  // Every point twice: a copy shares its point's residual, and as a partner it would make
  // the white part vanish (C without bound).
  PlaneResiduals r = plane_residuals(kPoints / 2, kSigma, [](double) { return 0.0; });
  const PlaneResiduals once = r;
  r.input.insert(r.input.end(), once.input.begin(), once.input.end());
  r.output.insert(r.output.end(), once.output.begin(), once.output.end());
  r.normals.insert(r.normals.end(), once.normals.begin(), once.normals.end());
  const double c = coherence(r);
  EXPECT_GT(c, 0.85);
  EXPECT_LT(c, 1.15);
}

TEST(ResidualCoherence, NoEvidenceReadsZero) {
  const PlaneResiduals few = plane_residuals(9, kSigma, [](double) { return 0.0; });
  EXPECT_EQ(coherence(few), 0.0);
  PlaneResiduals none = plane_residuals(1000, kSigma, [](double) { return 0.0; });
  none.input = none.output;  // every residual 0
  EXPECT_EQ(coherence(none), 0.0);
}

TEST(ResidualRule, KeepsKWhileTheResidualsAreWhite) {
  for (const double c : {0.0, 0.5, 0.95, 1.0})
    EXPECT_EQ(detail::shrink_for_residuals(25, 25, c, 0.3), 25);
  EXPECT_EQ(detail::shrink_for_residuals(25, 25, NAN, 0.3), 25);
  // At 1.0 s_d of noise the limit is 1.1: the filter's wider ranges leave each point less
  // say in its own output.
  EXPECT_DOUBLE_EQ(detail::residual_coherence_limit(1.0), 1.1);
  EXPECT_EQ(detail::shrink_for_residuals(35, 25, 1.09, 1.0), 35);
  EXPECT_LT(detail::shrink_for_residuals(35, 25, 1.11, 1.0), 35);
}

TEST(ResidualRule, ShrinksByStepsOfTheCoherenceDownToHalfThePresetK) {
  EXPECT_EQ(detail::shrink_for_residuals(25, 25, 1.05, 0.3), 20);  // one step of 0.8
  EXPECT_EQ(detail::shrink_for_residuals(25, 25, 1.15, 0.3), 16);  // two
  EXPECT_EQ(detail::shrink_for_residuals(34, 25, 1.5, 0.4), 13);   // 34 x 0.8^5 = 11: the floor
  EXPECT_EQ(detail::shrink_for_residuals(13, 25, 1.5, 0.4), 13);   // at the floor already
  EXPECT_EQ(detail::shrink_for_residuals(14, 25, 1.01, 0.4), 13);  // always below k
}

TEST(ResidualCoherence, MeasuredFlagsRestrictThePointsRead) {
  // The left half white, the right half with a bias of five times the noise along x:
  // measured alone, each half reads as its own make-up; flags of the wrong size read 0.
  const PlaneResiduals r = plane_residuals(
      2 * kPoints, kSigma, [](double x) { return x > 0.5 ? 5 * kSigma * std::sin(40 * x) : 0.0; });
  std::vector<double> residual(r.input.size());
  std::vector<Eigen::Vector3f> normals(r.input.size(), Eigen::Vector3f::UnitZ());
  std::vector<std::uint8_t> left(r.input.size()), right(r.input.size());
  for (std::size_t i = 0; i < r.input.size(); ++i) {
    residual[i] = r.input[i].z() - r.output[i].z();
    left[i] = r.output[i].x() < 0.45;
    right[i] = r.output[i].x() > 0.55;
  }
  auto never = [](std::size_t, std::size_t) { return false; };
  const double white = detail::residual_coherence(r.output, normals, residual, never, 2, {}, left);
  const double biased =
      detail::residual_coherence(r.output, normals, residual, never, 2, {}, right);
  EXPECT_GT(white, 0.9);
  EXPECT_LT(white, 1.1);
  EXPECT_GT(biased, 3.0);  // 1 + 12.5 expected for a sine of amplitude 5 sigma, partly resolved
  const std::vector<std::uint8_t> wrong(10, 1);
  EXPECT_EQ(detail::residual_coherence(r.output, normals, residual, never, 2, {}, wrong), 0.0);
}

TEST(ResidualRule, GrowsWhileTheResidualsStayAsWhiteAsPredicted) {
  EXPECT_EQ(detail::grown_k(25), 35);
  EXPECT_EQ(detail::grown_k(33), 46);
  // White at 25 reading 0.87: 35 predicts 1 - 0.13 x 25 / 35 = 0.907; kept up to
  // 1 - 0.82 x 0.0929 = 0.924.
  EXPECT_TRUE(detail::keeps_white(25, 0.87, 35, 0.907));
  EXPECT_TRUE(detail::keeps_white(25, 0.87, 35, 0.92));
  EXPECT_FALSE(detail::keeps_white(25, 0.87, 35, 0.93));
  // Not white, or not measured, at either k: no growth.
  EXPECT_FALSE(detail::keeps_white(25, 1.0, 35, 0.9));
  EXPECT_FALSE(detail::keeps_white(25, 0.9, 35, 1.0));
  EXPECT_FALSE(detail::keeps_white(25, 0.0, 35, 0.9));
  EXPECT_FALSE(detail::keeps_white(25, 0.9, 35, 0.0));
  EXPECT_FALSE(detail::keeps_white(25, NAN, 35, 0.9));
  EXPECT_FALSE(detail::keeps_white(25, 0.9, 25, 0.9));  // not larger
  // More opposed than an average over 25 leaves white residuals (the merged bunny: 0.59).
  EXPECT_TRUE(detail::may_grow(25, 0.81));
  EXPECT_FALSE(detail::may_grow(25, 0.79));
  EXPECT_FALSE(detail::keeps_white(25, 0.59, 35, 0.65));
  EXPECT_TRUE(detail::may_grow(50, 0.91));
  EXPECT_FALSE(detail::may_grow(50, 0.89));
}

TEST(ResidualRule, GrowthTrialSampleIsPatchesOfTheScanAtItsDensity) {
  // 300,000 points of a plane (beyond the whole-scan trial): 8 patches of 8,000 nearest
  // points, each point once, half of each patch measured, inner points only.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Points plane(300000);
  for (Vec3& p : plane) p = Vec3(u(rng), u(rng), 0.0);
  const detail::GrowthTrialSample s = detail::growth_trial_sample(plane);
  ASSERT_EQ(s.points.size(), s.measured.size());
  EXPECT_GT(s.points.size(), std::size_t(40000));
  EXPECT_LE(s.points.size(), std::size_t(64000));
  std::size_t measured = 0;
  for (const std::uint8_t m : s.measured) measured += m;
  EXPECT_GE(measured, std::size_t(4) * s.points.size() / 10);
  EXPECT_LE(measured, std::size_t(8 * 4000));  // patches may overlap: fewer points, not more
  // Every sample point is a scan point, each once: the patches keep the scan's density.
  auto lex = [](const Vec3& a, const Vec3& b) {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  };
  Points sorted = plane, sampled = s.points;
  std::sort(sorted.begin(), sorted.end(), lex);
  std::sort(sampled.begin(), sampled.end(), lex);
  std::size_t found = 0;
  for (const Vec3& p : sampled) found += std::binary_search(sorted.begin(), sorted.end(), p, lex);
  EXPECT_EQ(found, s.points.size());
  EXPECT_EQ(std::adjacent_find(sampled.begin(), sampled.end()), sampled.end());
}

class ResidualRuleOn : public ::testing::TestWithParam<BackendKind> {};

// Denoise with the residual rule on or off (the other defaults as they are).
pjtest::DenoiseOutcome denoise_case(Backend& backend, const Shape& surface, const Points& noisy,
                                    bool adapt) {
  DenoiseParams params;
  params.neighbors.adapt_to_residuals = adapt;
  return pjtest::denoise_outcome(backend, surface, noisy, params);
}

TEST_P(ResidualRuleOn, SparseBumpySphereGetsSmallerNeighbourhoodsAndComesNearer) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  // Bumps about 0.26 across at 10,000 points (s_d ~ 0.035): 7 s_d, fewer than a
  // neighbourhood of 25 spans.
  const auto surface = make_mesh_surface(pjtest::bumpy_sphere(0.03, 24));
  const NoisyCase c = make_sampled_case(*surface, 10000, 0.4, 7);
  const pjtest::DenoiseOutcome with = denoise_case(*backend, *surface, c.noisy, true);
  const pjtest::DenoiseOutcome without = denoise_case(*backend, *surface, c.noisy, false);
  EXPECT_EQ(without.report.residual_coherence, 0.0);  // off: not measured
  EXPECT_EQ(with.report.k_before_residuals, without.report.k);
  EXPECT_LE(with.report.k, 16);  // measured 13 (CLI, OpenCL), from 22
  EXPECT_LE(with.report.residual_coherence, 1.0);
  // Measured 0.2629 against 0.2973 s_d (CLI, OpenCL): at least 6% nearer.
  EXPECT_LT(with.rms, 0.94 * without.rms) << with.rms / c.sd << " vs " << without.rms / c.sd;
}

TEST_P(ResidualRuleOn, PlainSphereAndPlaneReadWhite) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  for (const double noise : {0.2, 1.0}) {  // the limit's two regimes (1 and 1.1)
    NoisyShape sphere(make_sphere(1.0), 10000, noise, 11);
    const Report r = denoise(sphere.cloud, DenoiseParams{}, *backend);
    EXPECT_GT(r.residual_coherence, 0.7) << "sphere " << noise;
    EXPECT_LE(r.residual_coherence, detail::residual_coherence_limit(r.noise_ratio))
        << "sphere " << noise;
    EXPECT_GE(r.k, r.k_before_residuals) << "sphere " << noise;  // never smaller
    NoisyShape plane(make_plane(1.0), 10000, noise, 11);
    const Report p = denoise(plane.cloud, DenoiseParams{}, *backend);
    EXPECT_LE(p.residual_coherence, detail::residual_coherence_limit(p.noise_ratio))
        << "plane " << noise;
    EXPECT_GE(p.k, p.k_before_residuals) << "plane " << noise;
  }
}

TEST_P(ResidualRuleOn, SmoothShapesGrowTheirNeighbourhoodsAndComeNearer) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  // 20,000 points at 0.2 s_d: the residuals stay white at k 35 and 49, and the larger
  // averages come nearer the surface. Measured (CLI, OpenCL, seed 11): sphere 0.0590 ->
  // 0.0417 s_d, the box with its sharp edges 0.0698 -> 0.0627 (docs/sweep.md, "Growing k",
  // has more shapes).
  for (const char* name : {"sphere", "box"}) {
    const auto surface = make_shape(name);
    const NoisyCase c = make_sampled_case(*surface, 20000, 0.2, 11);
    const pjtest::DenoiseOutcome with = denoise_case(*backend, *surface, c.noisy, true);
    const pjtest::DenoiseOutcome without = denoise_case(*backend, *surface, c.noisy, false);
    EXPECT_GT(with.report.k, with.report.k_before_residuals) << name;
    EXPECT_LE(with.report.k, 2 * with.report.k_before_residuals) << name;  // two steps of 1.4
    EXPECT_LT(with.rms, 0.93 * without.rms)
        << name << ": " << with.rms / c.sd << " vs " << without.rms / c.sd;
  }
}

TEST_P(ResidualRuleOn, SparseCadMeshesEndNearerThanTheirInput) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  if (pjtest::shared_data_dir().empty()) GTEST_SKIP() << "../shared/data is absent";
  // 5,000 points at 0.4 s_d: the misfit of surfaces this under-resolved reads as noise, and
  // without the rule cheese and boeing ended at 0.4429 and 0.3757 s_d against inputs of
  // 0.3641 and 0.3442 (docs/sweep.md, "Residuals and the size of k").
  for (const char* name : {"cheese", "boeing", "fandisk", "turbine"}) {
    const Mesh mesh = read_mesh(pjtest::shared_data_dir() + "/meshes/" + name + ".off");
    const auto surface = make_mesh_surface(mesh);
    const NoisyCase c = make_sampled_case(*surface, 5000, 0.4, 77);
    const double before = pjtest::rms(point_distances(c.noisy, *surface));
    const pjtest::DenoiseOutcome with = denoise_case(*backend, *surface, c.noisy, true);
    EXPECT_LT(with.rms, before) << name << ": " << with.rms / c.sd << " vs " << before / c.sd;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ResidualRuleOn, pjtest::every_backend(),
                         pjtest::BackendParamName());

}  // namespace
