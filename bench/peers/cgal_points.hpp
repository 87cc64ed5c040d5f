// The CGAL point type the peer programs hand to CGAL Point Set Processing, and the
// conversions to and from pointjet's points: one definition for `peers` and
// `bench_vs_cgal`.
#pragma once
#include <pointjet/types.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/property_map.h>

#include <utility>
#include <vector>

namespace peers {

using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = CgalKernel::Point_3;
using CgalVector = CgalKernel::Vector_3;
using PointNormal = std::pair<CgalPoint, CgalVector>;
#ifdef CGAL_LINKED_WITH_TBB
using Concurrency = CGAL::Parallel_tag;
#else
using Concurrency = CGAL::Sequential_tag;
#endif

// Named parameters: positions only, or positions and normals.
inline auto cgal_points_only() {
  return CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointNormal>());
}
inline auto cgal_with_normals() {
  return cgal_points_only().normal_map(CGAL::Second_of_pair_property_map<PointNormal>());
}

inline std::vector<PointNormal> to_cgal(const pointjet::Points& input) {
  std::vector<PointNormal> pts;
  pts.reserve(input.size());
  for (const auto& p : input) pts.emplace_back(CgalPoint(p.x(), p.y(), p.z()), CgalVector(0, 0, 0));
  return pts;
}

}  // namespace peers
