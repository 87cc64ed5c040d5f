// `outliers`, --outliers and --orient through the CLI, on a sampled sphere with far points
// added (truth known per point), and merge's scanner positions.
#include "cli_runner.hpp"

#include <pointjet/io.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include <fstream>

namespace {

using pjtest::run_cli;
using pjtest::TempDir;
using pointjet::Cloud;
using pointjet::Vec3;

constexpr std::size_t kSurface = 3000;

// A unit sphere (3000 samples, noise-free) and 30 points at radius 1.5-2.5: every one of
// them lies many spacings (about 0.065) from the surface.
std::string sphere_with_far_points(const TempDir& dir) {
  Cloud c;
  c.positions = pointjet::make_sphere()->sample(kSurface, 7).points;
  for (int i = 0; i < 30; ++i) {
    const double a = 0.7 * i, z = -0.9 + 0.06 * i;
    const Vec3 u(std::sqrt(1 - z * z) * std::cos(a), std::sqrt(1 - z * z) * std::sin(a), z);
    c.positions.push_back((1.5 + (i % 3) * 0.5) * u);
  }
  const std::string path = dir / "in.ply";
  pointjet::write_cloud(c, path);
  return path;
}

const pointjet::ExtraProperty* extra(const Cloud& c, const std::string& name) {
  for (const auto& e : c.extras)
    if (e.name == name) return &e;
  return nullptr;
}

TEST(CliOutliers, FlagsTheFarPointsAndRemovesThem) {
  TempDir dir;
  const std::string in = sphere_with_far_points(dir);
  auto r = run_cli({"outliers", in, "-o", dir / "flag.ply", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Cloud f = pointjet::read_cloud(dir / "flag.ply");
  const auto* flag = extra(f, "outlier");
  ASSERT_NE(flag, nullptr);
  ASSERT_NE(extra(f, "outlier_score"), nullptr);
  std::size_t surface_flagged = 0, far_flagged = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    (i < kSurface ? surface_flagged : far_flagged) += flag->values[i] > 0;
  EXPECT_EQ(far_flagged, 30u);
  EXPECT_EQ(surface_flagged, 0u);  // a clean sphere has no outlier

  r = run_cli({"outliers", in, "-o", dir / "kept.ply", "--mode", "remove", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("30 of 3030 points"), std::string::npos) << r.out;
  EXPECT_EQ(pointjet::read_cloud(dir / "kept.ply").size(), kSurface);
}

TEST(CliOutliers, DenoiseRemovesAndJetsFlag) {
  TempDir dir;
  const std::string in = sphere_with_far_points(dir);
  auto r = run_cli(
      {"denoise", in, "-o", dir / "d.ply", "--outliers", "remove", "--backend", "cpu", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("30 of 3030 points (0.99%) removed"), std::string::npos) << r.out;
  EXPECT_EQ(pointjet::read_cloud(dir / "d.ply").size(), kSurface);
  r = run_cli({"jets", in, "-o", dir / "j.ply", "--outliers", "flag", "--backend", "cpu", "-q"},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Cloud j = pointjet::read_cloud(dir / "j.ply");
  EXPECT_EQ(j.size(), kSurface + 30);
  ASSERT_NE(extra(j, "outlier"), nullptr);
}

TEST(CliOrient, MstAndViewpointOnASphere) {
  TempDir dir;
  Cloud c;
  c.positions = pointjet::make_sphere()->sample(kSurface, 3).points;
  pointjet::write_cloud(c, dir / "s.ply");
  auto outward = [](const Cloud& o) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < o.size(); ++i) n += o.normals[i].dot(o.positions[i]) > 0;
    return n;
  };
  auto r = run_cli(
      {"jets", dir / "s.ply", "-o", dir / "mst.ply", "--orient", "mst", "--backend", "cpu", "-q"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("1 components"), std::string::npos) << r.out;
  EXPECT_EQ(outward(pointjet::read_cloud(dir / "mst.ply")), kSurface);
  r = run_cli({"jets", dir / "s.ply", "-o", dir / "in.ply", "--viewpoint", "0,0,0", "--backend",
               "cpu", "-q"},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(outward(pointjet::read_cloud(dir / "in.ply")), 0u);
  r = run_cli({"jets", dir / "s.ply", "-o", dir / "bad.ply", "--viewpoint", "1,2", "--backend",
               "cpu", "-q"},
              dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--viewpoint"), std::string::npos) << r.err;
  r = run_cli({"jets", dir / "s.ply", "-o", dir / "bad.ply", "--orient", "viewpoint", "--backend",
               "cpu", "-q"},
              dir);
  EXPECT_NE(r.code, 0);  // no viewpoint and no scanner positions
}

TEST(CliOrient, MergeWritesScannerPositions) {
  TempDir dir;
  {
    std::ofstream scan(dir / "a.ply");
    scan << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
         << "property float z\nend_header\n0 0 0\n1 0 0\n";
    // Rotated by 180 degrees about x (R^T z = -z), moved by (1, 2, 3).
    std::ofstream conf(dir / "s.conf");
    conf << "bmesh a.ply 1 2 3 1 0 0 0\n";
  }
  const auto r = run_cli({"merge", dir / "s.conf", "-o", dir / "m.ply", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Cloud m = pointjet::read_cloud(dir / "m.ply");
  const auto* z = extra(m, "scanner_z");
  ASSERT_NE(z, nullptr);
  ASSERT_EQ(z->values.size(), 2u);
  EXPECT_DOUBLE_EQ(z->values[0], 2.0);  // the scan's local (0, 0, 1) posed: (1, 2, 3 - 1)
  EXPECT_DOUBLE_EQ(extra(m, "scanner_x")->values[1], 1.0);
}

}  // namespace
