// PLY: round trips in every encoding, every scalar type, carried-through properties,
// headers with comments/obj_info and extra elements, meshes.
#include "io/io_test_support.hpp"
#include "support/test_support.hpp"

#include <pointjet/io.hpp>

#include <cstring>
#include <sstream>

using namespace pointjet;

namespace {

std::string to_ply(const Cloud& c, PlyEncoding enc, Precision p = Precision::Auto,
                   bool d1 = false) {
  WriteOptions o;
  o.format = FileFormat::Ply;
  o.ply_encoding = enc;
  o.precision = p;
  o.principal_directions = d1;
  std::ostringstream out;
  write_cloud(c, out, o);
  return out.str();
}

void expect_same_points(const Points& a, const Points& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, (a[i] - b[i]).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, tol);
}

}  // namespace

TEST(Ply, RoundTripIsExactInEveryEncodingAtDoublePrecision) {
  const Cloud c = iotest::full_cloud(500);
  for (PlyEncoding enc :
       {PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian, PlyEncoding::Ascii}) {
    SCOPED_TRACE(static_cast<int>(enc));
    const std::string bytes = to_ply(c, enc, Precision::Auto, true);
    const Cloud r = read_cloud_from_buffer(bytes, FileFormat::Ply, "rt.ply");
    expect_same_points(r.positions, c.positions, 0.0);
    expect_same_points(r.normals, c.normals, 0.0);
    expect_same_points(r.d1, c.d1, 0.0);
    EXPECT_EQ(r.k1, c.k1);
    EXPECT_EQ(r.k2, c.k2);
    EXPECT_EQ(r.quality, c.quality);
    EXPECT_TRUE(r.extras.empty());
  }
}

TEST(Ply, FloatPrecisionRoundsToFloatOnly) {
  const Cloud c = iotest::full_cloud(300);
  for (PlyEncoding enc : {PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii}) {
    const Cloud r =
        read_cloud_from_buffer(to_ply(c, enc, Precision::Float), FileFormat::Ply, "f.ply");
    ASSERT_EQ(r.size(), c.size());
    for (std::size_t i = 0; i < c.size(); ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(r.positions[i][k], double(float(c.positions[i][k])));
  }
}

TEST(Ply, DefaultWriteIsBinaryLittleEndianWithFieldsAndD1OnlyOnRequest) {
  const Cloud c = iotest::full_cloud(10);
  const std::string plain = to_ply(c, WriteOptions{}.ply_encoding);
  EXPECT_NE(plain.find("format binary_little_endian 1.0\n"), std::string::npos);
  for (const char* p : {"double x\n", "double nx\n", "double nz\n", "double k1\n", "double k2\n",
                        "double quality\n"})
    EXPECT_NE(plain.find(std::string("property ") + p), std::string::npos) << p;
  EXPECT_EQ(plain.find("d1x"), std::string::npos);
  EXPECT_NE(to_ply(c, PlyEncoding::BinaryLittleEndian, Precision::Auto, true)
                .find("property double d1x\n"),
            std::string::npos);
  // Header + 10 points of 3+3+2+1 doubles.
  const std::size_t header = plain.find("end_header\n") + 11;
  EXPECT_EQ(plain.size() - header, 10u * 9u * 8u);
}

TEST(Ply, BigEndianBytesAreDecodedAsWritten) {
  // Hand-made file: x y z as big-endian floats (1.5, -2, 0.25), an int and a ushort.
  std::string data =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nproperty int id\nproperty ushort tag\nend_header\n";
  const unsigned char be[] = {0x3f, 0xc0, 0, 0,    0xc0, 0x00, 0,    0,    0x3e,
                              0x80, 0,    0, 0xff, 0xff, 0xff, 0xfe, 0x12, 0x34};
  data.append(reinterpret_cast<const char*>(be), sizeof be);
  const Cloud c = read_cloud_from_buffer(data, FileFormat::Ply, "be.ply");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.positions[0], Vec3(1.5, -2.0, 0.25));
  ASSERT_EQ(c.extras.size(), 2u);
  EXPECT_EQ(c.extras[0].name, "id");
  EXPECT_EQ(c.extras[0].type, "int");
  EXPECT_EQ(c.extras[0].values[0], -2.0);
  EXPECT_EQ(c.extras[1].values[0], double(0x1234));
}

TEST(Ply, EveryScalarTypeAndAliasReadsAndIsCarriedThrough) {
  // One property per type name; aliases come back under the classic name.
  const std::vector<std::pair<std::string, std::string>> types = {
      {"char", "char"},   {"int8", "char"},     {"uchar", "uchar"},   {"uint8", "uchar"},
      {"short", "short"}, {"int16", "short"},   {"ushort", "ushort"}, {"uint16", "ushort"},
      {"int", "int"},     {"int32", "int"},     {"uint", "uint"},     {"uint32", "uint"},
      {"float", "float"}, {"float32", "float"}, {"double", "double"}, {"float64", "double"}};
  // Extreme values per classic type.
  auto extreme = [](const std::string& t, int row) -> std::string {
    if (t == "char") return row ? "-128" : "127";
    if (t == "uchar") return row ? "0" : "255";
    if (t == "short") return row ? "-32768" : "32767";
    if (t == "ushort") return row ? "0" : "65535";
    if (t == "int") return row ? "-2147483648" : "2147483647";
    if (t == "uint") return row ? "0" : "4294967295";
    if (t == "float") return row ? "-3.4028234663852886e+38" : "1.1754943508222875e-38";
    return row ? "-1.7976931348623157e+308" : "4.9406564584124654e-324";
  };
  std::string header =
      "ply\nformat ascii 1.0\ncomment every type\nobj_info made by hand\nelement vertex 2\n"
      "property float x\nproperty float y\nproperty float z\n";
  for (std::size_t i = 0; i < types.size(); ++i)
    header += "property " + types[i].first + " p" + std::to_string(i) + "\n";
  header += "end_header\n";
  std::string body;
  for (int row = 0; row < 2; ++row) {
    body += "1 2 3";
    for (const auto& t : types) body += " " + extreme(t.second, row);
    body += "\n";
  }
  const Cloud c = read_cloud_from_buffer(header + body, FileFormat::Ply, "types.ply");
  ASSERT_EQ(c.extras.size(), types.size());
  for (std::size_t i = 0; i < types.size(); ++i) {
    EXPECT_EQ(c.extras[i].type, types[i].second);
    for (int row = 0; row < 2; ++row)
      EXPECT_EQ(c.extras[i].values[row],
                std::strtod(extreme(types[i].second, row).c_str(), nullptr))
          << types[i].first;
  }
  // Written back in every encoding with their own types, and read again unchanged.
  for (PlyEncoding enc :
       {PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian, PlyEncoding::Ascii}) {
    const std::string out = to_ply(c, enc);
    for (std::size_t i = 0; i < types.size(); ++i)
      EXPECT_NE(out.find("property " + types[i].second + " p" + std::to_string(i) + "\n"),
                std::string::npos);
    const Cloud r = read_cloud_from_buffer(out, FileFormat::Ply, "types2.ply");
    ASSERT_EQ(r.extras.size(), c.extras.size());
    for (std::size_t i = 0; i < types.size(); ++i) {
      EXPECT_EQ(r.extras[i].type, c.extras[i].type);
      EXPECT_EQ(r.extras[i].values, c.extras[i].values) << types[i].first;
    }
  }
}

TEST(Ply, KnownNamesMapToFieldsIncludingPclNormals) {
  const std::string data =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty "
      "double z\n"
      "property float normal_x\nproperty float normal_y\nproperty float normal_z\nproperty float "
      "k1\n"
      "property float k2\nproperty float quality\nproperty float d1x\nproperty float d1y\nproperty "
      "float d1z\n"
      "property uchar red\nend_header\n"
      "0 0 0 0 0 1 2 -1 0.5 1 0 0 200\n1 2 3 0 1 0 3 1 0.25 0 0 1 17\n";
  const Cloud c = read_cloud_from_buffer(data, FileFormat::Ply, "named.ply");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.normals[1], Vec3(0, 1, 0));
  EXPECT_EQ(c.k1, (std::vector<double>{2, 3}));
  EXPECT_EQ(c.k2, (std::vector<double>{-1, 1}));
  EXPECT_EQ(c.quality, (std::vector<double>{0.5, 0.25}));
  EXPECT_EQ(c.d1[1], Vec3(0, 0, 1));
  ASSERT_EQ(c.extras.size(), 1u);
  EXPECT_EQ(c.extras[0].name, "red");
  EXPECT_EQ(c.extras[0].values, (std::vector<double>{200, 17}));
}

TEST(Ply, IncompleteGroupStaysAnExtraAndFieldsReplaceSameNamedExtras) {
  const std::string data =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nend_header\n1 2 3 0.5 0.25\n";
  Cloud c = read_cloud_from_buffer(data, FileFormat::Ply, "partial.ply");
  EXPECT_FALSE(c.has_normals());
  ASSERT_EQ(c.extras.size(), 2u);
  EXPECT_EQ(c.extras[0].name, "nx");
  c.normals = {Vec3(0, 0, 1)};
  const std::string out = to_ply(c, PlyEncoding::Ascii);
  EXPECT_EQ(out.find("property float nx"), std::string::npos);  // the field's nx wins
  const Cloud r = read_cloud_from_buffer(out, FileFormat::Ply, "again.ply");
  EXPECT_EQ(r.normals[0], Vec3(0, 0, 1));
  EXPECT_TRUE(r.extras.empty());
}

TEST(Ply, ExtraElementsAndListPropertiesAreReadPast) {
  // Like the Stanford scans: range_grid lists between and after, in ascii and binary.
  const std::string ascii =
      "ply\nformat ascii 1.0\nobj_info num_cols 2\nelement vertex 3\nproperty float x\nproperty "
      "float y\n"
      "property float z\nproperty list uchar float weights\nelement range_grid 4\n"
      "property list uchar int vertex_indices\nelement camera 1\nproperty float fov\nend_header\n"
      "1 2 3 2 0.5 0.5\n4 5 6 0\n7 8 9 1 1\n1 0\n0\n1 2\n1 1\n45\n";
  const Cloud a = read_cloud_from_buffer(ascii, FileFormat::Ply, "grid.ply");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.positions[2], Vec3(7, 8, 9));
  EXPECT_TRUE(a.extras.empty());

  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement range_grid 3\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  auto f32 = [&](float v) { bin.append(reinterpret_cast<const char*>(&v), 4); };
  auto i32 = [&](int v) { bin.append(reinterpret_cast<const char*>(&v), 4); };
  f32(1);
  f32(2);
  f32(3);
  f32(-1);
  f32(-2);
  f32(-3);
  bin += '\1';
  i32(0);
  bin += '\0';
  bin += '\2';
  i32(1);
  i32(0);
  const Cloud b = read_cloud_from_buffer(bin, FileFormat::Ply, "grid.bin.ply");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b.positions[1], Vec3(-1, -2, -3));
}

TEST(Ply, MeshWithPolygonsBecomesTriangleFansAndRoundTrips) {
  const std::string data =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_index\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n4 0 1 2 3\n3 0 1 4\n";
  const Mesh m = read_mesh_from_buffer(data, FileFormat::Ply, "quad.ply");
  ASSERT_EQ(m.faces.size(), 3u);
  EXPECT_EQ(m.faces[0], (std::array<Index, 3>{0, 1, 2}));
  EXPECT_EQ(m.faces[1], (std::array<Index, 3>{0, 2, 3}));
  EXPECT_EQ(m.faces[2], (std::array<Index, 3>{0, 1, 4}));

  iotest::TempDir dir;
  for (PlyEncoding enc :
       {PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian, PlyEncoding::Ascii}) {
    WriteOptions o;
    o.ply_encoding = enc;
    write_mesh(m, dir.file("m.ply"), o);
    const Mesh r = read_mesh(dir.file("m.ply"));
    EXPECT_EQ(r.vertices, m.vertices);
    EXPECT_EQ(r.faces, m.faces);
  }
}

TEST(Ply, NanAndInfAreReadForTheCallerToValidate) {
  const std::string data =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\nnan 0 0\n1 inf -inf\n";
  const Cloud c = read_cloud_from_buffer(data, FileFormat::Ply, "nan.ply");
  EXPECT_TRUE(std::isnan(c.positions[0].x()));
  EXPECT_TRUE(std::isinf(c.positions[1].y()));
  EXPECT_LT(c.positions[1].z(), 0);
}

TEST(Ply, CrlfHeadersAndDataAreAccepted) {
  const std::string data =
      "ply\r\nformat ascii 1.0\r\nelement vertex 1\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nend_header\r\n1 2 3\r\n";
  EXPECT_EQ(read_cloud_from_buffer(data, FileFormat::Ply, "crlf.ply").positions[0], Vec3(1, 2, 3));
}

TEST(Ply, BunnyScansReadWithTheirCounts) {
  const std::string root = pjtest::shared_data_dir();
  if (root.empty()) GTEST_SKIP() << "../shared/data is absent";
  // Vertex counts from the headers of the Stanford scans; 362,272 in all.
  const std::vector<std::pair<std::string, std::size_t>> scans = {
      {"bun000", 40256}, {"bun045", 40097}, {"bun090", 30379}, {"bun180", 40251},
      {"bun270", 31701}, {"bun315", 35336}, {"chin", 37738},   {"ear_back", 32193},
      {"top2", 38298},   {"top3", 36023}};
  std::size_t total = 0;
  for (const auto& [name, count] : scans) {
    const Cloud c = read_cloud(root + "/stanford-bunny/scans/" + name + ".ply");
    EXPECT_EQ(c.size(), count) << name;
    EXPECT_TRUE(c.extras.empty());
    total += c.size();
  }
  EXPECT_EQ(total, 362272u);
  pjtest::report("bunny scan points read", double(total));
  const Mesh zipper = read_mesh(root + "/stanford-bunny/reconstruction/bun_zipper.ply");
  EXPECT_EQ(zipper.vertices.size(), 35947u);
  EXPECT_EQ(zipper.faces.size(), 69451u);
}
