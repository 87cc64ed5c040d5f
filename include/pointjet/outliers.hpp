// Outlier detection from what the jets measure (docs/outliers.md): how far a point lies
// from the surface its neighbours' jets describe, in units of the noise level sigma_n
// (docs/method.md §2, §3), and how far it lies from its nearest neighbours, in units of
// the sampling distance s_d (§2), which catches points far from any surface.
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/params.hpp>
#include <pointjet/types.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pointjet {

// The thresholds: the best mean F1 on the development meshes (1% / 5% uniform outliers,
// noise 0.5 s_d) within 0.001, and of those the one that removes the fewest points of the
// merged bunny scans, whose noise has heavier tails than a Gaussian (docs/outliers.md).
struct OutlierParams {
  int k = 25;  // neighbourhood size, the point itself included (§1); k >= 7
  // A point whose median distance to its neighbours' jets exceeds this many noise levels
  // is an outlier. The distance unit is max(sigma_n, noise_floor x s_d).
  double distance_threshold = 8.0;
  // A point whose mean distance to its 6 nearest others exceeds this many s_d is an
  // outlier (isolated points, far from any surface).
  double spacing_threshold = 2.5;
  // The smallest distance unit, in s_d: on clean data sigma_n is only the jets' misfit.
  double noise_floor = 0.1;
  // The jets that measure the surface: robust (§3), with JetParams' strict Welsch
  // constant so that an outlier barely moves its neighbours' jets.
  JetParams jets;
};

// Per point, in the caller's order.
struct OutlierResult {
  // max(distance / distance_threshold, spacing / spacing_threshold): > 1 is an outlier.
  std::vector<float> score;
  std::vector<std::uint8_t> mask;  // 1 = outlier (score > 1)
  std::vector<float> distance;     // median distance to the neighbours' jets, in units
  std::vector<float> spacing;      // mean distance to the 6 nearest others, in s_d
  std::size_t outliers = 0;        // how many mask entries are 1
  double sd = 0;                   // §2 tangent-plane sampling distance of the input
  double sigma_n = 0;              // §2 noise level of the input (world units)
  double unit = 0;                 // the distance unit, max(sigma_n, noise_floor x sd)
};

// Throws InputError for fewer than k points, a non-finite coordinate, k < 7, a threshold
// that is not a positive finite number, or points without spacing. Deterministic for any
// thread count; O(N k frame_iterations) (one k-NN table, the noise samples, one set of
// jets on the reference path).
OutlierResult detect_outliers(const Points& points, const OutlierParams& params = {},
                              const RunOptions& run = {});

// Adds (or replaces) the extra properties `outlier` (uchar 0/1) and `outlier_score`
// (float) of a result computed on this cloud.
void flag_outliers(Cloud& cloud, const OutlierResult& result);

// Keeps the points whose mask entry is 0, in order, with every field and extra property;
// returns how many went. Throws InputError when the mask does not match the cloud.
std::size_t remove_masked(Cloud& cloud, const std::vector<std::uint8_t>& mask);

}  // namespace pointjet
