// Jets: local second-order surface fits in Monge form (docs/method.md §2-§5), reference
// path.
#pragma once
#include <pointjet/jet.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/params.hpp>
#include <pointjet/types.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pointjet {

struct JetSet {
  std::vector<Jet> jets;
  std::size_t degenerate = 0;  // how many used a fallback
  double sd = 0;               // sampling distance used
  double sigma_n = 0;          // noise level used for robust weights (0 = none), after the
                               // floor of 1e-3 sd (see estimate_jets)
};

// §2, per point, from one non-robust jet (Gaussian weights, the same frame_iterations)
// and A = X^T W X, B = X^T W^2 X of its weighted quadric in the final frame:
//  - residual: from s_i^2 = sum w n^2 / (sum w - tr(A^-1 B)), the residual energy of the
//    final fit over its degrees of freedom (the §4 quality uses the same two numbers;
//    unbiased for the noise variance), calibrated so that its median over points is the
//    noise: divided by the chi-square median (1 - 2 / (9 nu))^3 (Wilson-Hilferty, nu the
//    fit's Satterthwaite degrees of freedom) and by the share 1 - 2.9 (s_i / r_i)^2 of
//    the variance that the k-NN's selection leaves in a neighbourhood (measured:
//    core/method_constants.hpp). It reads the scatter of the neighbourhood about the jet,
//    which a filtering pass does not hide: sigma_n (noise_level), the unit of the §3
//    weights and the §4 quality.
//  - offset: |c_i| divided by the standard deviation factor of the point's own residual
//    (leverage correction, exact for the weighted quadric fit). After a filtering pass the
//    point lies near its own jet and this reads below the residual level (docs/sweep.md,
//    "after a filtering pass"): offset_level, the unit of the filters' range widths
//    (PassScales::sigma_n), where the sweep tuned them.
// On a raw scan both read the noise. A negative entry (-1) marks a degenerate
// neighbourhood that has no sample (both are -1 together). params.profile is not used.
struct NoiseSamples {
  std::vector<double> residual;
  std::vector<double> offset;
};
NoiseSamples jet_noise_samples(const Points& points, const NeighborTable& table,
                               const JetParams& params, const RunOptions& run = {});
// sigma_n = the median of the non-negative residual samples (0 when there are none).
// Its accuracy against known noise: tests/reference/test_jets_robust.cpp.
double noise_level(std::vector<double> residual_samples);
double noise_level(const NoiseSamples& samples);  // of samples.residual
// 1.4826 x the median of the non-negative offset samples (0 when there are none): the
// noise on a raw scan (within a few percent up to 0.5 s_d; it reads low above).
double offset_level(std::vector<double> offset_samples);

// §3, "Scale": per point, the share t in [0, 1] of its row's entries beyond the base
// neighbourhood (NeighborTable::base_k) that its jet fits. The plain jet (Gaussian weights,
// no robust weights) of the whole row is fitted, and its residual energy per degree of
// freedom s^2 (§2) read in units of sigma_n^2: t = 1 up to 1.25 (the quadric explains the
// wider neighbourhood within the noise: a smooth, weakly curved surface), 0 from 1.75 (the
// misfit shows: detail, creases), linear between, so that the jets depend continuously on
// the points. Empty when the rows are no wider than the base. The result goes into
// NeighborTable::jet_wide. sigma_n in world units (> 0). Complexity O(N k
// frame_iterations), deterministic for any thread count.
std::vector<float> select_jet_scales(const Points& points, const NeighborTable& table,
                                     const JetParams& params, double sigma_n,
                                     const RunOptions& run = {});

// §3 for every point. `sd` is the sampling distance (paper quality; robust: the floor
// below); `sigma_n` the noise level for the robust weights and quality.
// Profile robust (src/reference/jets.cpp documents each step):
//  - §3: the start plane is the best supported of the PCA plane and the PCA planes of
//    half-neighbourhoods (side selection at creases), polished by IRLS; its Welsch weights
//    and those of each quadric fit's residuals, exp(-(r / (robust_c sigma_n))^2), multiply
//    the Gaussian weights of every later fit.
//  - §4: q = exp(-max(0, E - 1) / tau), E the Gaussian-weighted residual energy of the
//    final fit in units of the energy that noise sigma_n alone would leave.
//  - pass sigma_n >= 1e-2 sd (the pipeline floors it there): on clean data the measured
//    sigma_n is only the jets' misfit, and quality measured in its units is erratic.
//  - sigma_n below 1e-3 sd is raised to that (clean data); sigma_n = 0 turns the robust
//    weights off (the quality still uses the floor).
// Never produces NaN/Inf; degenerate neighbourhoods fall back and get q = 0.
// Complexity O(N k frame_iterations). Deterministic for any thread count. Throws
// InputError when the table does not match the points or a parameter is out of range.
JetSet estimate_jets(const Points& points, const NeighborTable& table, const JetParams& params,
                     double sd, double sigma_n, const RunOptions& run = {});

}  // namespace pointjet
