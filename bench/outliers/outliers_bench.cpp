// Outlier detection and normal orientation: pointjet against CGAL and PCL (docs/outliers.md).
//   outliers_bench outliers [N]   sampled meshes with 1% / 5% uniform outliers, and the bunny
//   outliers_bench sweep [N]      the outlier thresholds over a grid (development meshes)
//   outliers_bench orient [N]     share of normals oriented like the mesh's outward normal
// Data: PJ_SHARED_DATA_DIR (meshes/, stanford-bunny/). Deterministic (fixed seeds).
#include "peers_cleanup.hpp"

#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/orient.hpp>
#include <pointjet/outliers.hpp>
#include <pointjet/pipeline.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace pointjet;
using Mask = std::vector<std::uint8_t>;

namespace {

const std::string kData = PJ_SHARED_DATA_DIR;
// Thresholds were chosen on the development meshes; the others are held out.
const std::vector<std::string> kDevelopment = {"fandisk", "bull", "armadillo"};
const std::vector<std::string> kHeldOut = {"dino", "cheese", "bones", "couplingdown"};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// +1 when the mesh's faces turn outwards (positive signed volume), else -1.
double outward_sign(const Mesh& m) {
  double v = 0;
  for (const auto& f : m.faces) v += m.vertices[f[0]].dot(m.vertices[f[1]].cross(m.vertices[f[2]]));
  return v >= 0 ? 1.0 : -1.0;
}

struct Case {
  std::string name;
  Points points;
  Mask truth;                // 1 = a true outlier
  std::vector<double> dist;  // distance to the reference surface, in s_d
  Points normals;            // outward normals of the reference (orientation cases)
  Points scanners;           // bunny: each point's scanner position, as `merge` writes it
};

// A mesh sampled with noise 0.5 s_d, `fraction` of the points moved uniformly into the
// bounding box of the clean samples.
Case mesh_case(const std::string& mesh_name, std::size_t n, double fraction) {
  Mesh mesh = read_mesh(kData + "/meshes/" + mesh_name + ".off");
  const double sign = outward_sign(mesh);
  const MeshDistance md(mesh);
  auto surface = make_mesh_surface(mesh);
  NoisyCase nc = make_sampled_case(*surface, n, 0.5, 1);
  Case c;
  c.name = mesh_name + (fraction > 0 ? " " + std::to_string(int(fraction * 100 + 0.5)) + "%" : "");
  c.points = nc.noisy;
  c.normals = nc.clean_normals;
  for (auto& v : c.normals) v *= sign;
  c.truth.assign(n, 0);
  Eigen::AlignedBox3d box;
  for (const auto& p : nc.clean) box.extend(p);
  std::mt19937_64 rng(12345);
  std::vector<std::size_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = i;
  const std::size_t m = std::size_t(fraction * double(n) + 0.5);
  auto uniform = [&] { return double(rng() >> 11) * (1.0 / 9007199254740992.0); };
  for (std::size_t r = 0; r < m; ++r) {  // a partial Fisher-Yates: m distinct points
    const std::size_t j = r + std::size_t(uniform() * double(n - r));
    std::swap(idx[r], idx[j]);
    const Vec3 u(uniform(), uniform(), uniform());
    c.points[idx[r]] = box.min() + u.cwiseProduct(box.max() - box.min());
    c.truth[idx[r]] = 1;
  }
  c.dist.resize(n);
  for (std::size_t i = 0; i < n; ++i) c.dist[i] = md.distance(c.points[i]) / nc.sd;
  return c;
}

// The merged bunny against bun_zipper; a true outlier lies more than `far` s_d from it,
// s_d the 3D spacing of as many clean samples of the reconstruction (as `eval`).
Case bunny_case(double far) {
  Case c;
  c.name = "bunny";
  Cloud cloud = merge_stanford_conf(kData + "/stanford-bunny/scans/bun.conf");
  Mesh mesh = read_mesh(kData + "/stanford-bunny/reconstruction/bun_zipper.ply");
  const double sign = outward_sign(mesh);
  const std::size_t n = cloud.size();
  const double sd = sampling_distance(build_neighbors(sample_mesh(mesh, n, 1).points, 25, 0));
  const MeshDistance md(std::move(mesh));
  c.points = cloud.positions;
  // As tools/merge_command.cpp: each scan's own (0, 0, 1), posed.
  const std::string conf = kData + "/stanford-bunny/scans/bun.conf";
  for (const StanfordScan& scan : read_stanford_conf(conf)) {
    const std::size_t count = read_cloud(kData + "/stanford-bunny/scans/" + scan.file).size();
    c.scanners.insert(c.scanners.end(), count, apply_pose(scan, Vec3(0, 0, 1)));
  }
  c.truth.resize(n);
  c.dist.resize(n);
  c.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cl = md.closest(c.points[i]);
    c.dist[i] = cl.distance / sd;
    c.truth[i] = c.dist[i] > far;
    c.normals[i] = sign * md.face_normal(cl.face);
  }
  return c;
}

void print_row(const Case& c, const std::string& method, const std::string& setting,
               const Mask& mask, double seconds) {
  std::size_t tp = 0, fp = 0, fn = 0, removed = 0;
  double left = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    removed += mask[i];
    if (mask[i] && c.truth[i]) ++tp;
    if (mask[i] && !c.truth[i]) ++fp;
    if (!mask[i] && c.truth[i]) ++fn;
    if (!mask[i]) left = std::max(left, c.dist[i]);
  }
  const std::size_t good = mask.size() - std::size_t(std::count(c.truth.begin(), c.truth.end(), 1));
  const double recall = tp + fn ? double(tp) / double(tp + fn) : 1.0;
  const double precision = tp + fp ? double(tp) / double(tp + fp) : 1.0;
  const double f1 = recall + precision > 0 ? 2 * recall * precision / (recall + precision) : 0;
  std::printf("| %s | %s | %s | %zu | %zu/%zu (%.1f%%) | %zu (%.2f%%) | %.1f | %.3f | %.2f |\n",
              c.name.c_str(), method.c_str(), setting.c_str(), removed, tp, tp + fn, 100 * recall,
              fp, 100.0 * double(fp) / double(good), left, f1, seconds);
  std::fflush(stdout);
}

double f1_of(const Case& c, const Mask& mask) {
  std::size_t tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] && c.truth[i]) ++tp;
    if (mask[i] && !c.truth[i]) ++fp;
    if (!mask[i] && c.truth[i]) ++fn;
  }
  return tp ? 2.0 * double(tp) / double(2 * tp + fp + fn) : 0.0;
}

// The best F1 over a grid of settings (an oracle: each case gets its own best).
void best_of(const Case& c, const std::string& method,
             const std::vector<std::pair<std::string, std::function<Mask()>>>& grid) {
  double best = -1, best_s = 0;
  Mask best_mask;
  std::string best_name;
  for (const auto& [name, run] : grid) {
    const auto t0 = std::chrono::steady_clock::now();
    Mask m = run();
    const double s = seconds_since(t0);
    const double f = f1_of(c, m);
    if (f > best) best = f, best_mask = std::move(m), best_name = name, best_s = s;
  }
  print_row(c, method + " best", best_name, best_mask, best_s);
}

void outlier_rows(const Case& c) {
  auto t0 = std::chrono::steady_clock::now();
  const OutlierResult r = detect_outliers(c.points);
  print_row(c, "pointjet", "defaults", r.mask, seconds_since(t0));
  // The mask first, then the time: the arguments of one call have no order.
  t0 = std::chrono::steady_clock::now();
  Mask m = peers::cgal_remove_outliers(c.points, 24, 10.0, 0.0);
  print_row(c, "CGAL", "k 24, 10%", m, seconds_since(t0));
  t0 = std::chrono::steady_clock::now();
  m = peers::pcl_statistical_outliers(c.points, 50, 1.0);
  print_row(c, "PCL SOR", "k 50, 1 sd", m, seconds_since(t0));
  std::vector<std::pair<std::string, std::function<Mask()>>> cgal, pcl;
  for (int k : {12, 24, 48}) {
    const double spacing = peers::cgal_average_spacing(c.points, k);
    for (double f : {1.5, 2.0, 3.0, 5.0})
      cgal.push_back(
          {"k " + std::to_string(k) + ", " + std::to_string(f).substr(0, 3) + " x spacing",
           [&c, k, f, spacing] {
             return peers::cgal_remove_outliers(c.points, k, 100.0, f * spacing);
           }});
    for (double s : {0.5, 1.0, 2.0, 3.0, 5.0})
      pcl.push_back({"k " + std::to_string(k) + ", " + std::to_string(s).substr(0, 3) + " sd",
                     [&c, k, s] { return peers::pcl_statistical_outliers(c.points, k, s); }});
  }
  best_of(c, "CGAL", cgal);
  best_of(c, "PCL SOR", pcl);
}

// The thresholds over a grid, from one detection per case (score = the larger ratio):
// how the defaults were chosen on the development meshes.
void sweep_rows(const Case& c) {
  const OutlierResult r = detect_outliers(c.points);
  for (double td : {3.0, 4.0, 5.0, 6.0, 8.0})
    for (double ts : {2.5, 3.0, 4.0, 6.0}) {
      Mask m(r.mask.size());
      for (std::size_t i = 0; i < m.size(); ++i)
        m[i] = std::max(r.distance[i] / td, r.spacing[i] / ts) > 1.0;
      print_row(c, "pointjet",
                "distance " + std::to_string(td).substr(0, 3) + ", spacing " +
                    std::to_string(ts).substr(0, 3),
                m, 0.0);
    }
}

double share_outward(const Points& normals, const Points& truth) {
  std::size_t good = 0;
  for (std::size_t i = 0; i < normals.size(); ++i) good += normals[i].dot(truth[i]) > 0;
  return 100.0 * double(good) / double(normals.size());
}

void orient_rows(const Case& c) {
  Cloud cloud;
  cloud.positions = c.points;
  BackendOptions cpu;
  cpu.kind = BackendKind::Reference;
  compute_jets(cloud, JetsParams{}, cpu);
  Cloud flat = cloud;
  const Cloud unoriented_cloud = cloud;
  auto t0 = std::chrono::steady_clock::now();
  const OrientReport r = orient_normals_mst(cloud);
  const double s = seconds_since(t0);
  std::printf("| %s | pointjet mst (k 25, defaults) | %.2f%% | %zu | %.2f |\n", c.name.c_str(),
              share_outward(cloud.normals, c.normals), r.components, s);
  OrientParams curvature;
  curvature.curvature_weight = 1;
  orient_normals_mst(flat, curvature);
  std::printf("| %s | pointjet mst, curvature weight 1 | %.2f%% | | |\n", c.name.c_str(),
              share_outward(flat.normals, c.normals));
  {
    Cloud plain = unoriented_cloud;
    OrientParams offset;
    offset.offset_weight = 1;
    orient_normals_mst(plain, offset);
    std::printf("| %s | pointjet mst, offset weight 1 | %.2f%% | | |\n", c.name.c_str(),
                share_outward(plain.normals, c.normals));
  }
  if (c.scanners.size() == c.points.size()) {
    Cloud towards = cloud;
    orient_normals_towards(towards, c.scanners);
    std::printf("| %s | pointjet towards each scanner (merge) | %.2f%% | | |\n", c.name.c_str(),
                share_outward(towards.normals, c.normals));
  }
  Mask unoriented;
  t0 = std::chrono::steady_clock::now();
  const Points cg = peers::cgal_mst_normals(c.points, 25, unoriented);
  std::printf(
      "| %s | CGAL jet normals + mst_orient_normals (k 25) | %.2f%% | %zu unoriented | "
      "%.2f |\n",
      c.name.c_str(), share_outward(cg, c.normals),
      std::size_t(std::count(unoriented.begin(), unoriented.end(), 1)), seconds_since(t0));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "outliers";
  const std::size_t n = argc > 2 ? std::size_t(std::atol(argv[2])) : 100000;
  std::vector<std::string> meshes = kDevelopment;
  meshes.insert(meshes.end(), kHeldOut.begin(), kHeldOut.end());
  bool bunny = true;
  if (argc > 3) {  // a subset, by name ("bunny" for the merged scans)
    meshes.clear();
    bunny = false;
    for (int a = 3; a < argc; ++a) {
      if (std::string(argv[a]) == "bunny")
        bunny = true;
      else
        meshes.push_back(argv[a]);
    }
  }
  if (mode == "outliers") {
    std::printf(
        "| case | method | setting | removed | outliers caught | good lost | max left "
        "(s_d) | F1 | s |\n|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& m : meshes)
      for (double f : {0.01, 0.05}) outlier_rows(mesh_case(m, n, f));
    if (bunny) outlier_rows(bunny_case(3.0));
  } else if (mode == "sweep") {
    std::printf(
        "| case | method | setting | removed | outliers caught | good lost | max left "
        "(s_d) | F1 | s |\n|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& m : (argc > 3 ? meshes : kDevelopment))
      for (double f : {0.01, 0.05}) sweep_rows(mesh_case(m, n, f));
    if (bunny) sweep_rows(bunny_case(3.0));
  } else if (mode == "orient") {
    std::printf("| case | method | outward | components | s |\n|---|---|---|---|---|\n");
    for (const auto& m : meshes) orient_rows(mesh_case(m, n, 0.0));
    if (bunny) orient_rows(bunny_case(3.0));
  } else {
    std::fprintf(stderr, "usage: outliers_bench outliers|sweep|orient [N [MESH...]]\n");
    return 2;
  }
  return 0;
}
