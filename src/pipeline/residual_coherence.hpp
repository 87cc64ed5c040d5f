// Internal: how far a filter's residuals are from white noise (docs/method.md §12,
// "k shrinks until the residuals are white").
#pragma once
#include <pointjet/progress.hpp>
#include <pointjet/types.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace pointjet::detail {

// The residual of point i is its input's offset from its output along the output
// normal, R_i = (y_i - f_i) . n_i. Its partner j is, among the output point's 8 nearest
// others, the one nearest in the tangent plane of n_i (points whose input coincides with
// i's are skipped: a copy's residual is i's own). With s_ij the sign that aligns n_j with
// n_i, the statistic is
//
//   C = (1.4826 MAD(R))^2 / (median((R_i - s_ij R_j)^2) / (2 x 0.45494)),
//
// the residuals' variance over the part of it that differs between neighbours (both
// robust: 0.45494 is the median of chi^2 with one degree of freedom). White residuals
// (the noise alone removed) give C a little below 1: neighbouring residuals share the
// fits and correlate negatively. A spatially coherent part (the output departing from
// the data the same way over a region: bias) adds its variance to the numerator only.
// `residual` and `normals` in the order of `output`; same_input(i, j) says whether two
// points' inputs coincide. 0 when fewer than 10 points or no pair differs (no evidence
// either way). Above 250,000 points every s-th point is measured (s the least that keeps
// them under: the statistic is of medians). O(N log N), about 40 bytes per point;
// deterministic for any thread count. A non-empty `measured` (in the order of `output`)
// restricts the statistic to the points it flags; every point may still be a partner.
double residual_coherence(const Points& output, const std::vector<Eigen::Vector3f>& normals,
                          const std::vector<double>& residual,
                          const std::function<bool(std::size_t, std::size_t)>& same_input,
                          int threads, const ProgressCallback& progress = {},
                          const std::vector<std::uint8_t>& measured = {});

// The same from the three sets (the residuals computed here; copies by equal inputs).
double residual_coherence(const Points& input, const Points& output, const Points& normals,
                          int threads, const ProgressCallback& progress = {});

}  // namespace pointjet::detail
