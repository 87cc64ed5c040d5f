// CGAL 5.5 and PCL 1.13 outlier removal and orientation (peers_cleanup.hpp).
#include "peers_cleanup.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/property_map.h>
#include <CGAL/remove_outliers.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_types.h>

#include <tuple>

namespace peers {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
#ifdef CGAL_LINKED_WITH_TBB
using Concurrency = CGAL::Parallel_tag;
#else
using Concurrency = CGAL::Sequential_tag;
#endif
}  // namespace

std::vector<std::uint8_t> cgal_remove_outliers(const pointjet::Points& p, int k,
                                               double threshold_percent,
                                               double threshold_distance) {
  using PI = std::pair<Point, int>;
  std::vector<PI> pts;
  for (std::size_t i = 0; i < p.size(); ++i)
    pts.emplace_back(Point(p[i].x(), p[i].y(), p[i].z()), int(i));
  auto first = CGAL::remove_outliers<Concurrency>(
      pts, unsigned(k),
      CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PI>())
          .threshold_percent(threshold_percent)
          .threshold_distance(threshold_distance));
  std::vector<std::uint8_t> mask(p.size(), 0);
  for (auto it = first; it != pts.end(); ++it) mask[std::size_t(it->second)] = 1;
  return mask;
}

double cgal_average_spacing(const pointjet::Points& p, int k) {
  std::vector<Point> pts;
  for (const auto& q : p) pts.emplace_back(q.x(), q.y(), q.z());
  return CGAL::compute_average_spacing<Concurrency>(pts, unsigned(k));
}

std::vector<std::uint8_t> pcl_statistical_outliers(const pointjet::Points& p, int mean_k,
                                                   double stddev_mul) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& q : p) cloud->push_back(pcl::PointXYZ(float(q.x()), float(q.y()), float(q.z())));
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor(true);  // extract the removed indices
  sor.setInputCloud(cloud);
  sor.setMeanK(mean_k);
  sor.setStddevMulThresh(stddev_mul);
  pcl::PointCloud<pcl::PointXYZ> kept;
  sor.filter(kept);
  std::vector<std::uint8_t> mask(p.size(), 0);
  for (int i : *sor.getRemovedIndices()) mask[std::size_t(i)] = 1;
  return mask;
}

pointjet::Points cgal_mst_normals(const pointjet::Points& p, int k,
                                  std::vector<std::uint8_t>& unoriented) {
  using PNI = std::tuple<Point, Vector, int>;
  std::vector<PNI> pts;
  for (std::size_t i = 0; i < p.size(); ++i)
    pts.emplace_back(Point(p[i].x(), p[i].y(), p[i].z()), Vector(0, 0, 0), int(i));
  const auto np = CGAL::parameters::point_map(CGAL::Nth_of_tuple_property_map<0, PNI>())
                      .normal_map(CGAL::Nth_of_tuple_property_map<1, PNI>());
  CGAL::jet_estimate_normals<Concurrency>(pts, unsigned(k), np);
  auto first_unoriented = CGAL::mst_orient_normals(pts, unsigned(k), np);
  pointjet::Points normals(p.size());
  unoriented.assign(p.size(), 0);
  for (auto it = pts.begin(); it != pts.end(); ++it) {
    const Vector& n = std::get<1>(*it);
    const auto i = std::size_t(std::get<2>(*it));
    normals[i] = pointjet::Vec3(n.x(), n.y(), n.z());
    if (it >= first_unoriented) unoriented[i] = 1;
  }
  return normals;
}

}  // namespace peers
