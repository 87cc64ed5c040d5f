// The peers pointjet is compared with, each behind one function: points in, filtered
// points (and normals) out, with the time of the filtering itself.
#pragma once
#include <pointjet/types.hpp>

#include <string>
#include <vector>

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

// Open3D's PointCloud.smooth_mls and smooth_bilateral, through bench/peers/open3d_peers.py
// run by `python` (a command name or path) in a child process: the input goes to it as a
// binary PLY, each setting's output (with normals from estimate_normals, KNN 25) comes
// back as one. Seconds are the Open3D call alone, as the script times it. `sd` and
// `sigma` are the case's sampling distance and noise, the units of the settings.
struct NamedResult {
  std::string name;
  PeerResult result;
};
// Empty when `python` can import open3d; otherwise why not, for the skip message.
std::string open3d_unavailable(const std::string& python);
// On a failure of the script: one result named "o3d" with no points and the reason.
std::vector<NamedResult> open3d_smooth(const pointjet::Points& input, double sd, double sigma,
                                       const std::string& python);

}  // namespace peers
