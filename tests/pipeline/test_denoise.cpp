// The `denoise` preset of the robust profile against ground truth, on every backend:
// RMS drop on a sphere, feature preservation on a cube, quality / curvature-filter
// ablations; and (reference) cancellation and errors that leave the input untouched.
#include <pointjet/errors.hpp>
#include <pointjet/pipeline.hpp>

#include "preset_fixtures.hpp"
#include "support/backend_cases.hpp"

#include <gtest/gtest.h>

using namespace pointjet;
using pjtest::NoisyShape;

namespace {

// The truths every backend must meet (ground truth, not agreement with the other path:
// float against double changes the result by far less than these margins).
constexpr double kSphereRmsDrop = 3.0;          // RMS before / after, at least
constexpr double kNoiseRatioTolerance = 0.1;    // measured sigma_n / s_d against 0.5
constexpr double kInfluenceGain = 2.0;          // crease / side normal p95 without / with ranges
constexpr double kFacePriceFactor = 1.5;        // face p95 with ranges < this x without
constexpr double kAblationDenoiseFactor = 0.5;  // every ablation at least halves the RMS

Report run_denoise(Backend& backend, Cloud& cloud, const PresetParams& params = {}) {
  return denoise(cloud, params, backend);
}

Report run_denoise(Cloud& cloud, const PresetParams& params = {}) {
  auto backend = make_reference_backend({});
  return denoise(cloud, params, *backend);
}

class DenoiseOn : public ::testing::TestWithParam<BackendKind> {};

// Normal errors near the edges of a unit cube after denoise, in degrees.
struct EdgeErrors {
  double crease_p95 =
      0;  // within 2 s_d of an edge (not of a corner): angle to the nearer of its two faces
  double side_p95 = 0;  // 1-2 s_d from an edge: angle to the closest face (pointjet::evaluate)
  double face_p95 = 0;  // farther than 2 s_d from every edge (pointjet::evaluate)
};

// Exactly at a crease the surface normal is undefined, and within the noise (0.5 s_d)
// of it the closest face is a coin toss, so the error there is measured against the
// nearer of the two faces that meet at the edge: a blended normal (the rounded edge of
// a filter without influence terms) is ~45 degrees off both, a preserved crease ~0.
// Farther out, 1-2 s_d, the closest face is well defined and pointjet::evaluate's error is used.
EdgeErrors edge_errors(Backend& backend, const PresetParams& params) {
  NoisyShape s(make_box(Vec3(1, 1, 1)), 30000, 0.5);
  run_denoise(backend, s.cloud, params);
  const std::vector<double> err = s.normal_errors(s.cloud);
  std::vector<double> crease, side, face;
  for (std::size_t i = 0; i < err.size(); ++i) {
    const Vec3& p = s.cloud.positions[i];
    const double d = pjtest::distance_to_box_edge(p, Vec3(0.5, 0.5, 0.5)) / s.sd;
    const double corner = (Vec3(0.5, 0.5, 0.5) - p.cwiseAbs()).cwiseAbs().maxCoeff() / s.sd;
    if (d < 2 && corner < 2) continue;  // near a corner: three faces, left out
    if (d >= 2) {
      face.push_back(err[i]);
      continue;
    }
    if (d >= 1) side.push_back(err[i]);
    // The two faces of the nearest edge: the axes of the two smallest h - |p_a|.
    int ax[3] = {0, 1, 2};
    std::sort(ax, ax + 3,
              [&](int a, int b) { return 0.5 - std::abs(p[a]) < 0.5 - std::abs(p[b]); });
    double best = 90;
    for (int f = 0; f < 2; ++f)
      best = std::min(best,
                      std::acos(std::min(1.0, std::abs(s.cloud.normals[i][ax[f]]))) * 180 / M_PI);
    crease.push_back(best);
  }
  EdgeErrors e;
  e.crease_p95 = pjtest::quantile(crease, 0.95);
  e.side_p95 = pjtest::quantile(side, 0.95);
  e.face_p95 = pjtest::quantile(face, 0.95);
  return e;
}

}  // namespace

TEST_P(DenoiseOn, SphereRmsDropsAtLeast3x) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  NoisyShape s(make_sphere(1.0), 30000, 0.5);
  const double before = s.rms_distance(s.cloud.positions);
  const Report r = run_denoise(*backend, s.cloud);
  const double after = s.rms_distance(s.cloud.positions);
  const std::string b = pjtest::backend_name(GetParam());
  pjtest::report(b + " sphere 0.5 s_d: RMS drop (x)", before / after);
  pjtest::report(b + " sphere 0.5 s_d: measured sigma_n / s_d", r.noise_ratio);
  EXPECT_GE(before / after, kSphereRmsDrop);
  EXPECT_EQ(r.passes, 2);
  EXPECT_EQ(s.cloud.normals.size(), s.cloud.size());
  EXPECT_EQ(s.cloud.quality.size(), s.cloud.size());
  // §2: the noise estimate of the first pass reads the true noise level.
  EXPECT_NEAR(r.noise_ratio, 0.5, kNoiseRatioTolerance);
}

TEST_P(DenoiseOn, CubeEdgeNormalsAtLeast2xBetterThanWithoutInfluenceTerms) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  const EdgeErrors on = edge_errors(*backend, PresetParams{});
  PresetParams off;  // sigma_g -> infinity: every range term is 1
  off.filters.adaptive = false;
  off.filters.robust.theta_deg = 1e9;
  off.filters.robust.theta_point_deg = 1e9;
  off.filters.robust.position = 1e9;
  off.filters.robust.position_normal = 1e9;
  off.filters.robust.curvature = 1e9;
  const EdgeErrors without = edge_errors(*backend, off);
  const std::string b = pjtest::backend_name(GetParam());
  pjtest::report(b + " cube 0.5 s_d: crease normal p95 (deg), with / without ranges",
                 on.crease_p95 / without.crease_p95);
  pjtest::report(b + " cube 0.5 s_d: 1-2 s_d normal p95 (deg), with / without ranges",
                 on.side_p95 / without.side_p95);
  pjtest::report(b + " cube 0.5 s_d: face normal p95 (deg), with / without ranges",
                 on.face_p95 / without.face_p95);
  EXPECT_LE(kInfluenceGain * on.crease_p95, without.crease_p95);
  EXPECT_LE(kInfluenceGain * on.side_p95, without.side_p95);
  // The price on the faces is small: without the ranges they are averaged a little more.
  EXPECT_LT(on.face_p95, kFacePriceFactor * without.face_p95);
}

TEST_P(DenoiseOn, QualityAndCurvatureFilterAblationsStillDenoise) {
  // Each variant (q_j off, curvature filter off) still denoises a box (creases) and a
  // torus (curved). What each brings is measured in docs/sweep.md, not here.
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  for (const char* name : {"box", "torus"}) {
    auto make = [&] {
      return std::string(name) == "box" ? make_box(Vec3(1, 0.8, 0.6)) : make_torus(0.5, 0.2);
    };
    auto expect_denoises = [&](const PresetParams& p) {
      NoisyShape s(make(), 20000, 0.5);
      const double before = s.rms_distance(s.cloud.positions);
      run_denoise(*backend, s.cloud, p);
      const double after = s.rms_distance(s.cloud.positions);
      EXPECT_LT(after, kAblationDenoiseFactor * before) << name;
    };
    // At the preset's k: the ablations are of the filters, and §12's growth of k (a run
    // per step) would only add time here.
    PresetParams at_k;
    at_k.neighbors.adapt_to_residuals = false;
    PresetParams no_q = at_k, no_curv = at_k;
    no_q.filters.use_quality = false;
    no_curv.filters.filter_curvature = false;
    expect_denoises(at_k);
    expect_denoises(no_q);
    expect_denoises(no_curv);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, DenoiseOn, pjtest::every_backend(), pjtest::BackendParamName());

TEST(Denoise, CancellingThrowsAndLeavesTheInputUntouched) {
  NoisyShape s(make_sphere(1.0), 30000, 0.5);
  const Cloud original = s.cloud;
  int calls = 0;
  BackendOptions options;
  options.kind = BackendKind::Reference;
  options.run.progress = [&](std::string_view stage, double) {
    // Let the first pass start its normal rounds, then stop.
    if (stage == "normals" && ++calls == 3) {
      return false;
    }
    return true;
  };
  auto backend = make_reference_backend(options);
  EXPECT_THROW(denoise(s.cloud, PresetParams{}, *backend, options.run), Cancelled);
  ASSERT_EQ(s.cloud.positions, original.positions);
  EXPECT_TRUE(s.cloud.normals.empty());
  EXPECT_TRUE(s.cloud.quality.empty());
}

TEST(Denoise, BadInputThrowsAndLeavesTheCloudUntouched) {
  Cloud tiny;
  tiny.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const Cloud original = tiny;
  EXPECT_THROW(run_denoise(tiny), InputError);
  EXPECT_EQ(tiny.positions, original.positions);
  NoisyShape s(make_sphere(1.0), 2000, 0.5);
  s.cloud.positions[17].x() = std::nan("");
  const Points with_nan = s.cloud.positions;
  try {
    run_denoise(s.cloud);
    ADD_FAILURE() << "no error for a NaN coordinate";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("17"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(s.cloud.normals.empty());
  SmoothParams bad;
  bad.passes = 0;
  EXPECT_THROW(smooth(s.cloud, bad, *make_reference_backend({})), InputError);
  EnhanceParams no_passes;
  no_passes.iterations = 0;
  EXPECT_THROW(enhance(s.cloud, no_passes, *make_reference_backend({})), InputError);
  EXPECT_TRUE(s.cloud.normals.empty());
}
