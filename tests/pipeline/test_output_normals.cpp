// §10 step 7, plain normals where the surface is smooth: the share of the plain output
// jet's normal per point, from the plain jet's residual energy and the linearity of the
// misfit around it. The rule on synthetic energies first (a line of misfit is a crease, a
// scatter of it is not), then on ground truth on both backends: a wavy sphere, whose
// normals must not lose, a box at three noise levels, whose creases must not lose, and the
// elephant of the shared data, whose normals must gain.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include "pipeline/output_normals.hpp"
#include "preset_fixtures.hpp"
#include "support/backend_cases.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pointjet;

namespace {

TEST(OutputNormalRule, RampsAndEnergy) {
  EXPECT_EQ(detail::falling_ramp(0.5, 0.7, 0.8), 1.0);
  EXPECT_EQ(detail::falling_ramp(0.9, 0.7, 0.8), 0.0);
  EXPECT_NEAR(detail::falling_ramp(0.75, 0.7, 0.8), 0.5, 1e-12);
  EXPECT_NEAR(detail::falling_ramp(65, 30, 100), 0.5, 1e-12);
  // §4: q = exp(-max(0, E - 1) / 0.25).
  for (const double e : {1.0, 2.5, 40.0, 300.0})
    EXPECT_NEAR(detail::energy_of_log_quality(-(e - 1) / 0.25), e, 1e-9 * e);
  EXPECT_EQ(detail::energy_of_log_quality(0.0), 1.0);
  EXPECT_TRUE(std::isinf(detail::energy_of_log_quality(-INFINITY)));  // a degenerate jet
}

TEST(OutputNormalRule, EnergiesRelativeToTheirMedian) {
  std::vector<float> e = {4, 2, INFINITY, 10, 6, 8};  // the finite ones' median: 6
  detail::relative_to_median(e);
  EXPECT_FLOAT_EQ(e[0], 4.0f / 6);
  EXPECT_FLOAT_EQ(e[3], 10.0f / 6);
  EXPECT_TRUE(std::isinf(e[2]));
  std::vector<float> floor = {1, 1, 1, 3};  // a median of the unit itself: unchanged
  detail::relative_to_median(floor);
  EXPECT_EQ(floor[3], 3.0f);
  std::vector<float> none = {INFINITY};
  detail::relative_to_median(none);
  EXPECT_TRUE(std::isinf(none[0]));
}

TEST(OutputNormalRule, BlendTurnsThePlainNormalToTheRobustSide) {
  const Vec3 robust(0, 0, 1);
  const Vec3 plain = Vec3(1, 0, -1).normalized();  // the other side: 135 degrees away
  const Vec3 half = detail::blend_normals(robust, plain, 0.5);
  EXPECT_NEAR(half.norm(), 1.0, 1e-12);
  EXPECT_GT(half.z(), 0.9);  // between (0, 0, 1) and (-1, 0, 1) / sqrt 2: 22.5 degrees
  EXPECT_NEAR(std::acos(half.z()) * 180 / M_PI, 22.5, 1e-9);
  EXPECT_EQ(detail::blend_normals(robust, plain, 0.0), robust);
  EXPECT_NEAR((detail::blend_normals(robust, plain, 1.0) + plain).norm(), 0.0, 1e-12);
}

TEST(OutputNormalRule, RejectsBadParameters) {
  const auto bad = [](auto change) {
    OutputNormalParams p;
    change(p);
    EXPECT_THROW(detail::validate_output_normals(p), InputError);
  };
  EXPECT_NO_THROW(detail::validate_output_normals(OutputNormalParams{}));
  bad([](OutputNormalParams& p) { p.smooth_energy = -1; });
  bad([](OutputNormalParams& p) { p.energy_from = 5; });  // below smooth_energy
  bad([](OutputNormalParams& p) { p.energy_to = p.energy_from; });
  bad([](OutputNormalParams& p) { p.energy_to = NAN; });
  bad([](OutputNormalParams& p) { p.linearity_to = 1.5; });
  bad([](OutputNormalParams& p) { p.linearity_from = 0.9; });
  bad([](OutputNormalParams& p) { p.line_neighbors = 2; });
  bad([](OutputNormalParams& p) { p.min_line_points = 200; });
  // Through the preset's validation too.
  Cloud cloud;
  cloud.positions = make_plane(1.0)->sample(500, 1).points;
  DenoiseParams params;
  params.output_normals.linearity_from = -0.1;
  EXPECT_THROW(denoise(cloud, params), InputError);
}

// A jittered grid of the unit square (spacing 0.01), z = 0.
Points square_grid() {
  Points p;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j)
      p.push_back(Vec3(0.01 * i + jitter(rng), 0.01 * j + jitter(rng), 0));
  return p;
}

TEST(OutputNormalShare, LineOfMisfitIsACreaseAndAScatterIsNot) {
  const Points p = square_grid();
  const OutputNormalParams params;
  // A band 3 points wide along x = 0.5 misfits at E = 50: a crease. Isolated points
  // elsewhere misfit at E = 50 too, every 7th in both directions: detail, no line.
  std::vector<float> energy(p.size(), 1.0f);
  std::vector<int> kind(p.size(), 0);  // 1: band, 2: scatter
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int gx = int(i / 100), gy = int(i % 100);
    if (std::abs(gx - 50) <= 1) {
      energy[i] = 50;
      kind[i] = 1;
    } else if (gx > 5 && gx < 35 && gy > 5 && gy < 90 && gx % 7 == 0 && gy % 7 == 0) {
      energy[i] = 50;
      kind[i] = 2;
    }
  }
  energy[0] = 5;      // within the smooth energy: plain
  energy[1] = 150;    // beyond energy_to: robust, whatever its neighbours
  energy[8050] = 20;  // a lone misfit below energy_from: no line, so plain
  const std::vector<float> w = detail::plain_normal_share(p, energy, params, 2);
  ASSERT_EQ(w.size(), p.size());
  EXPECT_EQ(w[0], 1.0f);
  EXPECT_EQ(w[1], 0.0f);
  EXPECT_EQ(w[8050], 1.0f);
  int band = 0, band_robust = 0, scatter = 0, scatter_mixed = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (kind[i] == 1 && int(i % 100) > 10 && int(i % 100) < 90) {  // away from the band's ends
      ++band;
      band_robust += w[i] == 0.0f;
    } else if (kind[i] == 2) {
      ++scatter;
      // E = 50 alone: (100 - 50) / 70 of the plain normal.
      scatter_mixed += std::abs(w[i] - 50.0f / 70.0f) < 1e-6f;
    } else if (kind[i] == 0 && i > 1 && i != 8050) {
      ASSERT_EQ(w[i], 1.0f) << i;
    }
  }
  EXPECT_EQ(band_robust, band);
  EXPECT_EQ(scatter_mixed, scatter);
  // Deterministic for any thread count.
  EXPECT_EQ(detail::plain_normal_share(p, energy, params, 1), w);
}

// A unit sphere whose radius is 1 + amplitude sin(w x) sin(w y) sin(w z) at its point
// (x, y, z): bumps of the same size everywhere (about pi / w across).
Mesh wavy_sphere(double amplitude, double w) {
  return pjtest::radial_sphere([=](double, double, const Vec3& u) {
    return 1 + amplitude * std::sin(w * u.x()) * std::sin(w * u.y()) * std::sin(w * u.z());
  });
}

class OutputNormalsOn : public ::testing::TestWithParam<BackendKind> {};

struct NormalOutcome {
  double rms = 0, p95 = 0;
  Cloud cloud;
};

NormalOutcome denoise_normals(Backend& backend, const Shape& surface, const Points& noisy,
                              bool plain) {
  DenoiseParams params;
  params.output_normals.plain_where_smooth = plain;
  NormalOutcome o;
  o.cloud.positions = noisy;
  denoise(o.cloud, params, backend);
  o.rms = pjtest::rms(point_distances(o.cloud.positions, surface));
  o.p95 = pjtest::quantile(normal_errors_deg(o.cloud.positions, o.cloud.normals, surface), 0.95);
  return o;
}

void expect_unit_frames(const Cloud& c) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_NEAR(c.normals[i].norm(), 1.0, 1e-6) << i;
    ASSERT_NEAR(c.d1[i].norm(), 1.0, 1e-6) << i;
    ASSERT_NEAR(c.d1[i].dot(c.normals[i]), 0.0, 1e-6) << i;
  }
}

// Smooth detail: bumps about 8 s_d across, where a half-plane's side often wins the
// robust fit; the rule must not make the normals worse, and it changes nothing else.
TEST_P(OutputNormalsOn, WavySphereNormalsDoNotLoseAndPositionsStay) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  const auto surface = make_mesh_surface(wavy_sphere(0.08, 14));
  const NoisyCase c = make_sampled_case(*surface, 20000, 0.5, 21);
  const NormalOutcome on = denoise_normals(*backend, *surface, c.noisy, true);
  const NormalOutcome off = denoise_normals(*backend, *surface, c.noisy, false);
  pjtest::report("wavy sphere p95 on / off", on.p95 / off.p95);
  EXPECT_EQ(on.rms, off.rms);  // the positions are the filter's
  EXPECT_LE(on.p95, off.p95) << on.p95 << " vs " << off.p95;
  expect_unit_frames(on.cloud);
}

// Creases at every noise level: at 1.0 s_d the first pass rounds the box's edges until a
// quadric fits them within the input's noise, so only an energy relative to the output's
// own scatter still sees them.
TEST_P(OutputNormalsOn, BoxCreasesKeepTheirSideAtEveryNoiseLevel) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  const auto surface = make_box(Vec3(1.0, 0.8, 0.6));
  for (const double noise : {0.2, 0.5, 1.0}) {
    const NoisyCase c = make_sampled_case(*surface, 20000, noise, 22);
    const NormalOutcome on = denoise_normals(*backend, *surface, c.noisy, true);
    const NormalOutcome off = denoise_normals(*backend, *surface, c.noisy, false);
    pjtest::report("box p95 on / off at " + std::to_string(noise), on.p95 / off.p95);
    EXPECT_EQ(on.rms, off.rms) << noise;
    EXPECT_LT(on.p95, 1.05 * off.p95) << noise << ": " << on.p95 << " vs " << off.p95;
    expect_unit_frames(on.cloud);
  }
}

// Fine organic detail, where the rule was made to help: the elephant's robust normals
// lose to a peer's (docs/peers.md), the plain ones do not.
TEST_P(OutputNormalsOn, ElephantNormalsGain) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  if (pjtest::shared_data_dir().empty()) GTEST_SKIP() << "../shared/data is absent";
  const auto surface =
      make_mesh_surface(read_mesh(pjtest::shared_data_dir() + "/meshes/refined_elephant.off"));
  const NoisyCase c = make_sampled_case(*surface, 30000, 0.5, 5);
  const NormalOutcome on = denoise_normals(*backend, *surface, c.noisy, true);
  const NormalOutcome off = denoise_normals(*backend, *surface, c.noisy, false);
  pjtest::report("refined_elephant p95 on / off", on.p95 / off.p95);
  EXPECT_LT(on.p95, 0.9 * off.p95) << on.p95 << " vs " << off.p95;
}

INSTANTIATE_TEST_SUITE_P(Backends, OutputNormalsOn, pjtest::every_backend(),
                         pjtest::BackendParamName());

}  // namespace
