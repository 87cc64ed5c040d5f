// Jets: local second-order surface fits in Monge form (SPEC 1-2), reference path.
#pragma once
#include <pointjet/neighbors.hpp>
#include <pointjet/params.hpp>
#include <pointjet/types.hpp>

#include <cstddef>
#include <vector>

namespace pointjet {

// A jet in Monge form: origin o, frame columns (e_x, e_y, e_z), height function
// h(x, y) = 1/2 k1 x^2 + 1/2 k2 y^2, k1 >= k2, e_z the normal.
struct Jet {
  Vec3 origin = Vec3::Zero();
  Mat3 frame = Mat3::Identity();  // columns e_x, e_y, e_z; right-handed
  double k1 = 0, k2 = 0;
  double quality = 0;             // SPEC 1.7 (paper) or R4 (robust), in [0, 1]
  double offset = 0;              // c: origin = p_i + c e_z (SPEC 1.6)
  bool degenerate = false;        // a fallback fit was used (SPEC 1, degenerate)

  Vec3 ex() const { return frame.col(0); }
  Vec3 ey() const { return frame.col(1); }
  Vec3 normal() const { return frame.col(2); }
  // Gamma = 1/2 k1 e_x e_x^T + 1/2 k2 e_y e_y^T (SPEC 2).
  Mat3 gamma() const;
  // This jet seen from a point with normal n: flipped when normal().dot(n) < 0 (SPEC 1,
  // orientation): k1' = -k2, k2' = -k1, e_x' = e_y, e_y' = e_x, e_z' = -e_z.
  Jet aligned_to(const Vec3& n) const;
};

struct JetSet {
  std::vector<Jet> jets;
  std::size_t degenerate = 0;  // how many used a fallback
  double sd = 0;               // sampling distance used
  double sigma_n = 0;          // noise level used for robust weights (0 = none)
};

// R2 noise sample: per point, |c_i| of a non-robust jet, divided by the standard
// deviation factor of its own residual (leverage correction). sigma_n = 1.4826 x median.
std::vector<double> jet_noise_samples(const Points& points, const NeighborTable& table,
                                      const JetParams& params, const RunOptions& run = {});
double noise_level(std::vector<double> samples);

// SPEC 1 for every point. `sd` is the sampling distance (paper quality); `sigma_n` the
// noise level for the robust weights (profile robust; pass 0 to disable them).
// Never produces NaN/Inf; degenerate neighbourhoods fall back and get q = 0.
// Complexity O(N k frame_iterations). Deterministic for any thread count.
JetSet estimate_jets(const Points& points, const NeighborTable& table, const JetParams& params,
                     double sd, double sigma_n, const RunOptions& run = {});

}  // namespace pointjet
