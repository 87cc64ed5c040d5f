// One pass (SPEC 5) and the presets denoise / smooth / enhance / jets, written once over
// the Backend interface. OWNER: filters/pipeline work (issue 3).
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/cloud.hpp>
#include <pointjet/filters.hpp>
#include <pointjet/params.hpp>

#include <string>
#include <vector>

namespace pointjet {

// All parameters of a preset. Defaults are the documented ones (docs/sweep.md).
struct PresetParams {
  NeighborParams neighbors;
  // The presets' jets: R3 with a wider Welsch constant (8 instead of JetParams' 2.5). The
  // sweep (docs/sweep.md, "Accuracy round") measured it better on every denoise case: the
  // filters' angle ranges already keep the far side of a crease out, and the stricter
  // residual weight only made the fits noisier (fandisk 1.0 s_d: 0.270 -> 0.253 at 100k).
  JetParams jets = [] {
    JetParams j;
    j.robust_c = 8.0;
    return j;
  }();
  FilterParams filters;
  int passes = 1;            // smooth: number of non-drifting passes
  int iterations = 20;       // enhance: passes, s0 ramps 0 -> s0_max
  double s0_max = 400.0;     // enhance: shock formation control (SPEC 6)
  bool filter_jets = false;  // jets preset: also run curvature + normal filters (SPEC 5 steps 3-5)
  // enhance with the robust profile: filter with the paper's kernels (widths in s_d). The
  // robust kernels (widths in sigma_n, angle ranges) are made to keep points on their
  // side of the noise, so a clean rounded edge never moves to its crease (docs/sweep.md).
  bool enhance_paper_kernels = true;
  // enhance: the Welsch constant of its jets (R3), in place of jets.robust_c (<= 0: keep
  // jets.robust_c). Sharpening wants jets that fit the side their point lies on: with 8 the
  // rounded box of the enhance test sharpened by 29% instead of the required 30%.
  double enhance_robust_c = 2.5;
};

// Seconds spent in one stage, summed over passes.
struct StageTime {
  std::string stage;  // "knn", "jets", "curvature", "normals", "points", ...
  double seconds = 0;
};

// What a preset did: SPEC 7 counts and the scales it measured.
struct Report {
  std::string backend;  // the backend that ran, and the auto-selection note
  std::size_t points = 0;
  int passes = 0;
  double sd = 0;           // sampling distance of the first pass (world units)
  double sigma_n = 0;      // first pass noise estimate (robust), world units
  double noise_ratio = 0;  // sigma_n / sd of the first pass: how noisy the scan is (R2)
  std::size_t degenerate = 0, underflowed = 0, missed_rays = 0;  // summed over passes
  std::vector<StageTime> timings;
};

// Each preset replaces the cloud's positions (except `jets`) and sets normals, k1, k2,
// d1 and quality. On Cancelled or any error the cloud is left untouched.
Report denoise(Cloud& cloud, const PresetParams& params = {}, const BackendOptions& backend = {});
Report smooth(Cloud& cloud, const PresetParams& params = {}, const BackendOptions& backend = {});
Report enhance(Cloud& cloud, const PresetParams& params = {}, const BackendOptions& backend = {});
Report compute_jets(Cloud& cloud, const PresetParams& params = {},
                    const BackendOptions& backend = {});

// The same presets on a backend the caller made and may reuse across calls (an OpenCL
// backend keeps its programs and buffers). `run` serves the pipeline's own CPU work
// (k-NN, spacing, spatial sort): its progress callback may cancel there too; the backend
// reports progress through the options it was made with.
Report denoise(Cloud& cloud, const PresetParams& params, Backend& backend,
               const RunOptions& run = {});
Report smooth(Cloud& cloud, const PresetParams& params, Backend& backend,
              const RunOptions& run = {});
Report enhance(Cloud& cloud, const PresetParams& params, Backend& backend,
               const RunOptions& run = {});
Report compute_jets(Cloud& cloud, const PresetParams& params, Backend& backend,
                    const RunOptions& run = {});

// Default parameters with every stage (jets and filters) set to `profile`.
PresetParams preset_params(Profile profile);

// R9: the filter widths the pipeline uses for a pass whose measured noise is
// noise_ratio = sigma_n / s_d (params.adaptive; the rule is documented in docs/sweep.md).
// Returns params unchanged when params.adaptive is false or the profile is `paper`.
FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio);
// The same where the preset's first pass measured scan_noise_ratio (how noisy the scan is:
// the feature-aware rounds follow it, the widths follow the pass's own noise).
FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio,
                                    double scan_noise_ratio);

}  // namespace pointjet
