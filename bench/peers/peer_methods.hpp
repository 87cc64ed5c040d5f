// The peers pointjet is compared with, each behind one function: points in, filtered
// points (and normals) out, with the time of the filtering itself.
#pragma once
#include <pointjet/types.hpp>

#include <string>

namespace peers {

struct PeerResult {
  pointjet::Points points;
  pointjet::Points normals;  // empty when the method gives none
  double seconds = 0;        // the filtering only (not the normals added for evaluation)
  std::string note;
};

// CGAL jet_smooth_point_set (degree 2 fit, degree 2 Monge), all cores. Normals for the
// evaluation come from CGAL jet_estimate_normals with the same k, not timed.
PeerResult cgal_jet_smooth(const pointjet::Points& input, int k);

// CGAL bilateral_smooth_point_set as its documentation example runs it: normals from
// jet_estimate_normals, oriented by mst_orient_normals, then `iterations` passes with
// `sharpness_deg`; all of it timed. Its normals are the output normals.
PeerResult cgal_bilateral_smooth(const pointjet::Points& input, int k, double sharpness_deg,
                                 int iterations);

bool have_pcl();
// PCL MovingLeastSquares, polynomial order 2, normals computed, all cores, in float. It
// drops points with fewer than 3 neighbours in the radius (counted in the note).
PeerResult pcl_mls(const pointjet::Points& input, double radius);

}  // namespace peers
