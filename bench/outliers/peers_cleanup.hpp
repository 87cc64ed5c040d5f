// The peers of the outlier and orientation comparison, each behind one function.
#pragma once
#include <pointjet/types.hpp>

#include <cstdint>
#include <vector>

namespace peers {

// CGAL remove_outliers (Parallel if TBB): 1 = removed. threshold_distance 0 = only the
// percentage; percent 100 = only the distance (CGAL's documented semantics).
std::vector<std::uint8_t> cgal_remove_outliers(const pointjet::Points& p, int k,
                                               double threshold_percent, double threshold_distance);
// CGAL compute_average_spacing over k neighbours (the unit of CGAL's own example).
double cgal_average_spacing(const pointjet::Points& p, int k);
// PCL StatisticalOutlierRemoval (float): 1 = removed.
std::vector<std::uint8_t> pcl_statistical_outliers(const pointjet::Points& p, int mean_k,
                                                   double stddev_mul);
// CGAL jet_estimate_normals then mst_orient_normals, both with k neighbours. Normals in
// the input's order; `unoriented` marks the points mst_orient_normals left unoriented.
pointjet::Points cgal_mst_normals(const pointjet::Points& p, int k,
                                  std::vector<std::uint8_t>& unoriented);

}  // namespace peers
