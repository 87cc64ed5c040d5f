// §12, fine detail: a scan whose curvature changes between neighbours faster than its noise
// explains is filtered with smaller neighbourhoods. The rule on its own (its inputs are two
// measured ratios), then on ground truth: a sphere with bumps a few s_d across, where the
// smaller neighbourhoods must bring the points nearer the surface, and a plain sphere and
// a noisy plane, where the rule must leave k alone.
#include <pointjet/eval.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include "pipeline/pass_runner.hpp"
#include "preset_fixtures.hpp"
#include "support/backend_cases.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace pointjet;
using pjtest::NoisyShape;

namespace {

PresetParams robust_denoise() { return preset_params<DenoiseParams>(Profile::Robust); }

TEST(FineDetailRule, LeavesKWhereNoiseExplainsTheSpread) {
  const PresetParams p = robust_denoise();
  // The spread that noise alone gives at k 25 (a plane, a sphere): 0.12 x sigma_n / s_d.
  for (const double ratio : {0.1, 0.2, 0.5, 1.0})
    EXPECT_EQ(detail::adapt_neighbors_to_detail(p, ratio, 0.12 * ratio, 25), 25) << ratio;
  // A spread well above that, but at high noise: the variance still wants k.
  EXPECT_EQ(detail::adapt_neighbors_to_detail(p, 1.0, 0.13, 25), 25);
}

TEST(FineDetailRule, ShrinksWithTheDetailAndGrowsBackWithTheNoise) {
  const PresetParams p = robust_denoise();
  int previous = 25;
  for (const double spread : {0.04, 0.06, 0.08, 0.12}) {
    const int k = detail::adapt_neighbors_to_detail(p, 0.2, spread, 25);
    EXPECT_LE(k, previous) << spread;
    EXPECT_GE(k, 13) << spread;  // never below half of k
    previous = k;
  }
  EXPECT_LT(detail::adapt_neighbors_to_detail(p, 0.2, 0.06, 25), 25);
  EXPECT_EQ(detail::adapt_neighbors_to_detail(p, 0.2, 1.0, 25), 13);
  // The same detail at more noise keeps more neighbours.
  EXPECT_GT(detail::adapt_neighbors_to_detail(p, 0.5, 0.08, 25),
            detail::adapt_neighbors_to_detail(p, 0.2, 0.08, 25));
}

// Both rules of §12's fine detail (k, the normal rounds) share one switch and one profile.
TEST(FineDetailRule, BothRulesOffWhenAskedOrOutsideTheRobustAdaptiveProfile) {
  PresetParams off_switch = robust_denoise();
  off_switch.neighbors.adapt_to_detail = false;
  PresetParams fixed_filters = robust_denoise();
  fixed_filters.filters.adaptive = false;
  for (const PresetParams& p :
       {off_switch, fixed_filters, preset_params<DenoiseParams>(Profile::Paper)}) {
    EXPECT_EQ(detail::adapt_neighbors_to_detail(p, 0.2, 0.1, 25), 25);
    EXPECT_EQ(detail::adapt_rounds_to_detail(p, 1.5, 25, 5), 5);
  }
  // The same inputs with the rules on: both act.
  EXPECT_LT(detail::adapt_neighbors_to_detail(robust_denoise(), 0.2, 0.1, 25), 25);
  EXPECT_LT(detail::adapt_rounds_to_detail(robust_denoise(), 1.5, 25, 5), 5);
  // No measure (clean data, or no curvature filter): nothing to go by.
  EXPECT_EQ(detail::adapt_neighbors_to_detail(robust_denoise(), 0.0, 0.1, 25), 25);
  EXPECT_EQ(detail::adapt_neighbors_to_detail(robust_denoise(), 0.2, 0.0, 25), 25);
}

TEST(FineDetailRounds, FewerWithTheDetailRatio) {
  const PresetParams p = robust_denoise();
  // Up to 1.12 (what smooth shapes read) the rounds stay; one fewer per 0.06 above, at
  // least 2, never more than given.
  for (const double ratio : {0.0, 0.9, 1.0, 1.12})
    EXPECT_EQ(detail::adapt_rounds_to_detail(p, ratio, 25, 5), 5) << ratio;
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, 1.18, 25, 5), 4);
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, 1.24, 25, 5), 3);
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, 1.30, 25, 5), 2);
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, 3.0, 25, 5), 2);
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, 3.0, 25, 1), 1);
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, 3.0, 25, 10), 2);
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, std::nan(""), 25, 5), 5);
  // A k grown past the preset's (the noise rule): the ratio is not calibrated there.
  EXPECT_EQ(detail::adapt_rounds_to_detail(p, 1.5, 33, 5), 5);
}

TEST(FineDetailRounds, RatioIsOneWhereNoiseExplainsTheSpread) {
  for (const double noise : {0.2, 0.5, 1.0})
    EXPECT_NEAR(detail::detail_ratio(noise, 0.12 * noise, 25), 1.0, 1e-12) << noise;
  // The noise's share falls as (25 / k)^1.75.
  EXPECT_NEAR(detail::detail_ratio(0.5, 0.06 * std::pow(25.0 / 15.0, 1.75), 15), 1.0, 1e-12);
  EXPECT_EQ(detail::detail_ratio(0.0, 0.1, 25), 0.0);
  EXPECT_EQ(detail::detail_ratio(0.5, std::nan(""), 25), 0.0);
}

class FineDetailOn : public ::testing::TestWithParam<BackendKind> {};

// Denoise with the fine-detail rule on or off (the other defaults as they are).
pjtest::DenoiseOutcome denoise_case(Backend& backend, const Shape& surface, const Points& noisy,
                                    bool adapt) {
  DenoiseParams params;
  params.neighbors.adapt_to_detail = adapt;
  return pjtest::denoise_outcome(backend, surface, noisy, params);
}

TEST_P(FineDetailOn, BumpySphereGetsSmallerNeighbourhoodsAndComesNearer) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  const auto surface = make_mesh_surface(pjtest::bumpy_sphere(0.02, 16));
  const NoisyCase c = make_sampled_case(*surface, 20000, 0.2, 7);
  const pjtest::DenoiseOutcome with = denoise_case(*backend, *surface, c.noisy, true);
  const pjtest::DenoiseOutcome without = denoise_case(*backend, *surface, c.noisy, false);
  EXPECT_EQ(without.report.k, 25);
  EXPECT_LT(with.report.k, 23);  // measured 19 (CLI, OpenCL)
  EXPECT_GE(with.report.k, 13);
  // Measured 0.0824 against 0.0863 s_d (CLI, OpenCL): at least 2% nearer.
  EXPECT_LT(with.rms, 0.98 * without.rms) << with.rms / c.sd << " vs " << without.rms / c.sd;
}

TEST_P(FineDetailOn, PlainSphereAndPlaneKeepK) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  // The detail rule's k only: the residuals' growth of it (§12) is tested on its own.
  DenoiseParams params;
  params.neighbors.adapt_to_residuals = false;
  for (const double noise : {0.2, 0.5}) {
    NoisyShape sphere(make_sphere(1.0), 20000, noise, 11);
    Cloud cloud = sphere.cloud;
    EXPECT_EQ(denoise(cloud, params, *backend).k, 25) << "sphere " << noise;
    NoisyShape plane(make_plane(1.0), 20000, noise, 11);
    cloud = plane.cloud;
    EXPECT_EQ(denoise(cloud, params, *backend).k, 25) << "plane " << noise;
  }
}

// §12, fine detail, the normal rounds: at 0.5 s_d, bumps a few s_d across read detail and
// get fewer base rounds, which must bring the points nearer the surface than the five
// rounds the parameters give; a plain sphere and a noisy plane keep the five.
TEST_P(FineDetailOn, BumpySphereGetsFewerRoundsAndComesNearer) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  const auto surface = make_mesh_surface(pjtest::bumpy_sphere(0.02, 16));
  const NoisyCase c = make_sampled_case(*surface, 20000, 0.5, 7);
  DenoiseParams params;
  params.neighbors.adapt_to_residuals = false;
  const pjtest::DenoiseOutcome with = pjtest::denoise_outcome(*backend, *surface, c.noisy, params);
  params.fixed.base_rounds = params.filters.rounds.base;
  const pjtest::DenoiseOutcome five = pjtest::denoise_outcome(*backend, *surface, c.noisy, params);
  EXPECT_EQ(five.report.base_rounds, 5);
  EXPECT_FALSE(five.report.fewer_rounds);
  EXPECT_LT(with.report.base_rounds, 5);
  EXPECT_TRUE(with.report.fewer_rounds);
  EXPECT_GE(with.report.base_rounds, 2);
  EXPECT_LT(with.rms, 0.98 * five.rms) << with.rms / c.sd << " vs " << five.rms / c.sd;
}

TEST_P(FineDetailOn, PlainSphereAndPlaneKeepTheirRounds) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  DenoiseParams params;
  params.neighbors.adapt_to_residuals = false;
  NoisyShape sphere(make_sphere(1.0), 20000, 0.5, 11);
  Cloud cloud = sphere.cloud;
  Report r = denoise(cloud, params, *backend);
  EXPECT_EQ(r.base_rounds, 5) << "sphere";
  EXPECT_FALSE(r.fewer_rounds) << "sphere";
  NoisyShape plane(make_plane(1.0), 20000, 0.5, 11);
  cloud = plane.cloud;
  r = denoise(cloud, params, *backend);
  EXPECT_EQ(r.base_rounds, 5) << "plane";
  EXPECT_FALSE(r.fewer_rounds) << "plane";
  // A clean scan runs one round (§12), which is not the fine-detail rule's doing.
  NoisyShape clean(make_sphere(1.0), 20000, 0.2, 11);
  cloud = clean.cloud;
  r = denoise(cloud, params, *backend);
  EXPECT_EQ(r.base_rounds, 1) << "clean sphere";
  EXPECT_FALSE(r.fewer_rounds) << "clean sphere";
}

INSTANTIATE_TEST_SUITE_P(Backends, FineDetailOn, pjtest::every_backend(),
                         pjtest::BackendParamName());

}  // namespace
