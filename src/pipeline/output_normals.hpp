// Internal: the normals denoise and smooth return, between the plain and the robust
// output jets (docs/method.md §10 step 7, "Plain normals where the surface is smooth").
#pragma once
#include <pointjet/pipeline.hpp>
#include <pointjet/progress.hpp>
#include <pointjet/types.hpp>

#include <vector>

namespace pointjet::detail {

// InputError unless 0 <= smooth_energy <= energy_from < energy_to, 0 <= linearity_from <
// linearity_to <= 1, line_neighbors >= 3 and 3 <= min_line_points <= line_neighbors (all
// finite).
void validate_output_normals(const OutputNormalParams& params);

// The residual energy E of a robust-quality jet (§4) from its ln q: q = exp(-max(0, E - 1)
// / tau), so E = 1 - tau ln q where E >= 1 (1 below, where q = 1); +inf for q = 0.
double energy_of_log_quality(double log_quality);

// Divides each energy by the median of the finite ones (at least 1: the unit they were
// measured in stays the floor). Nothing where none is finite. O(N).
void relative_to_median(std::vector<float>& energy);

// The plain normal's share w per point (OutputNormalParams), for `points` (the filtered
// points, in spatial order) with `energy` = the plain output jets' E, relative to their
// median (relative_to_median). Only the points with
// E between smooth_energy and energy_to look at their neighbours (a float KD-tree of all
// points, line_neighbors per query). O(M line_neighbors log N) for those M points; 16
// bytes per point for the tree. Deterministic for any thread count.
std::vector<float> plain_normal_share(const Points& points, const std::vector<float>& energy,
                                      const OutputNormalParams& params, int threads,
                                      const ProgressCallback& progress = {});

// The ramp 1 at `from` (and below), 0 at `to` (and above), linear between.
double falling_ramp(double x, double from, double to);

// normalize(w x plain' + (1 - w) x robust), plain' the plain normal turned to robust's
// side; robust itself where the sum vanishes or w <= 0.
Vec3 blend_normals(const Vec3& robust, const Vec3& plain, double w);

}  // namespace pointjet::detail
