// Quality on a noisy sample of fandisk.off (§4): within 1 s_d of a crease
// the robust mean quality is at most half the mean on the faces. Needs ../shared/data.
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

#include "reference/jet_test_support.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <utility>

using namespace pointjet;

namespace {

constexpr double kCreaseAngleDeg = 30;  // dihedral angle that makes a mesh edge a crease

// The mesh edges whose two faces meet at more than kCreaseAngleDeg.
std::vector<std::pair<Vec3, Vec3>> crease_segments(const Mesh& mesh) {
  std::map<std::pair<Index, Index>, std::vector<Vec3>> edge_normals;
  for (const auto& f : mesh.faces) {
    const Vec3 n = (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                       .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    if (n.norm() == 0) continue;
    for (int e = 0; e < 3; ++e) {
      Index a = f[e], b = f[(e + 1) % 3];
      if (a > b) std::swap(a, b);
      edge_normals[{a, b}].push_back(n.normalized());
    }
  }
  const double cos_max = std::cos(kCreaseAngleDeg * M_PI / 180);
  std::vector<std::pair<Vec3, Vec3>> out;
  for (const auto& [edge, normals] : edge_normals)
    if (normals.size() == 2 && normals[0].dot(normals[1]) < cos_max)
      out.push_back({mesh.vertices[edge.first], mesh.vertices[edge.second]});
  return out;
}

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

TEST(RobustJets, QualitySeparatesCreasesFromFacesOnNoisyFandisk) {
  const std::string dir = pjtest::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data is absent";
  const Mesh mesh = read_mesh(dir + "/meshes/fandisk.off");
  const auto creases = crease_segments(mesh);
  ASSERT_GT(creases.size(), 100u);
  const SurfaceSample clean = sample_mesh(mesh, 30000, 41);
  const double sd = sampling_distance(build_neighbors(clean.points, pjtest::kK, pjtest::kThreads));
  Points noisy = clean.points;
  add_gaussian_noise(noisy, 0.5 * sd, 42);

  std::vector<double> crease_distance(clean.points.size(), 1e300);
  for (std::size_t i = 0; i < clean.points.size(); ++i)
    for (const auto& [a, b] : creases)
      crease_distance[i] = std::min(crease_distance[i], segment_distance(clean.points[i], a, b));

  double ratio[2];
  for (Profile profile : {Profile::Paper, Profile::Robust}) {
    const auto f = pjtest::fit_cloud(noisy, profile);
    std::vector<double> near, face;
    for (std::size_t i = 0; i < noisy.size(); ++i) {
      if (crease_distance[i] <= sd) near.push_back(f.jets.jets[i].quality);
      if (crease_distance[i] >= 3 * sd) face.push_back(f.jets.jets[i].quality);
    }
    const int r = profile == Profile::Robust;
    ratio[r] = pjtest::mean(near) / pjtest::mean(face);
    const std::string p = pjtest::name(profile);
    pjtest::report(p + " fandisk 0.5 s_d: mean quality within 1 s_d of a crease",
                   pjtest::mean(near));
    pjtest::report(p + " fandisk 0.5 s_d: mean quality on faces (>= 3 s_d)", pjtest::mean(face));
    pjtest::report(p + " fandisk 0.5 s_d: crease / face quality", ratio[r]);
  }
  EXPECT_LE(ratio[1], 0.5);
  EXPECT_LT(ratio[1], ratio[0]);
}

}  // namespace
