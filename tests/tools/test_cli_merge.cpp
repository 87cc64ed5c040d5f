// `merge` through the CLI: the real bunny scans landing on their zipper reconstruction
// (when ../shared is there) fix the convention, p' = R(q)^T p + t; a constructed pair of
// scans checks that convention exactly.
#include "cli_runner.hpp"
#include "support/test_support.hpp"

#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace {

using pjtest::number_after;
using pjtest::run_cli;
using pjtest::TempDir;
using pointjet::Vec3;

double json_number(const std::string& json, const std::string& key) {
  return number_after(json, "\"" + key + "\":");
}

void write_scan(const std::string& path, const std::vector<Vec3>& points) {
  std::ofstream out(path);
  out.precision(17);
  // Like the Stanford scans: obj_info lines and an extra element after the vertices.
  out << "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 1\n"
      << "element vertex " << points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "element range_grid 2\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : points) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  out << "1 0\n1 1\n";
}

TEST(CliMerge, AppliesEachPoseAsTransposedRotationThenTranslation) {
  TempDir dir;
  // Coordinates exact in float, so the check below can be exact up to rounding of R p + t.
  const std::vector<Vec3> a = {{0, 0, 0}, {1, 0, 0}}, b = {{1, 0, 0}, {0, 2, 0.5}};
  write_scan(dir / "a.ply", a);
  write_scan(dir / "b.ply", b);
  {
    std::ofstream conf(dir / "pair.conf");
    conf << "camera 0 0 0 0 0 0 1\n"
         << "bmesh a.ply 0 0 0 0 0 0 1\n"
         // 90 degrees about z (qz = qw = sqrt(1/2)), then translate by (1, 2, 3).
         << "bmesh b.ply 1 2 3 0 0 0.70710678118654752 0.70710678118654752\n";
  }
  // Writing over one of the scans is refused: they are inputs too.
  const std::string scan_a = pjtest::read_text(dir / "a.ply");
  auto refused = run_cli({"merge", dir / "pair.conf", "-o", dir / "a.ply", "-q"}, dir);
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_EQ(pjtest::read_text(dir / "a.ply"), scan_a);

  const auto r = run_cli({"merge", dir / "pair.conf", "-o", dir / "merged.ply", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(number_after(r.out, "merge:"), 2) << r.out;
  const auto merged = pointjet::read_cloud(dir / "merged.ply");
  ASSERT_EQ(merged.size(), 4u);
  EXPECT_LT((merged.positions[0] - a[0]).norm(), 1e-12);
  EXPECT_LT((merged.positions[1] - a[1]).norm(), 1e-12);
  // R(q) turns +90 degrees about z; its transpose maps (x, y, z) to (y, -x, z).
  EXPECT_LT((merged.positions[2] - Vec3(1, 1, 3)).norm(), 1e-12) << merged.positions[2].transpose();
  EXPECT_LT((merged.positions[3] - Vec3(3, 2, 3.5)).norm(), 1e-12)
      << merged.positions[3].transpose();
}

TEST(CliMerge, BunnyScansLandOnTheZipperSurface) {
  const std::string data = pjtest::shared_data_dir();
  if (data.empty()) GTEST_SKIP() << "../shared/data is absent: no bunny scans to merge";
  const std::string scans = data + "/stanford-bunny/scans";
  const std::string zipper = data + "/stanford-bunny/reconstruction/bun_zipper.ply";
  TempDir dir;
  auto r = run_cli({"merge", scans + "/bun.conf", "-o", dir / "bunny.ply", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(number_after(r.out, "merge:"), 10) << r.out;
  EXPECT_EQ(number_after(r.out, "scans,"), 362272) << r.out;
  r = run_cli({"eval", dir / "bunny.ply", zipper, "--json", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const double right = json_number(r.out, "mean");
  EXPECT_LT(right, 2e-4) << "scanner precision on a model 0.25 across\n" << r.out;

  // The inverse rotation (the other convention) must be clearly wrong: proof the test can fail.
  std::ifstream in(scans + "/bun.conf");
  std::ofstream wrong(dir / "inverse.conf");
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string kind, file;
    double t[3], q[4];
    if (!(s >> kind >> file >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3]) ||
        kind != "bmesh")
      continue;
    wrong.precision(17);
    wrong << "bmesh " << scans << "/" << file << " " << t[0] << " " << t[1] << " " << t[2] << " "
          << -q[0] << " " << -q[1] << " " << -q[2] << " " << q[3] << "\n";
  }
  wrong.close();
  r = run_cli({"merge", dir / "inverse.conf", "-o", dir / "inverse.ply", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli({"eval", dir / "inverse.ply", zipper, "--json", "-q"}, dir);
  const double inverse = json_number(r.out, "mean");
  EXPECT_GT(inverse, 20 * right) << r.out;
  pjtest::report("cli merge bunny: mean distance to bun_zipper", right);
  pjtest::report("cli merge bunny, inverse rotations: mean distance", inverse);
}

}  // namespace
