// PCL MovingLeastSquares (PCL 1.13, linked by hand: see CMakeLists.txt). Without PCL the
// function reports itself unavailable.
#include "peer_methods.hpp"

#include <chrono>
#include <thread>

#ifdef PJ_HAVE_PCL
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>
#endif

namespace peers {

#ifdef PJ_HAVE_PCL
bool have_pcl() { return true; }

PeerResult pcl_mls(const pointjet::Points& input, double radius) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(input.size());
  for (const auto& p : input)
    cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  PeerResult r;
  pcl::PointCloud<pcl::PointNormal> out;
  const auto t0 = std::chrono::steady_clock::now();
  pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
  mls.setInputCloud(cloud);
  mls.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  mls.setSearchRadius(radius);
  mls.setPolynomialOrder(2);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(std::max(1u, std::thread::hardware_concurrency()));
  mls.process(out);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& q : out) {
    r.points.emplace_back(q.x, q.y, q.z);
    r.normals.emplace_back(q.normal_x, q.normal_y, q.normal_z);
  }
  r.note =
      "OpenMP, all cores; float; dropped " + std::to_string(input.size() - out.size()) + " points";
  return r;
}
#else
bool have_pcl() { return false; }
PeerResult pcl_mls(const pointjet::Points&, double) { return {}; }
#endif

}  // namespace peers
