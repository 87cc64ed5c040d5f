// Reader and writer limits found by the CLI's adversarial sweep: float fields never
// overflow to infinity, devices are refused, a finite point's NaN normal is an error,
// unknown PCD versions are refused, a 250-byte output name works, a merge never yields a
// non-finite point.
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include "io/io_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

using namespace pointjet;

namespace {

Cloud three_points(double far) {
  Cloud c;
  c.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, far, 0)};
  return c;
}

std::string written(const Cloud& c, FileFormat f, Precision p) {
  WriteOptions w;
  w.format = f;
  w.precision = p;
  w.pcd_encoding = PcdEncoding::Ascii;
  w.ply_encoding = PlyEncoding::Ascii;
  std::ostringstream out;
  write_cloud(c, out, w);
  return out.str();
}

TEST(IoHardening, FloatFieldsNeverOverflow) {
  // PCD writes float by default; a value beyond 3.4e38 makes it write double instead.
  const std::string small = written(three_points(2.0), FileFormat::Pcd, Precision::Auto);
  EXPECT_NE(small.find("SIZE 4 4 4"), std::string::npos) << small;
  const std::string big = written(three_points(1e42), FileFormat::Pcd, Precision::Auto);
  EXPECT_NE(big.find("SIZE 8 8 8"), std::string::npos) << big;
  const Cloud back = read_cloud_from_buffer(big, FileFormat::Pcd, "big.pcd");
  EXPECT_EQ(back.positions[2].y(), 1e42);
  // Float asked for: an error naming the value, for every format.
  for (FileFormat f : {FileFormat::Pcd, FileFormat::Ply, FileFormat::Xyz, FileFormat::Off}) {
    try {
      written(three_points(1e42), f, Precision::Float);
      ADD_FAILURE() << to_string(f) << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("point 2"), std::string::npos) << e.what();
    }
  }
  // Curvatures too (k1 = 1e40 on a tiny cloud).
  Cloud c = three_points(1.0);
  c.k1 = {0, 1e40, 0};
  c.k2 = {0, 0, 0};
  EXPECT_NE(written(c, FileFormat::Pcd, Precision::Auto).find("SIZE 8 8 8 8 8"), std::string::npos);
  EXPECT_THROW(written(c, FileFormat::Ply, Precision::Float), InputError);
  // Exactly the largest float still fits.
  EXPECT_NO_THROW(written(three_points(3.4028234663852886e38), FileFormat::Ply, Precision::Float));
}

TEST(IoHardening, DevicesAreRefused) {
  try {
    read_cloud("/dev/zero", FileFormat::Xyz);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_stanford_conf("/dev/zero"), InputError);
  iotest::TempDir dir;
  std::filesystem::create_directory(dir.file("scans.conf"));
  try {
    read_stanford_conf(dir.file("scans.conf"));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
}

TEST(IoHardening, NanNormalOfAFinitePointIsAnError) {
  EXPECT_THROW(read_cloud_from_buffer("0 0 0 nan 0 1\n1 0 0 0 0 1\n", FileFormat::Xyz, "a.xyz"),
               InputError);
  EXPECT_THROW(read_cloud_from_buffer("0 0 0 0 inf 1\n", FileFormat::Xyz, "a.xyz"), InputError);
  // A NaN point (organised clouds) may have a NaN normal: it is read and dropped later.
  const Cloud c =
      read_cloud_from_buffer("nan nan nan nan nan nan\n0 0 0 0 0 1\n", FileFormat::Xyz, "a.xyz");
  EXPECT_EQ(c.size(), 2u);
}

TEST(IoHardening, PcdVersions) {
  const std::string rest =
      "\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA "
      "ascii\n1 2 3\n";
  for (const char* v : {".7", "0.7", ".6", "0.5"})
    EXPECT_EQ(read_cloud_from_buffer(std::string("VERSION ") + v + rest, FileFormat::Pcd, "a.pcd")
                  .positions[0]
                  .z(),
              3.0)
        << v;
  for (const char* v : {"9", "0.8", "", "0.7 0.7"})
    EXPECT_THROW(
        read_cloud_from_buffer(std::string("VERSION ") + v + rest, FileFormat::Pcd, "a.pcd"),
        InputError)
        << v;
}

TEST(IoHardening, OutputNameOfNameMaxBytes) {
  iotest::TempDir dir;
  const std::string name = std::string(251, 'n') + ".ply";  // 255 bytes: NAME_MAX
  write_cloud(three_points(1.0), dir.file(name));
  EXPECT_EQ(read_cloud(dir.file(name)).size(), 3u);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{name});
}

TEST(IoHardening, MergeNeverYieldsANonFinitePoint) {
  iotest::TempDir dir;
  std::ofstream(dir.file("s.xyz")) << "1e308 0 0\n0 0 0\n";
  std::ofstream(dir.file("ok.conf")) << "bmesh s.xyz 0 0 0 0 0 0 1\n";
  EXPECT_EQ(merge_stanford_conf(dir.file("ok.conf")).size(), 2u);
  std::ofstream(dir.file("far.conf")) << "bmesh s.xyz 1e308 0 0 0 0 0 1\n";
  EXPECT_THROW(merge_stanford_conf(dir.file("far.conf")), InputError);
  std::ofstream(dir.file("n.xyz")) << "0 0 0\nnan 0 0\n";
  std::ofstream(dir.file("nan.conf")) << "bmesh n.xyz 0 0 0 0 0 0 1\n";
  EXPECT_THROW(merge_stanford_conf(dir.file("nan.conf")), InputError);
}

}  // namespace
