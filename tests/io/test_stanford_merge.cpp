// Stanford .conf merging: the pose convention proved on the real bunny scans against the
// zipper reconstruction, and on generated scans whose true poses are known.
#include "io/io_test_support.hpp"
#include "support/test_support.hpp"

#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

#include <Eigen/Geometry>
#include <sstream>

using namespace pointjet;

namespace {

// Median distance to the mesh of every `step`-th point.
double median_distance(const MeshDistance& surface, const Points& points, std::size_t step) {
  std::vector<double> d;
  for (std::size_t i = 0; i < points.size(); i += step) d.push_back(surface.distance(points[i]));
  return pjtest::median(d);
}

}  // namespace

TEST(StanfordMerge, BunnyScansLieOnTheZipperSurfaceOnlyWithTheRightConvention) {
  const std::string root = pjtest::shared_data_dir();
  if (root.empty()) GTEST_SKIP() << "../shared/data is absent";
  const std::string conf = root + "/stanford-bunny/scans/bun.conf";
  const Cloud merged = merge_stanford_conf(conf);
  EXPECT_EQ(merged.size(), 362272u);
  const MeshDistance zipper(read_mesh(root + "/stanford-bunny/reconstruction/bun_zipper.ply"));

  const double right = median_distance(zipper, merged.positions, 1);
  pjtest::report("bunny merged median distance to bun_zipper (p' = R^T p + t)", right);
  EXPECT_LT(right, 1e-4);
  // Real outliers exist: the farthest points are centimetres away on a 0.25 model.
  double far = 0;
  for (const auto& p : merged.positions) far = std::max(far, zipper.distance(p));
  pjtest::report("bunny merged max distance to bun_zipper", far);
  EXPECT_GT(far, 0.01);

  // The other conventions, on every 7th point: p' = R p + t and the inverse of ours.
  Points rpt, inverse;
  std::size_t start = 0;
  for (const auto& s : read_stanford_conf(conf)) {
    const Cloud scan = read_cloud(root + "/stanford-bunny/scans/" + s.file);
    for (std::size_t i = 0; i < scan.size(); i += 7) {
      EXPECT_EQ((apply_pose(s, scan.positions[i]) - merged.positions[start + i]).norm(), 0.0);
      rpt.push_back(s.rotation * scan.positions[i] + s.translation);
      inverse.push_back(s.rotation.toRotationMatrix() * (scan.positions[i] - s.translation));
    }
    start += scan.size();
  }
  const double wrong = median_distance(zipper, rpt, 1);
  const double wrong_inverse = median_distance(zipper, inverse, 1);
  pjtest::report("bunny merged median distance with p' = R p + t (wrong)", wrong);
  pjtest::report("bunny merged median distance with p' = R (p - t) (wrong)", wrong_inverse);
  EXPECT_GT(wrong, 1e-2);
  EXPECT_LT(wrong, 5e-2);
  EXPECT_GT(wrong_inverse, 1e-2);
}

TEST(StanfordMerge, GeneratedScansComeBackToTheirCommonFrame) {
  // Points and normals in the common frame, moved into three scan frames with the
  // inverse of known poses and written as PLY; merging must undo exactly that.
  iotest::TempDir dir;
  const Cloud world = iotest::full_cloud(90, 3);
  std::string conf = "camera 0 0 -1 0 0 0 1\n";
  const Eigen::Quaterniond poses[3] = {
      Eigen::Quaterniond::Identity(), Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(0, 1, 0))),
      Eigen::Quaterniond(Eigen::AngleAxisd(-2.1, Vec3(1, 2, 3).normalized()))};
  const Vec3 shifts[3] = {Vec3::Zero(), Vec3(0.1, -0.2, 0.3), Vec3(-5, 2, 1)};
  for (int s = 0; s < 3; ++s) {
    StanfordScan pose{"", shifts[s], poses[s]};
    const Mat3 r = pose_rotation(pose);
    Cloud scan;
    for (std::size_t i = 30u * s; i < 30u * (s + 1); ++i) {
      scan.positions.push_back(r.transpose() * (world.positions[i] - shifts[s]));
      scan.normals.push_back(r.transpose() * world.normals[i]);
    }
    scan.extras.push_back({"confidence", "float", std::vector<double>(30, 0.5 * s)});
    const std::string name = "scan" + std::to_string(s) + ".ply";
    write_cloud(scan, dir.file(name));
    const auto& q = poses[s];
    std::ostringstream line;
    line.precision(17);
    line << "bmesh " << name << " " << shifts[s].x() << " " << shifts[s].y() << " " << shifts[s].z()
         << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
    conf += line.str();
  }
  iotest::write_bytes(dir.file("scans.conf"), conf);
  const Cloud merged = merge_stanford_conf(dir.file("scans.conf"));
  ASSERT_EQ(merged.size(), 90u);
  ASSERT_TRUE(merged.has_normals());
  double worst = 0, worst_normal = 0;
  for (std::size_t i = 0; i < 90; ++i) {
    worst = std::max(worst, (merged.positions[i] - world.positions[i]).norm());
    worst_normal = std::max(worst_normal, (merged.normals[i] - world.normals[i]).norm());
  }
  // Exact up to rounding (coordinates reach 1e3).
  EXPECT_LT(worst, 1e-11);
  EXPECT_LT(worst_normal, 1e-14);
  ASSERT_EQ(merged.extras.size(), 1u);  // every scan had it
  EXPECT_EQ(merged.extras[0].values.size(), 90u);
  EXPECT_EQ(merged.extras[0].values[89], 1.0);
}

TEST(StanfordMerge, ConfErrorsNameTheLine) {
  auto msg = [](const std::string& data) {
    return iotest::input_error([&] { read_stanford_conf_from_buffer(data, "x.conf"); });
  };
  EXPECT_NE(msg("bmesh a.ply 0 0 0 0 0 0\n").find("line 1"), std::string::npos);
  EXPECT_NE(msg("camera 0 0 0 0 0 0 1\nbmesh a.ply 0 0 0 0 0 0 2\n")
                .find("line 2: the quaternion has length 2"),
            std::string::npos);
  EXPECT_NE(msg("bmesh a.ply 0 0 nan 0 0 0 1\n").find("bad number 'nan'"), std::string::npos);
  EXPECT_NE(msg("mesh a.ply 0 0 0 0 0 0 1\n").find("expected 'camera' or 'bmesh'"),
            std::string::npos);
  EXPECT_NE(msg("camera 1 2 3 0 0 0 1\n").find("no bmesh lines"), std::string::npos);
  EXPECT_NE(msg("bmesh a.ply 0 0 0 0 0 0 1 9\n").find("more than 7 numbers"), std::string::npos);
  const auto scans =
      read_stanford_conf_from_buffer("# c\nbmesh a.ply 1 2 3 0 0 0.6 0.8\n", "ok.conf");
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].file, "a.ply");
  EXPECT_EQ(scans[0].translation, Vec3(1, 2, 3));
  EXPECT_NEAR(scans[0].rotation.z(), 0.6, 1e-15);
  // A missing scan names its path.
  iotest::TempDir dir;
  iotest::write_bytes(dir.file("m.conf"), "bmesh missing.ply 0 0 0 0 0 0 1\n");
  EXPECT_NE(
      iotest::input_error([&] { merge_stanford_conf(dir.file("m.conf")); }).find("missing.ply"),
      std::string::npos);
}
