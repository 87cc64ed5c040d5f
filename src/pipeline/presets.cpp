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
  if (!params.adaptive || params.profile == Profile::Paper) return params;
  FilterParams p = params;
  // R9 (docs/sweep.md): the normal range width grows with the noise. The jets' normal
  // scatter is proportional to sigma_n / s_d, and a range narrower than that scatter
  // rejects the good predictors together with the other side of a crease.
  const double ratio = std::max(0.0, noise_ratio);
  p.sigma_theta_deg = params.sigma_theta_deg * std::max(1.0, ratio / 0.5);
  // Feature-aware rounds: in a noisy pass every point runs base_rounds rounds (its normals
  // need the smoothing) and the crease angle is ignored (the first round's normals are
  // too noisy to tell a crease); in a clean pass (the second of denoise, smooth, enhance)
  // only crease points run further rounds, which keeps repeated passes stable (R8).
  if (ratio > kCleanPassRatio)
    p.crease_angle_deg = 0;
  else
    p.base_rounds = 1;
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
  PassRunner runner(cloud, p, backend, run);
  const int n = params.iterations;
  // SPEC 6: s0 ramps linearly from 0 to s0_max over the passes (a single pass uses 0).
  for (int t = 0; t < n; ++t)
    runner.run(non_drifting_pass(n > 1 ? params.s0_max * double(t) / double(n - 1) : 0.0));
  return runner.finish(cloud);
}

Report compute_jets(Cloud& cloud, const PresetParams& params, Backend& backend, const RunOptions& run) {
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
