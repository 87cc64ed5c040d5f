// The filters' first promise: `denoise` never returns a cloud further from the surface
// than its input, on every backend, at high noise, on shapes where that is hard: a thin
// sheet (both faces within the neighbourhood: the case sheet-aware neighbourhoods exist
// for, docs/method.md §1 "Sheets"), a sphere and a box with sharp edges.
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include "preset_fixtures.hpp"
#include "support/backend_cases.hpp"

#include <gtest/gtest.h>

using namespace pointjet;
using pjtest::NoisyShape;

namespace {

class NeverWorseOn : public ::testing::TestWithParam<BackendKind> {};

struct Case {
  const char* name;
  Vec3 box;  // a box of these sizes, or a unit sphere when zero
  double noise;
};

// Denoised RMS distance over the input's. Each case's bound says what the filter must at
// least reach; 1 is the invariant itself.
double rms_ratio(Backend& backend, const Case& c, std::size_t* separated = nullptr) {
  NoisyShape s(c.box.norm() > 0 ? make_box(c.box) : make_sphere(1.0), 20000, c.noise, 17);
  const double before = s.rms_distance(s.cloud.positions);
  const Report r = denoise(s.cloud, DenoiseParams{}, backend);
  if (separated) *separated = r.separated;
  return s.rms_distance(s.cloud.positions) / before;
}

// A 1 x 1 x 0.03 slab at 20,000 points: s_d ~ 0.01, so the faces lie 3 s_d apart and every
// plain 25-neighbourhood reaches the other face.
const Case kThinSheet{"thin sheet", Vec3(1.0, 1.0, 0.03), 0.7};
// Faces 1.5 s_d apart at low noise: the nearest half of a neighbourhood mixes them, and
// only the plane of all candidates separates them (docs/method.md §1, step 2).
const Case kThinnerSheet{"thinner sheet", Vec3(1.0, 1.0, 0.015), 0.2};
const Case kSphere{"sphere", Vec3(0, 0, 0), 1.0};
const Case kBox{"box", Vec3(1.0, 1.0, 1.0), 1.0};

TEST_P(NeverWorseOn, ThinSheetAtHighNoise) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  std::size_t separated = 0;
  const double ratio = rms_ratio(*backend, kThinSheet, &separated);
  EXPECT_LT(ratio, 1.0) << kThinSheet.name;
  // Most of the slab keeps its neighbourhoods on one face.
  EXPECT_GT(separated, 20000u / 2);
}

TEST_P(NeverWorseOn, ThinnerSheetAtLowNoise) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  // Measured 0.79; with the nearest half's plane alone the faces blend, 3.06.
  EXPECT_LT(rms_ratio(*backend, kThinnerSheet), 1.0) << kThinnerSheet.name;
}

TEST_P(NeverWorseOn, SphereAndBoxAtHighNoise) {
  PJ_BACKEND_OR_SKIP(backend, GetParam());
  for (const Case& c : {kSphere, kBox}) EXPECT_LT(rms_ratio(*backend, c), 1.0) << c.name;
}

TEST(NeverWorse, PlainNeighbourhoodsBlendTheThinSheet) {
  // The same slab with plain neighbourhoods: the test case must be one where blending
  // happens (at least a third of the rows mix the faces), or the test above proves nothing.
  NoisyShape s(make_box(kThinSheet.box), 20000, kThinSheet.noise, 17);
  const NeighborTable t = build_neighbors(s.cloud.positions, 25);
  std::size_t mixed = 0;
  for (std::size_t i = 0; i < t.n; ++i) {
    const bool top = s.cloud.positions[i].z() > 0;
    for (int m = 1; m < t.k; ++m)
      if ((s.cloud.positions[std::size_t(t.row(i)[m])].z() > 0) != top) {
        ++mixed;
        break;
      }
  }
  EXPECT_GT(mixed, t.n / 3);
}

INSTANTIATE_TEST_SUITE_P(Backends, NeverWorseOn, pjtest::every_backend(),
                         pjtest::BackendParamName());

}  // namespace
