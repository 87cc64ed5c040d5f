// The presets of §10-§11 as sequences of passes, and the §12 rule that adapts the
// filter widths to the measured noise. Backend-agnostic: see pass_runner.hpp.
#include "pipeline/pass_runner.hpp"

#include "core/float_kdtree.hpp"

#include <pointjet/pipeline.hpp>

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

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

// §12, residual coherence, growth: where a denoise's residuals are white at the k the
// rules chose, it tries k x kGrowStep, kept while the residuals stay as white as the
// white model predicts (keeps_white, kGrowWhiteShare), at most kGrowSteps times. On the
// development set (docs/sweep.md, "Growing k") the cases kept gained 1-14% and the ones
// refused would have lost up to 10%; 0.82 lies in the middle of the gap between them (the
// nearest loser read 0.797, the nearest gainer 0.839).
constexpr double kGrowStep = 1.4;
constexpr int kGrowSteps = 2;
constexpr double kGrowWhiteShare = 0.82;
// White residuals of an average over k neighbours read 1 - a / k with a of 1.7-3.5 on the
// development set; a reading below 1 - kGrowWhiteSpan / k is not that model (neighbouring
// residuals more opposed than any average of k leaves them: interleaved scans that do not
// quite coincide, as the merged bunny's 0.59), and no growth is tried.
constexpr double kGrowWhiteSpan = 5;
// Up to this many points a trial is the whole scan at the larger k (kept when it passes);
// beyond, a trial runs both k on patches of the scan (growth_trial_sample) first.
constexpr std::size_t kWholeTrialPoints = 250000;
constexpr std::size_t kTrialPatches = 8;
constexpr std::size_t kTrialPatchPoints = 8000;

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

int grown_k(int k) { return int(std::lround(kGrowStep * double(k))); }

bool may_grow(int k, double c) { return k > 0 && c < 1 && c >= 1 - kGrowWhiteSpan / double(k); }

bool keeps_white(int k0, double c0, int k1, double c1) {
  if (!may_grow(k0, c0) || !(c1 > 0 && c1 < 1) || k1 <= k0) return false;
  return 1 - c1 >= kGrowWhiteShare * (double(k0) / double(k1)) * (1 - c0);
}

GrowthTrialSample growth_trial_sample(const PointsView& points, int threads) {
  const std::size_t n = points.size();
  const std::size_t want = std::min(n, kTrialPatchPoints);
  Points all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = points[i];
  std::vector<std::uint8_t> member(n, 0);  // 1: in a patch, 2: measured
  {
    FloatKdTree tree(all, threads);
    FloatKdTree::Scratch scratch;
    float q[3];
    for (std::size_t p = 0; p < kTrialPatches; ++p) {
      const std::size_t seed = std::min(n - 1, (2 * p + 1) * n / (2 * kTrialPatches));
      tree.to_float(all[seed], q);
      const std::size_t found =
          tree.search(q, want, std::numeric_limits<float>::infinity(), scratch);
      for (std::size_t m = 0; m < found; ++m) {
        std::uint8_t& f = member[FloatKdTree::key_index(scratch.keys[m])];
        f = std::max<std::uint8_t>(f, m < found / 2 ? 2 : 1);
      }
    }
  }
  GrowthTrialSample sample;
  for (std::size_t i = 0; i < n; ++i)
    if (member[i]) {
      sample.points.push_back(all[i]);
      sample.measured.push_back(member[i] == 2);
    }
  return sample;
}

}  // namespace detail

namespace {

// A run of denoise's two passes (drifting, then non-drifting with the outputs' jets).
// output_k > 0: the output jets' k, where the passes ran at a grown k (PassPlan).
std::unique_ptr<PassRunner> run_denoise_passes(const PointsView& points, const PresetParams& params,
                                               Backend& backend, const RunOptions& run,
                                               int output_k = 0) {
  auto runner = std::make_unique<PassRunner>(points, params, backend, run);
  runner->run(drifting_pass());
  PassPlan last = output_pass(non_drifting_pass());
  last.output_k = output_k;
  runner->run(last);
  return runner;
}

// The preset at k, the rules that chose k left out (§12: `fixed` keeps it as given).
PresetParams at_k(const PresetParams& params, int k) {
  PresetParams p = params;
  p.neighbors.k = k;
  p.fixed.k = k;
  return p;
}

// The outputs a PassRunner wrote into `from`, moved into `to` (its extras and header kept).
void move_outputs(Cloud& from, Cloud& to) {
  to.positions = std::move(from.positions);
  to.normals = std::move(from.normals);
  to.d1 = std::move(from.d1);
  to.k1 = std::move(from.k1);
  to.k2 = std::move(from.k2);
  to.quality = std::move(from.quality);
}

}  // namespace

Report denoise(const PointsView& points, Cloud& out, const DenoiseParams& params, Backend& backend,
               const RunOptions& run) {
  detail::validate_preset(points, params);
  // §12, residual coherence: each run with a smaller k replaces the previous one (the
  // backend holds one result at a time), until its residuals are white or k reaches its
  // floor. A later run is the preset at that k, its jets' wider rows included (the
  // residuals say the neighbourhoods are too large, the jets' too); `fixed` keeps its k as
  // given, for the noise and detail rules chose once.
  std::vector<StageTime> spent;
  // Drops a runner whose result is not returned, its time kept.
  auto discard = [&](std::unique_ptr<PassRunner>& r) {
    for (const StageTime& t : r->timings()) add_time(spent, t);
    r.reset();
    backend.release(Backend::Keep::Nothing);
  };
  auto runner = run_denoise_passes(points, params, backend, run, params.fixed.output_k);
  const int chosen = runner->k();
  const double scan_ratio = runner->noise_ratio();
  // Every later run (another k, the growth trial's patches) keeps the first run's base
  // rounds (§12, fine detail): it is the scan's detail, not the k, that chose them.
  PresetParams scan = params;
  if (scan.fixed.base_rounds <= 0) scan.fixed.base_rounds = runner->base_rounds();
  double coherence = 0;
  if (adapts_to_residuals(params)) {
    for (;;) {
      coherence = runner->residual_coherence();
      const int k =
          detail::shrink_for_residuals(runner->k(), params.neighbors.k, coherence, scan_ratio);
      if (k == runner->k()) break;
      discard(runner);
      runner = run_denoise_passes(points, at_k(scan, k), backend, run);
    }
  }
  // §12, residual coherence, growth: white residuals at the k chosen ask whether a larger
  // k keeps them white. The current result is finished first (the backend holds one) and
  // returned unless a larger k passes.
  std::optional<Cloud> kept;
  Report kept_report;
  std::vector<StageTime> kept_times;
  auto keep_current = [&] {
    kept.emplace();
    kept_report = runner->finish(*kept);
    kept_times = runner->timings();
    runner.reset();
    backend.release(Backend::Keep::Nothing);
  };
  auto drop_kept = [&] {  // a larger k's result replaces it
    for (const StageTime& t : kept_times) add_time(spent, t);
    kept.reset();
  };
  const std::size_t n = points.size();
  const bool tries_growth =
      adapts_to_residuals(params) && runner->k() == chosen && detail::may_grow(chosen, coherence);
  if (tries_growth && n <= kWholeTrialPoints) {
    // Each trial is the whole scan at the larger k, kept when its residuals pass.
    for (int step = 0; step < kGrowSteps && detail::may_grow(runner->k(), coherence); ++step) {
      const int k0 = runner->k();
      const int k1 = detail::grown_k(k0);
      if (k1 >= int(n)) break;
      keep_current();
      runner = run_denoise_passes(points, at_k(scan, k1), backend, run, chosen);
      const double c1 = runner->residual_coherence();
      if (!detail::keeps_white(k0, coherence, k1, c1)) {
        discard(runner);
        break;
      }
      drop_kept();
      coherence = c1;
    }
  } else if (tries_growth) {
    // A large scan: the trials run on patches of it (growth_trial_sample), each k once,
    // then the scan once at the k they chose. The change of C from k to k' comes from the
    // patches (the same points at both: their errors largely cancel), its level from the
    // whole scan (more points than the patches measure).
    keep_current();
    const detail::GrowthTrialSample sample = detail::growth_trial_sample(points, run.threads);
    const PointsView view(sample.points);
    auto trial = run_denoise_passes(view, at_k(scan, chosen), backend, run);
    double patches = trial->residual_coherence(sample.measured);
    discard(trial);
    int k = chosen;
    double level = coherence;
    for (int step = 0; step < kGrowSteps && detail::may_grow(k, level); ++step) {
      const int k1 = detail::grown_k(k);
      if (k1 >= int(sample.points.size())) break;
      trial = run_denoise_passes(view, at_k(scan, k1), backend, run, chosen);
      const double at_k1 = trial->residual_coherence(sample.measured);
      discard(trial);
      if (!detail::keeps_white(k, level, k1, level + (at_k1 - patches))) break;
      level += at_k1 - patches;
      patches = at_k1;
      k = k1;
    }
    if (k > chosen) {
      drop_kept();  // its memory, before the larger run
      runner = run_denoise_passes(points, at_k(scan, k), backend, run, chosen);
      coherence = runner->residual_coherence();
    }
  }
  Report report;
  if (runner) {
    report = runner->finish(out);
  } else {
    move_outputs(*kept, out);
    report = std::move(kept_report);
  }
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
