// The presets of §10-§11 as sequences of passes, and the §12 rule that adapts the
// filter widths to the measured noise. Backend-agnostic: see pass_runner.hpp.
#include "pipeline/pass_runner.hpp"

#include <pointjet/pipeline.hpp>

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace pointjet {

// Below this sigma_n / s_d a pass counts as clean (docs/sweep.md).
constexpr double kCleanPassRatio = 0.3;

// §12, residual coherence: residuals more coherent than white noise make denoise run
// again with k x kResidualStep^s, s = ceil((C - limit) / kResidualCoherencePerStep) (C
// fell by 0.04-0.24 per step of 0.8 on the cases of docs/sweep.md, "Residuals and the size
// of k"), down to kResidualMinShare of the preset's k. The limit is 1 up to 0.5 s_d of
// noise and rises by kResidualLimitSlope per 0.5 s_d beyond: there the rules above widen
// k and the position ranges with the noise, each point's own say in its output falls, and
// white residuals read closer to 1 (the 12 development meshes at 1.0 s_d: 0.93-1.07 at the
// k the rules chose, where one step smaller lost up to 9% or gained under 1%).
constexpr double kResidualCoherenceLimit = 1.0;
constexpr double kResidualLimitSlope = 0.1;
constexpr double kResidualStep = 0.8;
constexpr double kResidualCoherencePerStep = 0.1;
constexpr double kResidualMinShare = 0.5;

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

// Adds t's seconds to the stage of the same name in `into` (appended when missing).
void add_time(std::vector<StageTime>& into, const StageTime& t) {
  for (StageTime& s : into)
    if (s.stage == t.stage) {
      s.seconds += t.seconds;
      return;
    }
  into.push_back(t);
}

bool adapts_to_residuals(const PresetParams& p) {
  return p.neighbors.adapt_to_residuals && p.filters.adaptive &&
         p.filters.profile == Profile::Robust && p.jets.profile == Profile::Robust &&
         p.fixed.k <= 0;
}

}  // namespace

namespace detail {

double residual_coherence_limit(double noise_ratio) {
  const double above = std::isfinite(noise_ratio) ? std::max(0.0, noise_ratio / 0.5 - 1) : 0.0;
  return kResidualCoherenceLimit + kResidualLimitSlope * above;
}

int shrink_for_residuals(int k, int preset_k, double coherence, double noise_ratio) {
  const int least = std::max(3, int(std::lround(kResidualMinShare * preset_k)));
  const double limit = residual_coherence_limit(noise_ratio);
  if (!(coherence > limit) || !std::isfinite(coherence) || k <= least) return k;
  const double steps = std::ceil((coherence - limit) / kResidualCoherencePerStep);
  const double shrunk = std::round(double(k) * std::pow(kResidualStep, steps));
  return std::clamp(int(shrunk), least, k - 1);
}

}  // namespace detail

Report denoise(const PointsView& points, Cloud& out, const DenoiseParams& params, Backend& backend,
               const RunOptions& run) {
  detail::validate_preset(points, params);
  // §12, residual coherence: each run with a smaller k replaces the previous one (the
  // backend holds one result at a time), until its residuals are white or k reaches its
  // floor. A later run is the preset at that k, its jets' wider rows included (the
  // residuals say the neighbourhoods are too large, the jets' too); `fixed` keeps its k as
  // given, for the noise and detail rules chose once.
  PresetParams again = params;
  std::vector<StageTime> spent;
  auto runner = std::make_unique<PassRunner>(points, params, backend, run);
  runner->run(drifting_pass());
  runner->run(output_pass(non_drifting_pass()));
  const int chosen = runner->k();
  const double scan_ratio = runner->noise_ratio();
  double coherence = 0;
  if (adapts_to_residuals(params)) {
    for (;;) {
      coherence = runner->residual_coherence();
      const int k =
          detail::shrink_for_residuals(runner->k(), params.neighbors.k, coherence, scan_ratio);
      if (k == runner->k()) break;
      again.neighbors.k = k;
      again.fixed.k = k;
      for (const StageTime& t : runner->timings()) add_time(spent, t);
      runner.reset();
      backend.release(Backend::Keep::Nothing);
      runner = std::make_unique<PassRunner>(points, again, backend, run);
      runner->run(drifting_pass());
      runner->run(output_pass(non_drifting_pass()));
    }
  }
  Report report = runner->finish(out);
  for (const StageTime& t : spent) add_time(report.timings, t);
  report.k_before_residuals = chosen;
  report.residual_coherence = coherence;
  return report;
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
