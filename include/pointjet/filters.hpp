// The bilateral filters with jet predictors (SPEC 3-4, R5-R7), reference path.
// OWNER: filters/pipeline work (issue 3). Others read it; extend it there.
//
// Every filter is the one equation of SPEC 3:
//   X'(i) = sum_j W_ij Pi_j(i) / sum_j W_ij,
//   W_ij  = q_j * exp(-(spatial + range + shock)),
// the three exponents summed before one exp (SPEC 6: products of small weights must
// not underflow term by term). Only the predictor Pi_j(i), the influence distance and
// the widths change from filter to filter and from profile to profile.
#pragma once
#include <pointjet/jets.hpp>
#include <pointjet/params.hpp>

#include <cstddef>

namespace pointjet {

enum class NormalFilter { Noisy, LessNoisy };      // SPEC 4: influence 1-|n.n'| / distance
enum class PointFilter { Drifting, NonDrifting };  // SPEC 4: vertical projection / ray

// Widths and switches of the filters. Defaults are the documented sweep results
// (docs/sweep.md). Widths of the `paper` profile are the sigma_g_*; those of `robust`
// are sigma_theta_deg / sigma_position / sigma_curvature.
struct FilterParams {
  Profile profile = Profile::Robust;
  double sigma_f = 1.0;            // spatial width (paper: k sigma_f s_d^2; robust: sigma_f r_i)
  double sigma_g_curvature = 1.0;  // paper influence widths, one per filter
  double sigma_g_normal = 1.0;
  double sigma_g_point = 1.0;
  double sigma_theta_deg = 15.0;  // robust normal range width, degrees
  double sigma_position = 2.0;    // robust position range width, in sigma_n
  // robust: position range width (in sigma_n) of the noisy normal filter, which also
  // uses the angle; the less-noisy one uses sigma_position with the angle. <= 0: angle only.
  double sigma_position_normal = 0.0;
  // robust: the first normal round anchors its range at the neighbour jet normal whose
  // plane through the point is best supported by the neighbours within this width (in
  // sigma_n), instead of the point's own jet normal. Off by default: the sweep found it
  // worse on the box creases (docs/sweep.md). <= 0: own jet.
  double anchor_width = 0.0;
  // robust: angle range width (degrees) between n_i and jet j's normal in both point
  // filters, so that a jet of the other side of a crease does not pull the point. <= 0: off.
  double sigma_theta_point_deg = 10.0;
  double sigma_curvature = 1.0;  // robust curvature range width, in median ||dGamma||
  int normal_iterations = 20;    // R7 (robust only: `paper` runs one round)
  // R9: rounds that every point runs; the rounds beyond, up to normal_iterations, only
  // points that a crease rule below marks (all points when no rule is enabled).
  int base_rounds = 5;
  bool use_quality = true;  // q_j in W_ij
  // robust: q_j also in the point filters (paper: always, with use_quality). Off by
  // default: low quality correlates with the side a point lies on, and weighting the
  // point predictors by it made a denoised sphere grow pass after pass (docs/sweep.md).
  bool quality_in_point_filters = false;
  bool filter_curvature = true;  // stage 3 on/off
  // R9: let the pipeline derive the widths that depend on the noise from the measured
  // sigma_n / s_d (docs/sweep.md gives the rule): the position range, the normal rounds (none
  // beyond the first at or below 0.3 s_d) and, in the presets, k (grown above 0.65 s_d).
  // false: use the numbers above (and PresetParams::neighbors.k) as they are.
  bool adaptive = true;
  // R9, feature-aware rounds: after the first normal round, a point whose neighbours'
  // normals all lie within this angle (degrees) of its own is "smooth" and keeps its
  // first-round normal; only points near creases run the further rounds. <= 0: all
  // points run every round. With `adaptive`, passes whose measured noise is high ignore it
  // (the first-round normals are too noisy to tell a crease).
  double crease_angle_deg = 0.0;
  // R9, the same by quality: a point whose neighbourhood holds a jet of quality below this
  // runs the further rounds (in every pass). <= 0: off.
  double crease_quality = 0.0;
  // R9, by the spread of the jets' predictions: a point whose first-round predictor spread
  // (RMS angle to its normal) exceeds crease_spread x the cloud's median spread runs the
  // further rounds; the others keep their first-round normal. Scale- and noise-free.
  // <= 0: off. Combined with the rules above, a point must pass each enabled one.
  double crease_spread = 1.5;
  // With crease_spread: points whose jet turns its normal by less than this across the
  // neighbourhood (max |k| r_i, degrees) are flat and run every round as well.
  double flat_turn_deg = 0.0;
};

// Cloud-wide scales of one pass.
struct PassScales {
  int k = 25;
  double sd = 0;       // sampling distance
  double sigma_n = 0;  // robust: the unit of the range widths (position, anchor): R2's
                       // offset level (offset_level in jets.hpp; the pipeline floors it
                       // at 1e-2 sd), the noise on a raw scan
  double s0 = 0;       // shock formation control (SPEC 6), 0 = off
};

// Counts of SPEC 7 produced by a filter stage.
struct FilterCounts {
  std::size_t underflowed = 0;  // points whose weight sum underflowed (kept their input)
  std::size_t missed_rays = 0;  // non-drifting rays that missed a jet
};

// ---- The stages on their own (reference path, double precision, threads) ----
// Each reads only its inputs and returns a new array (double-buffered): the result
// does not depend on thread count or processing order. Throws InputError when sizes
// disagree or a needed scale is not positive, Cancelled when run.progress says stop.

// SPEC 4, curvature: every jet gets its filtered Gamma, re-projected on its own normal
// (origin, normal, quality unchanged). Robust: the range is ||Gamma_j - Gamma_i||_F
// over its median across the cloud (computed here).
JetSet filter_curvature(const Points& points, const NeighborTable& table, const JetSet& jets,
                        const FilterParams& params, const PassScales& scales,
                        FilterCounts* counts = nullptr, const RunOptions& run = {});

// SPEC 4, normals; R7: `normal_iterations` rounds in the robust profile, the first
// predicting with the jets' curvature, the later ones with the neighbours' current normals.
// Returns one unit normal per point, oriented like the point's own jet.
Points filter_normals(const Points& points, const NeighborTable& table, const JetSet& jets,
                      const FilterParams& params, const PassScales& scales, NormalFilter variant,
                      FilterCounts* counts = nullptr, const RunOptions& run = {});

// SPEC 5 step 5: each jet's normal becomes the filtered normal (minimal rotation of its
// frame) and its Gamma is re-projected onto it; origin, offset and quality stay.
JetSet update_jets(const JetSet& jets, const Points& normals, const RunOptions& run = {});

// The two jet stages in place, for a caller that holds one JetSet (the reference
// backend): the same results, bit for bit, without a second copy of every jet. In place
// is safe here: filter_curvature changes only Gamma (k1, k2, e_x, e_y) and computes all
// of them before writing any; update_jets reads and writes each jet alone.
void filter_curvature_in_place(const Points& points, const NeighborTable& table, JetSet& jets,
                               const FilterParams& params, const PassScales& scales,
                               FilterCounts* counts = nullptr, const RunOptions& run = {});
void update_jets_in_place(JetSet& jets, const Points& normals, const RunOptions& run = {});

// SPEC 4, points: the filtered positions. NonDrifting moves each point only along its
// jet's normal (the filtered normal after update_jets).
Points filter_points(const Points& points, const NeighborTable& table, const JetSet& jets,
                     const FilterParams& params, const PassScales& scales, PointFilter variant,
                     FilterCounts* counts = nullptr, const RunOptions& run = {});

// SPEC 2 re-projection of a symmetric matrix G onto the plane orthogonal to the unit
// normal n. (ex_hint, ey_hint) is an orthonormal basis of that plane; the result's
// frame is right-handed with e_z = n, k1 >= k2. Origin/quality are left default.
Jet reproject_gamma(const Mat3& G, const Vec3& n, const Vec3& ex_hint, const Vec3& ey_hint);

// SPEC 4 non-drifting: the smallest-|t| real root of the ray p + t n with the quadric of
// `jet` (in its frame, z = h(x, y)), by the numerically stable quadratic formula.
// Returns false when the ray misses.
bool intersect_ray_jet(const Jet& jet, const Vec3& p, const Vec3& n, double* t);

}  // namespace pointjet
