// One pass (§10) and the presets denoise / smooth / enhance / jets, written once over
// the Backend interface.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/cloud.hpp>
#include <pointjet/filters.hpp>
#include <pointjet/params.hpp>

#include <string>
#include <vector>

namespace pointjet {

// The Welsch constant of the presets' jets that denoise and smooth (§3, §14). The sweep
// (docs/sweep.md, "Accuracy round") measured 8 better than JetParams' 2.5 on every denoise
// case: the filters' angle ranges already keep the far side of a crease out of a point's
// filtered normal and position, and a stricter residual weight only makes the fits noisier.
inline constexpr double kDenoiseRobustC = 8.0;

// ---- Fixed scales (for tiles, tiles.hpp) ----------------------------------------------
// The working frame of §16: positions run as (p - centre) / scale.
struct WorkingFrame {
  Vec3 centre = Vec3::Zero();
  double scale = 1;
};

// The cloud-wide numbers one pass measures (§2, §8, §9), in working-frame units. A pass
// given them measures none: this is how every tile of a tiled run filters with the whole
// cloud's scales, and gets the in-core result.
struct PassMeasures {
  double sd = 0;                 // §2 sampling distance
  double sigma_n = 0;            // §2 noise level (unfloored)
  double sigma_c = 0;            // §2 offset level (unfloored)
  double curvature_median = -1;  // §8 robust curvature range unit (-1: measured)
  double spread_median = -1;     // §9 predictor spread median (-1: measured)
};

// What a preset may take as given instead of measuring. Default: nothing (measure all).
struct FixedScales {
  bool has_frame = false;  // use `frame` instead of the cloud's own bounding box (§16)
  WorkingFrame frame;
  int k = 0;  // > 0: the passes' neighbourhood size (§12 not applied)
  // > 0: denoise's output jets fit this k, not `k` (§12, "k grows while the residuals stay
  // white": the k the rules chose before the residuals grew it).
  int output_k = 0;
  // > 0: the normal rounds every point runs (§9 base rounds) in every pass, as the §12
  // fine-detail rule chose them on the scan's first run; 0: chosen by the run.
  int base_rounds = 0;
  // passes[i] for pass i; a pass beyond the list measures its own.
  std::vector<PassMeasures> passes;
};

// §10 step 7, "Plain normals where the surface is smooth" (robust profile; the output
// jets of denoise and smooth). The robust output jet starts from the plane that most
// neighbours support, a half-plane's included (§3, side selection): at a crease that keeps
// each side's normal, but on smooth curved detail it makes creases out of curvature. So a
// plain output jet (Gaussian weights alone, no side) is fitted too, and the normal
// returned is w x the plain jet's + (1 - w) x the robust one's, normalised, per point:
// w = 1 where the plain jet's residual energy E (§4, over its median on the output
// points) is at most smooth_energy; else the smaller of a ramp in E (1 at energy_from,
// 0 at energy_to) and a ramp in the linearity of the misfit set (1 at linearity_from, 0
// at linearity_to). The misfit set is the points among the line_neighbors nearest whose
// E also exceeds smooth_energy; its linearity is (l1 - l2) / l1 of their positions'
// covariance (l1 >= l2 >= l3), 0 where fewer than min_line_points: a crease's misfit is
// a line, fine detail's is not. docs/sweep.md, "Output jets without a side where the
// surface is smooth".
struct OutputNormalParams {
  bool plain_where_smooth = true;  // false: the robust output jets' normals everywhere
  double smooth_energy = 10;
  double energy_from = 30, energy_to = 100;
  int line_neighbors = 100;
  double linearity_from = 0.7, linearity_to = 0.8;
  int min_line_points = 5;
};

// What every preset reads: neighbourhoods, jets and filters. It is denoise's parameter
// set; the other presets add their own fields. Defaults: docs/sweep.md.
struct PresetParams {
  NeighborParams neighbors;
  JetParams jets = [] {
    JetParams j;
    j.robust_c = kDenoiseRobustC;
    return j;
  }();
  FilterParams filters;
  OutputNormalParams output_normals;  // denoise and smooth (robust profile)
  FixedScales fixed;                  // default: every scale measured (tiles.hpp sets it)
};

using DenoiseParams = PresetParams;

struct SmoothParams : PresetParams {
  int passes = 1;  // non-drifting passes
};

// Enhance (§11): passes with shock formation control, s0 ramping from 0 to s0_max.
struct EnhanceParams : PresetParams {
  // Its jets keep JetParams' general Welsch constant (2.5) rather than kDenoiseRobustC:
  // shock formation moves a point towards the jets that fit the side it lies on (§3 side
  // selection, §11), and a wide constant lets a jet near an edge blend both sides, which
  // rounds the edge instead of sharpening it. The filters' angle ranges that make 8 safe
  // for denoising are not used here (paper kernels, below).
  EnhanceParams() { jets.robust_c = JetParams{}.robust_c; }
  int iterations = 20;    // passes
  double s0_max = 400.0;  // shock formation control at the last pass (§11)
  // Robust profile: filter with the paper's kernels (widths in s_d). The robust kernels
  // (widths in sigma_n, angle ranges) keep points on their side of the noise, so a clean
  // rounded edge never moves to its crease (docs/sweep.md).
  bool paper_kernels = true;
};

// Jets (§3, §13): per-point jets, positions kept.
struct JetsParams : PresetParams {
  bool filter = false;  // also run the curvature and normal filters (§10)
};

// Seconds spent in one stage, summed over passes.
struct StageTime {
  std::string stage;  // "knn", "jets", "curvature", "normals", "points", ...
  double seconds = 0;
};

// What a preset did: §13 counts and the scales it measured.
struct Report {
  std::string backend;  // the backend that ran, and the auto-selection note
  std::size_t points = 0;
  int passes = 0;
  double sd = 0;           // sampling distance of the first pass (world units)
  double sigma_n = 0;      // first pass noise estimate (robust), world units
  double noise_ratio = 0;  // sigma_n / sd of the first pass: how noisy the scan is (§2)
  // Distinct points over all passes and stages (§13): whose jet fell back; that kept an
  // input value because no neighbour's jet had a say; with a non-drifting ray that missed.
  std::size_t degenerate = 0, underflowed = 0, missed_rays = 0;
  // Points of the first pass whose neighbourhood left a second sheet out (§1, "Sheets").
  std::size_t separated = 0;
  // Points of the first pass whose jet fitted the wider neighbourhood, in full or in part
  // (§3, "Scale"), and its size (0 when the jets had no choice).
  std::size_t wide_jets = 0;
  int jet_k = 0;
  std::vector<StageTime> timings;
  // What the passes used (measured or fixed), to run tiles with: see FixedScales.
  WorkingFrame frame;
  int k = 0;
  std::vector<PassMeasures> measures;
  // §12, residual coherence: the k that the noise and detail rules chose (k above is what
  // ran; smaller where the residuals were not white), and the coherence C of the returned
  // points' residuals (0: not measured).
  int k_before_residuals = 0;
  double residual_coherence = 0;
  // §12, fine detail: the normal rounds every point ran (§9 base rounds), 0 where no normal
  // filter ran; fewer_rounds: the first pass read detail, so the scan ran fewer base rounds
  // than its parameters and no further ones.
  int base_rounds = 0;
  bool fewer_rounds = false;
};

// Each preset replaces the cloud's positions (except `jets`) and sets normals, k1, k2,
// d1 and quality. On Cancelled or any error the cloud is left untouched.
Report denoise(Cloud& cloud, const DenoiseParams& params = {}, const BackendOptions& backend = {});
Report smooth(Cloud& cloud, const SmoothParams& params = {}, const BackendOptions& backend = {});
Report enhance(Cloud& cloud, const EnhanceParams& params = {}, const BackendOptions& backend = {});
Report compute_jets(Cloud& cloud, const JetsParams& params = {},
                    const BackendOptions& backend = {});

// The same presets on a backend the caller made and may reuse across calls (an OpenCL
// backend keeps its programs and buffers). `run` serves the pipeline's own CPU work
// (k-NN, spacing, spatial sort): its progress callback may cancel there too; the backend
// reports progress through the options it was made with.
Report denoise(Cloud& cloud, const DenoiseParams& params, Backend& backend,
               const RunOptions& run = {});
Report smooth(Cloud& cloud, const SmoothParams& params, Backend& backend,
              const RunOptions& run = {});
Report enhance(Cloud& cloud, const EnhanceParams& params, Backend& backend,
               const RunOptions& run = {});
Report compute_jets(Cloud& cloud, const JetsParams& params, Backend& backend,
                    const RunOptions& run = {});

// The presets on caller-owned positions, read in place (no copy of the input): `out`
// receives the positions (filtered; for `jets`, a copy), normals, k1, k2, d1 and quality
// in buffers the library allocates, which the caller may take over (std::move). Whatever
// `out` held is replaced; on an error it is left untouched.
Report denoise(const PointsView& points, Cloud& out, const DenoiseParams& params = {},
               const BackendOptions& backend = {});
Report smooth(const PointsView& points, Cloud& out, const SmoothParams& params = {},
              const BackendOptions& backend = {});
Report enhance(const PointsView& points, Cloud& out, const EnhanceParams& params = {},
               const BackendOptions& backend = {});
Report compute_jets(const PointsView& points, Cloud& out, const JetsParams& params = {},
                    const BackendOptions& backend = {});
Report denoise(const PointsView& points, Cloud& out, const DenoiseParams& params, Backend& backend,
               const RunOptions& run = {});
Report smooth(const PointsView& points, Cloud& out, const SmoothParams& params, Backend& backend,
              const RunOptions& run = {});
Report enhance(const PointsView& points, Cloud& out, const EnhanceParams& params, Backend& backend,
               const RunOptions& run = {});
Report compute_jets(const PointsView& points, Cloud& out, const JetsParams& params,
                    Backend& backend, const RunOptions& run = {});

// A preset's default parameters with every stage (jets and filters) set to `profile`.
template <class Params = PresetParams>
Params preset_params(Profile profile) {
  Params p;
  p.jets.profile = profile;
  p.filters.profile = profile;
  return p;
}

// §12: the filter widths the pipeline uses for a pass whose measured noise is
// noise_ratio = sigma_n / s_d (params.adaptive; the rule is documented in docs/sweep.md).
// Returns params unchanged when params.adaptive is false or the profile is `paper`.
FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio);
// The same where the preset's first pass measured scan_noise_ratio (how noisy the scan is:
// the feature-aware rounds follow it, the widths follow the pass's own noise).
FilterParams adapt_filters_to_noise(const FilterParams& params, double noise_ratio,
                                    double scan_noise_ratio);

}  // namespace pointjet
