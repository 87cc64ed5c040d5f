// CGAL Point Set Processing peers (CGAL 5.5, header-only; TBB for Parallel_tag).
#include "cgal_points.hpp"
#include "peer_methods.hpp"

#include <CGAL/bilateral_smooth_point_set.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/jet_smooth_point_set.h>
#include <CGAL/mst_orient_normals.h>

#include <chrono>
#include <utility>
#include <vector>

namespace peers {
namespace {

#ifdef CGAL_LINKED_WITH_TBB
constexpr const char* kConcurrency = "TBB, all cores";
#else
constexpr const char* kConcurrency = "sequential (no TBB)";
#endif

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void from_cgal(const std::vector<PointNormal>& pts, PeerResult& r) {
  r.points.clear();
  r.normals.clear();
  for (const auto& [p, n] : pts) {
    r.points.emplace_back(p.x(), p.y(), p.z());
    r.normals.emplace_back(n.x(), n.y(), n.z());
  }
}

}  // namespace

PeerResult cgal_jet_smooth(const pointjet::Points& input, int k) {
  std::vector<PointNormal> pts = to_cgal(input);
  PeerResult r;
  const auto t0 = std::chrono::steady_clock::now();
  CGAL::jet_smooth_point_set<Concurrency>(pts, unsigned(k), cgal_points_only());
  r.seconds = seconds_since(t0);
  CGAL::jet_estimate_normals<Concurrency>(pts, unsigned(k), cgal_with_normals());
  from_cgal(pts, r);
  r.note = kConcurrency;
  return r;
}

PeerResult cgal_bilateral_smooth(const pointjet::Points& input, int k, double sharpness_deg,
                                 int iterations) {
  std::vector<PointNormal> pts = to_cgal(input);
  PeerResult r;
  const auto t0 = std::chrono::steady_clock::now();
  CGAL::jet_estimate_normals<Concurrency>(pts, unsigned(k), cgal_with_normals());
  const auto unoriented = CGAL::mst_orient_normals(pts, unsigned(k), cgal_with_normals());
  const auto left_unoriented = std::size_t(pts.end() - unoriented);
  for (int i = 0; i < iterations; ++i)
    CGAL::bilateral_smooth_point_set<Concurrency>(
        pts, unsigned(k), cgal_with_normals().sharpness_angle(sharpness_deg));
  r.seconds = seconds_since(t0);
  from_cgal(pts, r);
  r.note = std::string(kConcurrency) + "; " + std::to_string(iterations) +
           " iterations, sharpness " + std::to_string(int(sharpness_deg)) + "; " +
           std::to_string(left_unoriented) + " left unoriented";
  return r;
}

}  // namespace peers
