// The bilateral filters with jet predictors (docs/method.md §7-§9), reference path.
//
// Every filter is the one equation of §7:
//   X'(i) = sum_j W_ij Pi_j(i) / sum_j W_ij,
//   W_ij  = q_j * exp(-(spatial + range + shock)),
// the three exponents summed before one exp (§11: products of small weights must not
// underflow term by term). Only the predictor Pi_j(i), the influence distance and the
// widths change from filter to filter and from profile to profile.
#pragma once
#include <pointjet/jets.hpp>
#include <pointjet/params.hpp>

#include <cstddef>
#include <cstdint>

namespace pointjet {

enum class NormalFilter { Noisy, LessNoisy };      // §8: influence 1-|n.n'| / distance
enum class PointFilter { Drifting, NonDrifting };  // §8: vertical projection / ray

// The paper profile's influence widths sigma_g, one per filter (§7, §8): the exponent of
// each range term is delta^2 / sigma_g, delta dimensionless (distances in s_d).
struct PaperWidths {
  double curvature = 1.0;
  double normal = 1.0;
  double point = 1.0;
};

// The robust profile's range widths (§7, §8, §14): Gaussians of the raw influence.
struct RobustWidths {
  double theta_deg = 15.0;  // normal filters: angle between n_i and the predictor, degrees
  double position = 2.0;    // position range, in sigma_n (§12 widens it with the noise)
  // The noisy normal filter's position range, in sigma_n, besides the angle; the
  // less-noisy one uses `position`. <= 0: angle only.
  double position_normal = 0.0;
  // Both point filters: angle between n_i and jet j's normal, degrees, so that a jet of
  // the other side of a crease does not pull the point. <= 0: off.
  double theta_point_deg = 10.0;
  double curvature = 1.0;  // curvature range, in the cloud's median ||dGamma||_F
};

// The normal filter's rounds (§9; robust only: `paper` runs one round).
struct NormalRounds {
  int iterations = 20;  // rounds per pass, at most
  // Rounds that every point runs; the rounds beyond, up to `iterations`, only the points
  // that crease_spread marks (all points when it is off).
  int base = 5;
  // Feature-aware rounds: a point whose first-round predictor spread (RMS angle to its
  // normal) exceeds crease_spread x the cloud's median spread runs the further rounds; the
  // others keep their normal. Scale- and noise-free. <= 0: off (every point runs them all).
  double crease_spread = 1.5;
  // The further rounds' predictors (§9): true blends, per point, its neighbours' current
  // normals as they are (two flat sides: a crease) with the same normals bent by their
  // jets' curvature to p_i (a curved surface), by how well each family agrees, so that
  // curved detail is not flattened. Off by default: it brings the development set nearer
  // the surface, but makes whole denoise runs more sensitive to float rounding than the
  // backends' agreement tests allow, and costs a cube's crease normals (docs/sweep.md,
  // "Bent predictors in the further rounds"). false: as they are (first-order).
  bool curved_further = false;
};

// Widths and switches of the filters (§7-§9). Defaults: docs/sweep.md.
struct FilterParams {
  Profile profile = Profile::Robust;
  double sigma_f = 1.0;  // spatial width (paper: k sigma_f s_d^2; robust: sigma_f r_i)
  PaperWidths paper;
  RobustWidths robust;
  NormalRounds rounds;
  bool use_quality = true;  // q_j in W_ij
  // robust: q_j also in the point filters (paper: always, with use_quality). Off: low
  // quality goes with the side a point lies on, and weighting the point predictors by it
  // lets a denoised sphere grow pass after pass (docs/sweep.md).
  bool quality_in_point_filters = false;
  bool filter_curvature = true;  // the curvature filter of §10 on/off
  // §12: derive the widths that depend on the noise from the measured sigma_n / s_d: the
  // position range, the normal rounds and, in the presets, k. false: use the numbers above
  // (and the preset's neighbors.k) as they are.
  bool adaptive = true;
};

// Cloud-wide scales of one pass (§2).
struct PassScales {
  int k = 25;
  double sd = 0;       // sampling distance
  double sigma_n = 0;  // robust: the unit of the position range widths: the offset level
                       // (offset_level in jets.hpp; the pipeline floors it at 1e-2 sd),
                       // the noise on a raw scan
  double s0 = 0;       // shock formation control (§11), 0 = off
  // The cloud-wide medians of §8 (robust curvature range) and §9 (predictor spread): < 0
  // (default) measured by the stage on its own points; >= 0 given, so that every tile of
  // a tiled run (tiles.hpp) uses the whole cloud's value.
  double curvature_median = -1;
  double spread_median = -1;
};

// Per-point flags of a pass (§13), OR-ed over its stages; the kernels use the same bits.
enum PointFlag : std::uint8_t {
  kFlagDegenerate = 1,  // the point's jet fell back (§5)
  kFlagKeptInput = 2,   // a filter stage left the point's input value (§7)
  kFlagMissedRay = 4,   // one of its non-drifting rays missed a jet (§8)
};

// Counts of §13 produced by a filter stage.
struct FilterCounts {
  std::size_t underflowed = 0;      // points that kept their input: no neighbour's jet had a say
  std::size_t missed_rays = 0;      // points with a non-drifting ray that missed a jet
  std::vector<std::uint8_t> flags;  // per point: kFlagKeptInput | kFlagMissedRay
  double median = -1;               // the cloud-wide median the stage used (§8, §9); -1: none
};

// A filter stage's output and its counts.
template <class T>
struct Filtered {
  T value;
  FilterCounts counts;
};

// ---- The stages on their own (reference path, double precision, threads) ----
// Each reads only its inputs and returns a new array (double-buffered): the result
// does not depend on thread count or processing order. Throws InputError when sizes
// disagree or a parameter or needed scale is out of range, Cancelled when run.progress
// says stop.

// §8, curvature filter: every jet gets its filtered Gamma, re-projected on its own
// normal (origin, normal, quality unchanged). Robust: the range is ||Gamma_j - Gamma_i||_F
// over its median across the cloud (computed here).
Filtered<JetSet> filter_curvature(const Points& points, const NeighborTable& table,
                                  const JetSet& jets, const FilterParams& params,
                                  const PassScales& scales, const RunOptions& run = {});

// §8-§9, normal filter: params.rounds.iterations rounds in the robust profile, the first
// predicting with the jets' curvature, the later ones with the neighbours' current
// normals. One unit normal per point, oriented like the point's own jet.
Filtered<Points> filter_normals(const Points& points, const NeighborTable& table,
                                const JetSet& jets, const FilterParams& params,
                                const PassScales& scales, NormalFilter variant,
                                const RunOptions& run = {});

// §10, the jet update: each jet's normal becomes the filtered normal (minimal rotation of
// its frame) and its Gamma is re-projected onto it; origin, offset and quality stay.
JetSet update_jets(const JetSet& jets, const Points& normals, const RunOptions& run = {});

// The two jet stages in place, for a caller that holds one JetSet (the reference
// backend): the same results, bit for bit, without a second copy of every jet. In place
// is safe here: filter_curvature changes only Gamma (k1, k2, e_x, e_y) and computes all
// of them before writing any; update_jets reads and writes each jet alone.
FilterCounts filter_curvature_in_place(const Points& points, const NeighborTable& table,
                                       JetSet& jets, const FilterParams& params,
                                       const PassScales& scales, const RunOptions& run = {});
void update_jets_in_place(JetSet& jets, const Points& normals, const RunOptions& run = {});

// §8, point filter: the filtered positions. NonDrifting moves each point only along its
// jet's normal (the filtered normal after update_jets).
Filtered<Points> filter_points(const Points& points, const NeighborTable& table, const JetSet& jets,
                               const FilterParams& params, const PassScales& scales,
                               PointFilter variant, const RunOptions& run = {});

}  // namespace pointjet
