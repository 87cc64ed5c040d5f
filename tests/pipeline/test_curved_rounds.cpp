// §9, the further rounds' two families of predictors (curved_further, off by default): on
// a box with rounded edges at 0.5 s_d, the points of the rounded edges run the further
// rounds (their predictor spread is high), and first-order predictors flatten the rounding
// there; where the neighbours' normals bent by their jets' curvature agree better, the
// points lean to those and keep it.
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include "preset_fixtures.hpp"
#include "support/backend_cases.hpp"

#include <gtest/gtest.h>

using namespace pointjet;
using pjtest::NoisyShape;

namespace {

class CurvedFurtherRounds : public ::testing::TestWithParam<BackendKind> {};

struct Outcome {
  Report report;
  double rms = 0;
  double normal_p95 = 0;
};

Outcome denoise_rounded_box(Backend& backend, const NoisyShape& box, bool curved) {
  DenoiseParams params;
  params.filters.rounds.curved_further = curved;
  Cloud cloud = box.cloud;
  Outcome o;
  o.report = denoise(cloud, params, backend);
  o.rms = box.rms_distance(cloud.positions);
  o.normal_p95 = pjtest::quantile(box.normal_errors(cloud), 0.95);
  return o;
}

TEST_P(CurvedFurtherRounds, RoundedEdgesComeNearerThanWithFirstOrderRounds) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  const NoisyShape box(make_rounded_box(Vec3(1.0, 1.0, 1.0), 0.1), 20000, 0.5, 22);
  const Outcome bent = denoise_rounded_box(*backend, box, true);
  const Outcome flat = denoise_rounded_box(*backend, box, false);
  // Both run the further rounds: no rule took them off.
  EXPECT_EQ(bent.report.base_rounds, 5);
  EXPECT_FALSE(bent.report.fewer_rounds);
  // Measured 0.108 against 0.121 s_d, normal p95 7.25 against 7.35 degrees (both backends).
  pjtest::report("rounded box RMS (s_d), families blended", bent.rms / box.sd);
  pjtest::report("rounded box RMS (s_d), first-order", flat.rms / box.sd);
  pjtest::report("rounded box normal p95 (deg), families blended", bent.normal_p95);
  pjtest::report("rounded box normal p95 (deg), first-order", flat.normal_p95);
  EXPECT_LT(bent.rms, 0.95 * flat.rms) << bent.rms / box.sd << " vs " << flat.rms / box.sd;
  // The normals may not pay for it: within 2% of the first-order rounds' p95.
  EXPECT_LE(bent.normal_p95, 1.02 * flat.normal_p95)
      << bent.normal_p95 << " vs " << flat.normal_p95;
}

INSTANTIATE_TEST_SUITE_P(Backends, CurvedFurtherRounds, pjtest::every_backend(),
                         pjtest::BackendParamName());

}  // namespace
