// The presets of SPEC 5-6 as sequences of passes, and the R9 rule that adapts the
// filter widths to the measured noise. Backend-agnostic: see pass_runner.hpp.
#include "pipeline/pass_runner.hpp"

#include <pointjet/pipeline.hpp>

#include <algorithm>

namespace pointjet {

PresetParams preset_params(Profile profile) {
  PresetParams p;
  p.jets.profile = profile;
  p.filters.profile = profile;
  return p;
}

// Below this sigma_n / s_d a pass counts as clean (docs/sweep.md).
constexpr double kCleanPassRatio = 0.3;

FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio) {
  return adapt_filters_to_noise(params, noise_ratio, noise_ratio);
}

FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio,
                                    double scan_noise_ratio) {
  if (!params.adaptive || params.profile == Profile::Paper) return params;
  FilterParams p = params;
  // R9 (docs/sweep.md): above 0.5 s_d of noise the position range widens with it. The
  // jets' own prediction error grows faster than sigma_n there (their curvature is
  // noisier), and a range narrower than that error rejects the good predictors.
  const double ratio = std::max(0.0, noise_ratio);
  p.sigma_position = params.sigma_position * std::max(1.0, std::max(ratio, scan_noise_ratio) / 0.5);
  // Feature-aware rounds: on a noisy scan (the preset's first pass measured more than
  // 0.3 s_d) every point runs base_rounds rounds in every pass: its normals need the
  // smoothing. On a clean one (smooth or enhance after denoise, a good scan) only crease
  // points run further rounds, which keeps repeated passes stable (R8). The crease angle
  // rule is ignored in noisy passes: their first-round normals are too noisy for it.
  if (ratio > kCleanPassRatio) p.crease_angle_deg = 0;
  if (scan_noise_ratio <= kCleanPassRatio) p.base_rounds = 1;
  // Low noise (the scan's first pass at or below 0.3 s_d): no further R7 rounds at all. The
  // first round's normals, predicted with the jets' curvature, are already good there, and
  // first-order rounds average organic detail away (armadillo 0.2 s_d: 0.109 -> 0.097 at
  // 100k; fandisk 0.2: 0.070 -> 0.075, still 0.87 x its best peer; docs/sweep.md).
  if (scan_noise_ratio <= kCleanPassRatio) p.normal_iterations = 1;
  return p;
}

namespace {

using detail::PassPlan;
using detail::PassRunner;

PassPlan drifting_pass() {
  PassPlan p;
  p.normals = NormalFilter::Noisy;
  p.points = PointFilter::Drifting;
  return p;
}

PassPlan non_drifting_pass(double s0 = 0) {
  PassPlan p;
  p.normals = NormalFilter::LessNoisy;
  p.points = PointFilter::NonDrifting;
  p.s0 = s0;
  return p;
}

}  // namespace

Report denoise(Cloud& cloud, const PresetParams& params, Backend& backend, const RunOptions& run) {
  detail::validate_preset(cloud, params);
  PassRunner runner(cloud, params, backend, run);
  runner.run(drifting_pass());
  runner.run(non_drifting_pass());
  return runner.finish(cloud);
}

Report smooth(Cloud& cloud, const PresetParams& params, Backend& backend, const RunOptions& run) {
  detail::validate_preset(cloud, params);
  PassRunner runner(cloud, params, backend, run);
  for (int i = 0; i < params.passes; ++i) runner.run(non_drifting_pass());
  return runner.finish(cloud);
}

Report enhance(Cloud& cloud, const PresetParams& params, Backend& backend, const RunOptions& run) {
  detail::validate_preset(cloud, params);
  PresetParams p = params;
  if (p.enhance_paper_kernels) p.filters.profile = Profile::Paper;
  if (p.enhance_robust_c > 0) p.jets.robust_c = p.enhance_robust_c;
  PassRunner runner(cloud, p, backend, run);
  const int n = params.iterations;
  // SPEC 6: s0 ramps linearly from 0 to s0_max over the passes (a single pass uses 0).
  for (int t = 0; t < n; ++t)
    runner.run(non_drifting_pass(n > 1 ? params.s0_max * double(t) / double(n - 1) : 0.0));
  return runner.finish(cloud);
}

Report compute_jets(Cloud& cloud, const PresetParams& params, Backend& backend,
                    const RunOptions& run) {
  detail::validate_preset(cloud, params);
  PassRunner runner(cloud, params, backend, run);
  PassPlan plan;
  plan.filter = params.filter_jets;
  plan.move_points = false;
  plan.normals = NormalFilter::Noisy;  // raw input: the noise-robust variant
  runner.run(plan);
  return runner.finish(cloud);
}

}  // namespace pointjet
