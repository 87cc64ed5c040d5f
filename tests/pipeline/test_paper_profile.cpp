// The `paper` profile is the 2004 method read literally (§14); it must reproduce what a
// literal prototype of it showed (it is allowed to be worse than `robust`, it must be
// faithful):
// inert range terms, a quality that barely matters, repeated passes that do not help,
// enhance that roughens noisy data, and creases that are not preserved.
#include <pointjet/pipeline.hpp>

#include "preset_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace pointjet;
using pjtest::NoisyShape;

namespace {

const PresetParams kPaper = preset_params(Profile::Paper);

NoisyShape noisy_box(std::size_t n = 15000) {
  return NoisyShape(make_box(Vec3(1, 0.8, 0.6)), n, 0.5);
}

double denoised_rms(const PresetParams& p, NoisyShape s = noisy_box()) {
  denoise(s.cloud, p, *make_reference_backend({}));
  return s.rms_distance(s.cloud.positions) / s.sd;
}

}  // namespace

TEST(PaperProfile, RangeTermsAreNearlyInert) {
  // The prototype: across the suggested sigma_g values RMS moved under 4%.
  std::vector<double> rms;
  for (double g : {0.25, 1.0, 4.0}) {
    PresetParams p = kPaper;
    p.filters.paper.curvature = p.filters.paper.normal = p.filters.paper.point = g;
    rms.push_back(denoised_rms(p));
    pjtest::report("paper box 0.5 s_d: RMS / s_d with all sigma_g = " + std::to_string(g),
                   rms.back());
  }
  const auto [lo, hi] = std::minmax_element(rms.begin(), rms.end());
  pjtest::report("paper: RMS spread over sigma_g 0.25..4 (%)", 100 * (*hi / *lo - 1));
  EXPECT_LT(*hi / *lo, 1.10);
}

TEST(PaperProfile, QualityBarelyMattersAndRepeatingDoesNotHelp) {
  const double with_q = denoised_rms(kPaper);
  PresetParams no_q = kPaper;
  no_q.filters.use_quality = false;
  const double without_q = denoised_rms(no_q);
  pjtest::report("paper: RMS change with quality off (%)", 100 * (without_q / with_q - 1));
  EXPECT_LT(std::abs(without_q / with_q - 1), 0.05);

  // 2+2 passes against 1+1 (the prototype: worse). Asserted: no better than 2% of 1+1.
  NoisyShape s = noisy_box();
  auto backend = make_reference_backend({});
  denoise(s.cloud, kPaper, *backend);
  const double once = s.rms_distance(s.cloud.positions) / s.sd;
  denoise(s.cloud, kPaper, *backend);
  const double twice = s.rms_distance(s.cloud.positions) / s.sd;
  pjtest::report("paper: RMS / s_d after 1+1 passes", once);
  pjtest::report("paper: RMS / s_d after 2+2 passes", twice);
  EXPECT_GT(twice, 0.98 * once);
}

TEST(PaperProfile, CreasesAreNotPreservedAndEnhanceRoughensNoisyData) {
  // Normal p95 on the box: paper far above robust (the prototype: 26-30 degrees on fandisk).
  auto p95 = [](const PresetParams& p) {
    NoisyShape s = noisy_box();
    denoise(s.cloud, p, *make_reference_backend({}));
    return pjtest::quantile(s.normal_errors(s.cloud), 0.95);
  };
  const double paper = p95(kPaper), robust = p95(PresetParams{});
  pjtest::report("box 0.5 s_d: normal p95, paper, deg", paper);
  pjtest::report("box 0.5 s_d: normal p95, robust, deg", robust);
  EXPECT_GT(paper, 2 * robust);

  // enhance as written on noisy data: worse than the input (the prototype: fandisk 3.9x).
  NoisyShape s = noisy_box(6000);
  const double before = s.rms_distance(s.cloud.positions);
  enhance(s.cloud, preset_params<EnhanceParams>(Profile::Paper), *make_reference_backend({}));
  const double after = s.rms_distance(s.cloud.positions);
  pjtest::report("paper enhance on the noisy box: RMS after / before", after / before);
  EXPECT_GT(after, before);
}
