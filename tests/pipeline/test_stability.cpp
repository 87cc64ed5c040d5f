// Repeated passes (§10) and shock formation control (§11), on every backend: `smooth`
// must converge on a denoised sphere, `enhance` must sharpen a rounded box without
// roughening its faces.
#include <pointjet/pipeline.hpp>

#include "preset_fixtures.hpp"
#include "support/backend_cases.hpp"

#include <gtest/gtest.h>

using namespace pointjet;
using pjtest::NoisyShape;

namespace {

// §10: 20 further passes keep the RMS within 6% of its best: no runaway. The slow creep
// itself moves with unrelated changes: 20 passes measured 1.0485 x the best with one
// plane in the sheet test, 1.0504 with the plane of all candidates (docs/method.md §1),
// 1.0527 with sheets off in the smooth passes.
constexpr double kStabilityFactor = 1.06;
// §11: enhance brings a rounded box at least 30% closer to the sharp one (its mean
// distance), and leaves its faces no rougher.
constexpr double kSharpeningFactor = 0.7;

class PresetsOn : public ::testing::TestWithParam<BackendKind> {};

double radial_rms(const Points& pts) {
  std::vector<double> d;
  for (const Vec3& p : pts) d.push_back(p.norm() - 1.0);
  return pjtest::rms(d);
}

}  // namespace

TEST_P(PresetsOn, TwentySmoothPassesKeepADenoisedSphereWithin6PercentOfItsBest) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  NoisyShape s(make_sphere(1.0), 10000, 0.5);
  // The start at the preset's k, as the smooth passes run: a denoise whose residuals grew
  // k (§12) starts them from a result their k 25 cannot hold (20 passes then measured
  // 1.081 x a lower best), which is not what this test is about.
  PresetParams start;
  start.neighbors.adapt_to_residuals = false;
  denoise(s.cloud, start, *backend);
  const double denoised = radial_rms(s.cloud.positions);
  double best = denoised, last = denoised;
  SmoothParams five;
  five.passes = 5;
  for (int k = 5; k <= 20; k += 5) {
    smooth(s.cloud, five, *backend);
    last = radial_rms(s.cloud.positions);
    best = std::min(best, last);
  }
  pjtest::report(std::string(pjtest::backend_name(GetParam())) +
                     " sphere radial RMS after 20 smooth passes / best",
                 last / best);
  EXPECT_LE(last, kStabilityFactor * best);
}

TEST_P(PresetsOn, EnhanceSharpensARoundedBoxAndKeepsItsFacesFlat) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  // A unit box whose edges are rounded with radius 3 s_d, light noise (0.1 s_d) so that
  // the faces' RMS is measurable. Faces: points farther than r + 2 s_d from every edge.
  const std::size_t n = 8000;
  const double sd0 =
      sampling_distance(build_neighbors(make_box(Vec3(1, 1, 1))->sample(n, 1).points, 25));
  const double radius = 3 * sd0;
  NoisyShape s(make_rounded_box(Vec3(1, 1, 1), radius), n, 0.1);
  auto sharp = make_box(Vec3(1, 1, 1));
  // The mean distance to the sharp box, and the faces' RMS distance to their planes.
  struct Measure {
    double mean, face_rms;
  };
  auto measure = [&] {
    std::vector<double> all, face;
    for (const Vec3& p : s.cloud.positions) {
      all.push_back(sharp->distance(p));
      if (pjtest::distance_to_box_edge(p, Vec3(0.5, 0.5, 0.5)) > radius + 2 * s.sd)
        face.push_back((Vec3(0.5, 0.5, 0.5) - p.cwiseAbs()).cwiseAbs().minCoeff());
    }
    return Measure{pjtest::mean(all), pjtest::rms(face)};
  };
  const Measure m_before = measure();
  const Report r = enhance(s.cloud, EnhanceParams{}, *backend);
  const Measure m_after = measure();
  const double before = m_before.mean, after = m_after.mean;
  const double face_before = m_before.face_rms, face_after = m_after.face_rms;
  const std::string b = pjtest::backend_name(GetParam());
  pjtest::report(b + " rounded box (r = 3 s_d): mean distance to the sharp box, after / before",
                 after / before);
  pjtest::report(b + " rounded box: face RMS, after / before", face_after / face_before);
  EXPECT_EQ(r.passes, EnhanceParams{}.iterations);
  EXPECT_LE(after, kSharpeningFactor * before);
  EXPECT_LE(face_after, face_before);
}

INSTANTIATE_TEST_SUITE_P(Backends, PresetsOn, pjtest::every_backend(), pjtest::BackendParamName());
