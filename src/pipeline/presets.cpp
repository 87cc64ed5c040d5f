// The presets of §10-§11 as sequences of passes, and the §12 rule that adapts the
// filter widths to the measured noise. Backend-agnostic: see pass_runner.hpp.
#include "pipeline/pass_runner.hpp"

#include <pointjet/pipeline.hpp>

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cmath>

namespace pointjet {

// Below this sigma_n / s_d a pass counts as clean (docs/sweep.md).
constexpr double kCleanPassRatio = 0.3;

FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio) {
  return adapt_filters_to_noise(params, noise_ratio, noise_ratio);
}

FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio,
                                    double scan_noise_ratio) {
  if (!params.adaptive || params.profile == Profile::Paper) return params;
  FilterParams p = params;
  // §12 (docs/sweep.md): above 0.5 s_d of noise the position range widens with it. The
  // jets' own prediction error grows faster than sigma_n there (their curvature is
  // noisier), and a range narrower than that error rejects the good predictors.
  const double ratio = std::max(0.0, noise_ratio);
  p.robust.position =
      params.robust.position * std::max(1.0, std::max(ratio, scan_noise_ratio) / 0.5);
  // Feature-aware rounds: on a noisy scan (the preset's first pass measured more than
  // 0.3 s_d) every point runs base_rounds rounds in every pass: its normals need the
  // smoothing. On a clean one (smooth or enhance after denoise, a good scan) only crease
  // points run further rounds, which keeps repeated passes stable (§10).
  if (scan_noise_ratio <= kCleanPassRatio) p.rounds.base = 1;
  // Low noise (the scan's first pass at or below 0.3 s_d): no further §9 rounds at all. The
  // first round's normals, predicted with the jets' curvature, are already good there, and
  // first-order rounds average organic detail away (docs/sweep.md, "Accuracy round").
  if (scan_noise_ratio <= kCleanPassRatio) p.rounds.iterations = 1;
  return p;
}

namespace {

using detail::PassPlan;
using detail::PassRunner;

// The first pass of denoise, on the raw scan.
PassPlan drifting_pass() {
  PassPlan p;
  p.normals = NormalFilter::Noisy;
  p.points = PointFilter::Drifting;
  p.adapt_to_detail = true;
  return p;
}

PassPlan non_drifting_pass(double s0 = 0) {
  PassPlan p;
  p.normals = NormalFilter::LessNoisy;
  p.points = PointFilter::NonDrifting;
  p.s0 = s0;
  return p;
}

// The last pass of denoise and smooth: its jets are fitted again on its output (§10).
// Enhance keeps the filtered jets: its creases are made by them (§11).
PassPlan output_pass(PassPlan p) {
  p.refit_outputs = true;
  return p;
}

}  // namespace

Report denoise(const PointsView& points, Cloud& out, const DenoiseParams& params, Backend& backend,
               const RunOptions& run) {
  detail::validate_preset(points, params);
  PassRunner runner(points, params, backend, run);
  runner.run(drifting_pass());
  runner.run(output_pass(non_drifting_pass()));
  return runner.finish(out);
}

Report smooth(const PointsView& points, Cloud& out, const SmoothParams& params, Backend& backend,
              const RunOptions& run) {
  detail::validate_preset(points, params);
  if (params.passes < 1) throw InputError("passes must be at least 1");
  PassRunner runner(points, params, backend, run);
  for (int i = 0; i < params.passes; ++i)
    runner.run(i + 1 < params.passes ? non_drifting_pass() : output_pass(non_drifting_pass()));
  return runner.finish(out);
}

Report enhance(const PointsView& points, Cloud& out, const EnhanceParams& params, Backend& backend,
               const RunOptions& run) {
  detail::validate_preset(points, params);
  if (params.iterations < 1) throw InputError("iterations must be at least 1");
  if (!(params.s0_max >= 0) || !std::isfinite(params.s0_max))
    throw InputError("s0_max must be a non-negative number");
  PresetParams p = params;
  if (params.paper_kernels) p.filters.profile = Profile::Paper;
  PassRunner runner(points, p, backend, run);
  const int n = params.iterations;
  // §11: s0 ramps linearly from 0 to s0_max over the passes (a single pass uses 0).
  for (int t = 0; t < n; ++t)
    runner.run(non_drifting_pass(n > 1 ? params.s0_max * double(t) / double(n - 1) : 0.0));
  return runner.finish(out);
}

Report compute_jets(const PointsView& points, Cloud& out, const JetsParams& params,
                    Backend& backend, const RunOptions& run) {
  detail::validate_preset(points, params);
  PassRunner runner(points, params, backend, run);
  PassPlan plan;
  plan.filter = params.filter;
  plan.move_points = false;
  plan.normals = NormalFilter::Noisy;  // raw input: the noise-robust variant
  runner.run(plan);
  return runner.finish(out);
}

// The in-place presets: a view of the cloud's own positions, written back into it.
Report denoise(Cloud& cloud, const DenoiseParams& params, Backend& backend, const RunOptions& run) {
  return denoise(PointsView(cloud.positions), cloud, params, backend, run);
}
Report smooth(Cloud& cloud, const SmoothParams& params, Backend& backend, const RunOptions& run) {
  return smooth(PointsView(cloud.positions), cloud, params, backend, run);
}
Report enhance(Cloud& cloud, const EnhanceParams& params, Backend& backend, const RunOptions& run) {
  return enhance(PointsView(cloud.positions), cloud, params, backend, run);
}
Report compute_jets(Cloud& cloud, const JetsParams& params, Backend& backend,
                    const RunOptions& run) {
  return compute_jets(PointsView(cloud.positions), cloud, params, backend, run);
}

}  // namespace pointjet
