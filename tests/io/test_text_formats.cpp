// XYZ, OFF and PCD: round trips, the variants found in the wild, meshes from the shared data.
#include "io/io_test_support.hpp"
#include "support/test_support.hpp"

#include <pointjet/io.hpp>

#include <cstring>
#include <sstream>

using namespace pointjet;

namespace {

std::string write_to_string(const Cloud& c, FileFormat f, WriteOptions o = {}) {
  o.format = f;
  std::ostringstream out;
  write_cloud(c, out, o);
  return out.str();
}

}  // namespace

TEST(Xyz, ThreeAndSixColumnsRoundTripExactly) {
  Cloud c = iotest::full_cloud(200);
  const Cloud r6 =
      read_cloud_from_buffer(write_to_string(c, FileFormat::Xyz), FileFormat::Xyz, "n.xyz");
  EXPECT_EQ(r6.positions, c.positions);
  EXPECT_EQ(r6.normals, c.normals);
  EXPECT_FALSE(r6.has_curvatures());  // XYZ holds positions and normals only
  c.normals.clear();
  const std::string three = write_to_string(c, FileFormat::Xyz);
  EXPECT_EQ(std::count(three.begin(), three.end(), '\n'), 200);
  const Cloud r3 = read_cloud_from_buffer(three, FileFormat::Xyz, "p.xyz");
  EXPECT_EQ(r3.positions, c.positions);
  EXPECT_FALSE(r3.has_normals());
}

TEST(Xyz, CommentsBlankLinesTabsAndCrlfAreAccepted) {
  const Cloud c = read_cloud_from_buffer("# exported\n\n1\t2 3\r\n  4 5 +6  \n# end\n",
                                         FileFormat::Xyz, "c.xyz");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.positions[1], Vec3(4, 5, 6));
}

TEST(Off, MeshRoundTripAndCloudFromVertices) {
  Mesh m;
  m.vertices = iotest::full_cloud(30).positions;
  for (Index i = 0; i + 2 < 30; ++i) m.faces.push_back({i, i + 1, i + 2});
  iotest::TempDir dir;
  write_mesh(m, dir.file("m.off"));
  const Mesh r = read_mesh(dir.file("m.off"));
  EXPECT_EQ(r.vertices, m.vertices);
  EXPECT_EQ(r.faces, m.faces);
  const Cloud c = read_cloud(dir.file("m.off"));
  EXPECT_EQ(c.positions, m.vertices);
  // A cloud written as OFF has no faces.
  write_cloud(c, dir.file("c.off"));
  EXPECT_TRUE(read_mesh(dir.file("c.off")).faces.empty());
}

TEST(Off, VariantsCountsOnTheMagicLineNoffCoffPolygonsComments) {
  const Mesh a = read_mesh_from_buffer(
      "OFF 4 1 0\n# a quad\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", FileFormat::Off, "quad.off");
  ASSERT_EQ(a.faces.size(), 2u);
  EXPECT_EQ(a.faces[1], (std::array<Index, 3>{0, 2, 3}));
  const Cloud n =
      read_cloud_from_buffer("NOFF\n2 0 0\n0 0 0 0 0 1\n1 0 0 0 1 0\n", FileFormat::Off, "n.off");
  ASSERT_TRUE(n.has_normals());
  EXPECT_EQ(n.normals[1], Vec3(0, 1, 0));
  const Mesh c = read_mesh_from_buffer(
      "COFF\n3 1 3\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n"
      "3 0 1 2 0.5 0.5 0.5\n",
      FileFormat::Off, "c.off");
  EXPECT_EQ(c.vertices[2], Vec3(0, 1, 0));
  EXPECT_EQ(c.faces.size(), 1u);
}

TEST(Off, SharedMeshesReadWithTheirCounts) {
  const std::string root = pjtest::shared_data_dir();
  if (root.empty()) GTEST_SKIP() << "../shared/data is absent";
  const Mesh f = read_mesh(root + "/meshes/fandisk.off");
  EXPECT_EQ(f.vertices.size(), 6475u);
  EXPECT_EQ(f.faces.size(), 12946u);
  const Mesh a = read_mesh(root + "/meshes/armadillo.off");
  EXPECT_EQ(a.vertices.size(), 26002u);
  EXPECT_EQ(a.faces.size(), 52000u);
  // Every face of a closed mesh: each edge is shared by exactly two faces (V - E + F = 2).
  std::size_t edges = f.faces.size() * 3 / 2;
  EXPECT_EQ(long(f.vertices.size()) - long(edges) + long(f.faces.size()), 2);
}

TEST(Pcd, AsciiAndBinaryRoundTripFieldsAndExtras) {
  Cloud c = iotest::full_cloud(100);
  c.extras.push_back({"intensity", "ushort", {}});
  for (std::size_t i = 0; i < c.size(); ++i) c.extras.back().values.push_back(double(i * 600));
  for (PcdEncoding enc : {PcdEncoding::Binary, PcdEncoding::Ascii}) {
    for (Precision p : {Precision::Auto, Precision::Double}) {
      WriteOptions o;
      o.pcd_encoding = enc;
      o.precision = p;
      o.principal_directions = true;
      const std::string bytes = write_to_string(c, FileFormat::Pcd, o);
      EXPECT_NE(
          bytes.find(
              "FIELDS x y z normal_x normal_y normal_z k1 k2 quality d1x d1y d1z intensity\n"),
          std::string::npos);
      const Cloud r = read_cloud_from_buffer(bytes, FileFormat::Pcd, "rt.pcd");
      ASSERT_EQ(r.size(), c.size());
      for (std::size_t i = 0; i < c.size(); ++i) {
        // Auto writes float (PCL's point types), Double is exact.
        auto same = [&](double got, double want) {
          EXPECT_EQ(got, p == Precision::Double ? want : double(float(want)));
        };
        for (int k = 0; k < 3; ++k) {
          same(r.positions[i][k], c.positions[i][k]);
          same(r.normals[i][k], c.normals[i][k]);
          same(r.d1[i][k], c.d1[i][k]);
        }
        same(r.k1[i], c.k1[i]);
        same(r.quality[i], c.quality[i]);
      }
      ASSERT_EQ(r.extras.size(), 1u);
      EXPECT_EQ(r.extras[0].type, "ushort");
      EXPECT_EQ(r.extras[0].values, c.extras[0].values);
    }
  }
}

TEST(Pcd, PclStyleHeaderWithPaddingArraysAndRgb) {
  // PCL's PointXYZRGBNormal-like layout: padding "_" fields, a float-packed rgb, and an
  // array field of COUNT 2.
  std::string data =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
      "FIELDS x y z _ rgb h\nSIZE 4 4 4 1 4 2\nTYPE F F F U U I\nCOUNT 1 1 1 4 1 2\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  auto f32 = [&](float v) { data.append(reinterpret_cast<const char*>(&v), 4); };
  auto u32 = [&](std::uint32_t v) { data.append(reinterpret_cast<const char*>(&v), 4); };
  auto i16 = [&](std::int16_t v) { data.append(reinterpret_cast<const char*>(&v), 2); };
  for (int i = 0; i < 2; ++i) {
    f32(1.f + i);
    f32(2.f);
    f32(3.f);
    data.append(4, '\xAA');  // padding
    u32(0x00ff8000u + i);
    i16(-7);
    i16(static_cast<std::int16_t>(i));
  }
  const Cloud c = read_cloud_from_buffer(data, FileFormat::Pcd, "pcl.pcd");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.positions[1], Vec3(2, 2, 3));
  ASSERT_EQ(c.extras.size(), 3u);
  EXPECT_EQ(c.extras[0].name, "rgb");
  EXPECT_EQ(c.extras[0].values[1], double(0x00ff8001u));
  EXPECT_EQ(c.extras[1].name, "h_0");
  EXPECT_EQ(c.extras[1].values[0], -7);
  EXPECT_EQ(c.extras[2].name, "h_1");
  EXPECT_EQ(c.extras[2].values[1], 1);
}

TEST(Pcd, AsciiWithNanPointsAsPclWritesThem) {
  const std::string data =
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
      "POINTS 3\nDATA ascii\n1 2 3\nnan nan nan\n4 5 6\n";
  const Cloud c = read_cloud_from_buffer(data, FileFormat::Pcd, "nan.pcd");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_TRUE(std::isnan(c.positions[1].x()));
}

TEST(Formats, DetectionByContentAndByExtension) {
  EXPECT_EQ(detect_file_format("ply\nformat ascii 1.0\n"), FileFormat::Ply);
  EXPECT_EQ(detect_file_format("OFF\n3 1 0\n"), FileFormat::Off);
  EXPECT_EQ(detect_file_format("# .PCD v0.7\nVERSION 0.7\n"), FileFormat::Pcd);
  EXPECT_EQ(detect_file_format("FIELDS x y z\n"), FileFormat::Pcd);
  EXPECT_EQ(detect_file_format("# hi\n1 2 3\n"), FileFormat::Xyz);
  EXPECT_EQ(detect_file_format("hello world\n"), FileFormat::Auto);
  EXPECT_EQ(file_format_from_path("a/b.PLY"), FileFormat::Ply);
  EXPECT_EQ(file_format_from_path("x.pcd"), FileFormat::Pcd);
  EXPECT_NE(iotest::input_error([] { file_format_from_path("points.e57"); }).find("points.e57"),
            std::string::npos);
  EXPECT_EQ(file_format_from_string("OFF"), FileFormat::Off);
  EXPECT_FALSE(iotest::input_error([] { file_format_from_string("obj"); }).empty());
  // A .txt XYZ file is read by content.
  iotest::TempDir dir;
  iotest::write_bytes(dir.file("p.txt"), "1 2 3\n4 5 6\n");
  EXPECT_EQ(read_cloud(dir.file("p.txt")).size(), 2u);
  // A PLY file named .xyz is still read as PLY: content wins.
  WriteOptions o;
  o.format = FileFormat::Ply;
  write_cloud(iotest::full_cloud(5), dir.file("odd.xyz"), o);
  EXPECT_EQ(read_cloud(dir.file("odd.xyz")).k1.size(), 5u);
}

TEST(Formats, StreamsReadAndWriteAndNeedAnExplicitFormat) {
  const Cloud c = iotest::full_cloud(50);
  std::stringstream io;
  WriteOptions o;
  o.format = FileFormat::Pcd;
  write_cloud(c, io, o);
  const Cloud r = read_cloud(io, FileFormat::Auto, "stdin");
  ASSERT_EQ(r.size(), 50u);
  EXPECT_EQ(r.positions[7].x(), double(float(c.positions[7].x())));
  std::ostringstream out;
  EXPECT_NE(
      iotest::input_error([&] { write_cloud(c, out, WriteOptions{}); }).find("explicit format"),
      std::string::npos);
  std::istringstream junk("not a cloud");
  EXPECT_NE(iotest::input_error([&] {
              read_cloud(junk, FileFormat::Auto, "stdin");
            }).find("stdin: unknown file format"),
            std::string::npos);
}
