// LAS: round trips for every point format 0-10 in the versions that define them, files
// built here byte by byte from the ASPRS LAS 1.4 (R15) tables, extra bytes, the grid
// (scale and offset) the writer chooses, and malformed or truncated files.
#include "io_test_support.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>

using namespace pointjet;

namespace {

// The standard dimensions of each format, with the ranges the format holds (LAS 1.4
// tables 7-17), independent of the library's own tables.
struct DimRange {
  const char* name;
  double lo, hi;
  bool real;  // a float (gps_time, waveform locations)
};
std::vector<DimRange> dims_of(int format) {
  std::vector<DimRange> d;
  const bool legacy = format < 6;
  d.push_back({"intensity", 0, 65535, false});
  d.push_back({"return_number", 0, legacy ? 7.0 : 15.0, false});
  d.push_back({"number_of_returns", 0, legacy ? 7.0 : 15.0, false});
  d.push_back({"scan_direction_flag", 0, 1, false});
  d.push_back({"edge_of_flight_line", 0, 1, false});
  d.push_back({"classification", 0, legacy ? 31.0 : 255.0, false});
  d.push_back({"synthetic", 0, 1, false});
  d.push_back({"key_point", 0, 1, false});
  d.push_back({"withheld", 0, 1, false});
  if (!legacy) {
    d.push_back({"overlap", 0, 1, false});
    d.push_back({"scanner_channel", 0, 3, false});
    d.push_back({"scan_angle", -30000, 30000, false});
  } else {
    d.push_back({"scan_angle_rank", -90, 90, false});
  }
  d.push_back({"user_data", 0, 255, false});
  d.push_back({"point_source_id", 0, 65535, false});
  if (format != 0 && format != 2) d.push_back({"gps_time", 0, 6e8, true});
  if (format == 2 || format == 3 || format == 5 || format == 7 || format == 8 || format == 10)
    for (const char* c : {"red", "green", "blue"}) d.push_back({c, 0, 65535, false});
  if (format == 8 || format == 10) d.push_back({"nir", 0, 65535, false});
  if (format == 4 || format == 5 || format == 9 || format == 10) {
    d.push_back({"wavepacket_index", 0, 255, false});
    d.push_back({"wavepacket_offset", 0, 1e12, false});
    d.push_back({"wavepacket_size", 0, 4294967295.0, false});
    for (const char* c : {"return_point_wave_location", "x_t", "y_t", "z_t"})
      d.push_back({c, -1, 1, true});
  }
  return d;
}

// n points on the grid (scale, offset) with every standard dimension of `format` set to
// random values in its range; float dimensions hold floats where the format stores float.
Cloud las_cloud(int minor, int format, std::size_t n, unsigned seed = 3) {
  std::mt19937 rng(seed);
  Cloud c;
  c.las = LasHeader{};
  c.las->version_minor = minor;
  c.las->point_format = format;
  c.las->scale = Vec3(0.001, 0.001, 0.0001);
  c.las->offset = Vec3(596000, 4243000, -50);  // UTM-sized eastings and northings
  std::uniform_int_distribution<int> grid(-2000000000, 2000000000);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = double(grid(rng)) * c.las->scale[a] + c.las->offset[a];
    c.positions.push_back(p);
  }
  for (const DimRange& d : dims_of(format)) {
    ExtraProperty e{d.name, "double", {}};
    std::uniform_real_distribution<double> u(d.lo, d.hi);
    for (std::size_t i = 0; i < n; ++i) {
      double v = u(rng);
      const bool is_float = d.real && std::string(d.name) != "gps_time";
      e.values.push_back(is_float ? double(float(v)) : d.real ? v : std::nearbyint(v));
    }
    c.extras.push_back(std::move(e));
  }
  return c;
}

std::string las_bytes(const Cloud& c, Precision precision = Precision::Auto) {
  WriteOptions o;
  o.format = FileFormat::Las;
  o.precision = precision;
  std::ostringstream out;
  write_cloud(c, out, o);
  return out.str();
}

Cloud read_las_bytes(const std::string& bytes) {
  return read_cloud_from_buffer(bytes, FileFormat::Las, "t.las");
}

const ExtraProperty* extra(const Cloud& c, const std::string& name) {
  for (const auto& e : c.extras)
    if (e.name == name) return &e;
  return nullptr;
}

std::uint64_t u_at(const std::string& b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}
double d_at(const std::string& b, std::size_t at) {
  const std::uint64_t u = u_at(b, at, 8);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}
void put_u(std::string& b, std::size_t at, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i, v >>= 8) b[at + i] = static_cast<char>(v & 0xff);
}
void put_d(std::string& b, std::size_t at, double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, 8);
  put_u(b, at, u, 8);
}

// A LAS 1.2 file built from the specification's byte offsets: format 3, two points.
std::string handmade_12_format3() {
  std::string b(227 + 2 * 34, '\0');
  std::memcpy(&b[0], "LASF", 4);
  b[24] = 1;
  b[25] = 2;
  put_u(b, 94, 227, 2);      // header size
  put_u(b, 96, 227, 4);      // offset to point data
  b[104] = 3;                // point data format
  put_u(b, 105, 34, 2);      // record length
  put_u(b, 107, 2, 4);       // point count
  put_d(b, 131, 0.01);       // x scale
  put_d(b, 139, 0.01);       // y scale
  put_d(b, 147, 0.001);      // z scale
  put_d(b, 155, 596000.0);   // x offset
  put_d(b, 163, 4243000.0);  // y offset
  put_d(b, 171, 0.0);        // z offset
  for (int i = 0; i < 2; ++i) {
    const std::size_t r = 227 + 34 * std::size_t(i);
    put_u(b, r + 0, static_cast<std::uint32_t>(12345 + i), 4);
    put_u(b, r + 4, static_cast<std::uint32_t>(-678), 4);
    put_u(b, r + 8, 91011, 4);
    put_u(b, r + 12, 1000 + i, 2);  // intensity
    // return 2 of 3, scan direction 1, edge 0: bits 0-2, 3-5, 6, 7
    b[r + 14] = static_cast<char>(2 | (3 << 3) | (1 << 6));
    // class 17, synthetic 0, key point 1, withheld 1
    b[r + 15] = static_cast<char>(17 | (1 << 6) | (1 << 7));
    b[r + 16] = static_cast<char>(-12);  // scan angle rank
    b[r + 17] = 42;                      // user data
    put_u(b, r + 18, 777, 2);            // point source id
    put_d(b, r + 20, 123456.789 + i);    // gps time
    put_u(b, r + 28, 65535, 2);          // red
    put_u(b, r + 30, 256, 2);            // green
    put_u(b, r + 32, 7, 2);              // blue
  }
  return b;
}

}  // namespace

TEST(Las, EveryFormatRoundTripsEveryDimensionExactly) {
  const std::pair<int, int> cases[] = {{2, 0}, {2, 1}, {2, 2}, {2, 3}, {3, 4},  {3, 5},
                                       {4, 6}, {4, 7}, {4, 8}, {4, 9}, {4, 10}, {4, 1}};
  const std::size_t record[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  for (auto [minor, format] : cases) {
    SCOPED_TRACE("LAS 1." + std::to_string(minor) + " format " + std::to_string(format));
    const Cloud c = las_cloud(minor, format, 200);
    const std::string bytes = las_bytes(c);
    ASSERT_EQ(bytes.substr(0, 4), "LASF");
    EXPECT_EQ(bytes[25], minor);
    EXPECT_EQ(bytes[104], format);
    EXPECT_EQ(u_at(bytes, 105, 2), record[format]);  // no extra bytes
    EXPECT_EQ(u_at(bytes, 94, 2), minor == 4 ? 375u : minor == 3 ? 235u : 227u);
    // Point counts: the 64-bit field in 1.4, the legacy one where the format allows it.
    EXPECT_EQ(u_at(bytes, 107, 4), format < 6 ? 200u : 0u);
    if (minor == 4) {
      EXPECT_EQ(u_at(bytes, 247, 8), 200u);
    }
    const Cloud r = read_las_bytes(bytes);
    ASSERT_EQ(r.size(), c.size());
    for (std::size_t i = 0; i < c.size(); ++i) ASSERT_EQ(r.positions[i], c.positions[i]) << i;
    ASSERT_TRUE(r.las);
    EXPECT_EQ(r.las->version_minor, minor);
    EXPECT_EQ(r.las->point_format, format);
    EXPECT_EQ(r.las->scale, c.las->scale);
    EXPECT_EQ(r.las->offset, c.las->offset);
    ASSERT_EQ(r.extras.size(), c.extras.size());
    for (const ExtraProperty& e : c.extras) {
      const ExtraProperty* got = extra(r, e.name);
      ASSERT_TRUE(got) << e.name;
      EXPECT_EQ(got->values, e.values) << e.name;
    }
  }
}

TEST(Las, ReadsAFileBuiltFromTheSpecificationsOffsets) {
  const Cloud c = read_las_bytes(handmade_12_format3());
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c.positions[0].x(), 12345 * 0.01 + 596000);
  EXPECT_DOUBLE_EQ(c.positions[1].x(), 12346 * 0.01 + 596000);
  EXPECT_DOUBLE_EQ(c.positions[0].y(), -678 * 0.01 + 4243000);
  EXPECT_DOUBLE_EQ(c.positions[0].z(), 91011 * 0.001);
  const std::map<std::string, double> want = {{"intensity", 1000},
                                              {"return_number", 2},
                                              {"number_of_returns", 3},
                                              {"scan_direction_flag", 1},
                                              {"edge_of_flight_line", 0},
                                              {"classification", 17},
                                              {"synthetic", 0},
                                              {"key_point", 1},
                                              {"withheld", 1},
                                              {"scan_angle_rank", -12},
                                              {"user_data", 42},
                                              {"point_source_id", 777},
                                              {"gps_time", 123456.789},
                                              {"red", 65535},
                                              {"green", 256},
                                              {"blue", 7}};
  EXPECT_EQ(c.extras.size(), want.size());
  for (const auto& [name, v] : want) {
    const ExtraProperty* e = extra(c, name);
    ASSERT_TRUE(e) << name;
    EXPECT_EQ(e->values[0], v) << name;
  }
  EXPECT_EQ(extra(c, "intensity")->values[1], 1001);
  EXPECT_EQ(extra(c, "classification")->type, "uchar");
  EXPECT_EQ(extra(c, "scan_angle_rank")->type, "char");
  EXPECT_EQ(extra(c, "red")->type, "ushort");
  EXPECT_EQ(extra(c, "gps_time")->type, "double");
  // Written back: the same bytes for the points (the header names pointjet as the writer).
  const std::string again = las_bytes(c);
  EXPECT_EQ(again.substr(227), handmade_12_format3().substr(227));
  // Bounds in the header: max x, min x at 179 and 187.
  EXPECT_DOUBLE_EQ(d_at(again, 179), 12346 * 0.01 + 596000);
  EXPECT_DOUBLE_EQ(d_at(again, 187), 12345 * 0.01 + 596000);
  // Points by return (legacy): both are return 2.
  EXPECT_EQ(u_at(again, 111 + 4, 4), 2u);
}

TEST(Las, ExtendedFormatBitFieldsAreAtTheSpecificationsOffsets) {
  Cloud c = las_cloud(4, 6, 1);
  auto set = [&](const char* name, double v) {
    for (auto& e : c.extras)
      if (e.name == name) e.values[0] = v;
  };
  set("return_number", 9);
  set("number_of_returns", 12);
  set("synthetic", 1);
  set("key_point", 0);
  set("withheld", 1);
  set("overlap", 1);
  set("scanner_channel", 2);
  set("scan_direction_flag", 0);
  set("edge_of_flight_line", 1);
  set("classification", 200);
  set("scan_angle", -1234);
  set("gps_time", 1.5);
  const std::string b = las_bytes(c);
  const std::size_t r = u_at(b, 96, 4);
  EXPECT_EQ(static_cast<unsigned char>(b[r + 14]), 9 | (12 << 4));
  EXPECT_EQ(static_cast<unsigned char>(b[r + 15]), 1 | (1 << 2) | (1 << 3) | (2 << 4) | (1 << 7));
  EXPECT_EQ(static_cast<unsigned char>(b[r + 16]), 200);
  EXPECT_EQ(static_cast<std::int16_t>(u_at(b, r + 18, 2)), -1234);
  EXPECT_EQ(d_at(b, r + 22), 1.5);
  // Points by return in the 1.4 header: return 9 counted in slot 9.
  EXPECT_EQ(u_at(b, 255 + 8 * 8, 8), 1u);
}

TEST(Las, FieldsAndExtrasBecomeExtraBytesNamedAsPdalNamesThem) {
  Cloud c = iotest::full_cloud(50);
  c.extras.push_back({"label", "int", {}});
  c.extras.push_back({"segment", "uchar", {}});
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.extras[0].values.push_back(double(int(i) - 7));
    c.extras[1].values.push_back(double(i % 256));
  }
  for (Precision p : {Precision::Auto, Precision::Double}) {
    const std::string b = las_bytes(c, p);
    EXPECT_EQ(b[25], 4);
    EXPECT_EQ(b[104], 6);  // no colour: the smallest extended format
    const std::size_t field = p == Precision::Double ? 8 : 4;
    // NormalX NormalY NormalZ Curvature k1 k2 quality, label int, segment uchar.
    EXPECT_EQ(u_at(b, 105, 2), 30 + 7 * field + 4 + 1);
    EXPECT_NE(b.find("NormalX"), std::string::npos);
    EXPECT_NE(b.find("Curvature"), std::string::npos);
    const Cloud r = read_las_bytes(b);
    ASSERT_EQ(r.normals.size(), c.size());
    ASSERT_EQ(r.k1.size(), c.size());
    ASSERT_EQ(r.quality.size(), c.size());
    EXPECT_FALSE(extra(r, "Curvature"));  // derived from k1 and k2
    for (std::size_t i = 0; i < c.size(); ++i) {
      const double tol = p == Precision::Double ? 0 : 1e-6;
      EXPECT_NEAR(r.k1[i], c.k1[i], tol * 50);
      EXPECT_NEAR(r.k2[i], c.k2[i], tol * 5);
      EXPECT_NEAR(r.quality[i], c.quality[i], tol);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(r.normals[i][a], c.normals[i][a], tol);
    }
    EXPECT_EQ(extra(r, "label")->values, c.extras[0].values);
    EXPECT_EQ(extra(r, "label")->type, "int");
    EXPECT_EQ(extra(r, "segment")->values, c.extras[1].values);
    EXPECT_EQ(extra(r, "segment")->type, "uchar");
    // Return numbers default to 1 of 1 where the cloud has none.
    EXPECT_EQ(extra(r, "return_number")->values[0], 1);
    EXPECT_EQ(extra(r, "number_of_returns")->values[0], 1);
  }
}

TEST(Las, ScaledAndSixtyFourBitExtraBytesKeepTheirDescriptors) {
  // A 1.4 file whose extra bytes are a scaled int16 "amplitude" (0.01, offset 5) and an
  // int64 "tick": read, then written back from the cloud.
  Cloud c = las_cloud(4, 6, 20);
  std::string eb(2 * 192, '\0');
  eb[2] = 4;       // int16
  eb[3] = 8 | 16;  // scale and offset
  std::memcpy(&eb[4], "amplitude", 9);
  put_d(eb, 112, 0.01);
  put_d(eb, 136, 5.0);
  std::memcpy(&eb[160], "echo amplitude", 14);
  eb[192 + 2] = 8;  // int64
  std::memcpy(&eb[192 + 4], "tick", 4);
  c.las->vlrs.push_back({"LASF_Projection", 2112, "OGC WKT", "PROJCS[\"test\"]", false});
  c.las->vlrs.push_back({"LASF_Spec", 4, "extra bytes", eb, false});
  c.las->vlrs.push_back({"someone", 7, "an EVLR", std::string(300, 'e'), true});
  ExtraProperty amp{"amplitude", "double", {}}, tick{"tick", "double", {}};
  for (std::size_t i = 0; i < c.size(); ++i) {
    amp.values.push_back(double(int(i) * 37 - 300) * 0.01 + 5.0);
    tick.values.push_back(double(i) * 1e12 - 3);
  }
  c.extras.push_back(amp);
  c.extras.push_back(tick);
  const std::string b = las_bytes(c);
  EXPECT_EQ(u_at(b, 105, 2), 30u + 2 + 8);
  const Cloud r = read_las_bytes(b);
  EXPECT_EQ(extra(r, "amplitude")->values, amp.values);
  EXPECT_EQ(extra(r, "tick")->values, tick.values);
  ASSERT_TRUE(r.las);
  ASSERT_EQ(r.las->vlrs.size(), 3u);
  EXPECT_EQ(r.las->vlrs[0].data, "PROJCS[\"test\"]");
  EXPECT_EQ(r.las->vlrs[0].record_id, 2112);
  EXPECT_EQ(r.las->vlrs[1].data.substr(0, 192), eb.substr(0, 192));  // amplitude as it was
  EXPECT_TRUE(r.las->vlrs[2].extended);
  EXPECT_EQ(r.las->vlrs[2].data, std::string(300, 'e'));
  // A value the descriptor cannot hold (not on its 0.01 grid): written as double instead.
  // A value an integer descriptor cannot hold (a fraction for int64): double too.
  Cloud moved = r;
  for (auto& e : moved.extras) {
    if (e.name == "amplitude") e.values[0] += 0.001;
    if (e.name == "tick") e.values[1] = 2.5;
  }
  const Cloud r2 = read_las_bytes(las_bytes(moved));
  EXPECT_EQ(extra(r2, "amplitude")->values, extra(moved, "amplitude")->values);
  EXPECT_EQ(extra(r2, "tick")->values, extra(moved, "tick")->values);
  EXPECT_EQ(u_at(las_bytes(moved), 105, 2), 30u + 8 + 8);
}

TEST(Las, GridFromTheBoundsWhenTheCloudDidNotComeFromLas) {
  std::mt19937 rng(5);
  struct Case {
    Vec3 centre;
    double extent;
    std::size_t n;
    double scale;
  };
  // A bunny-sized model, a UTM tile and a planet-sized extent that 32 bits must fit. The
  // scale: a power of ten <= 1e-4 x (diagonal / sqrt(n)) and <= 1e-4, unless the extent
  // needs a coarser one (here 2e7 / 2^31 rounds up to 1e-2).
  for (const Case& k : {Case{Vec3(0.01, -0.1, 0.02), 0.15, 5000, 1e-7},
                        Case{Vec3(596700.5, 4243620.25, 120), 200, 20000, 1e-4},
                        Case{Vec3(0, 0, 0), 4e7, 1000, 1e-2}}) {
    std::uniform_real_distribution<double> u(-k.extent / 2, k.extent / 2);
    Cloud c;
    for (std::size_t i = 0; i < k.n; ++i)
      c.positions.push_back(k.centre + Vec3(u(rng), u(rng), u(rng)));
    const std::string b = las_bytes(c);
    const double scale = d_at(b, 131);
    EXPECT_EQ(d_at(b, 139), scale);
    EXPECT_EQ(scale, k.scale);
    const Cloud r = read_las_bytes(b);
    double worst = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
      worst = std::max(worst, (r.positions[i] - c.positions[i]).cwiseAbs().maxCoeff());
    // Half a step, and the rounding of the double x = X scale + offset.
    const double magnitude = k.centre.cwiseAbs().maxCoeff() + k.extent;
    EXPECT_LE(worst, scale / 2 + 8 * magnitude * 2.2e-16);
    EXPECT_GT(worst, scale / 4);  // the grid is no finer than chosen
  }
}

TEST(Las, KeepsTheFilesGridWhileThePointsFitIt) {
  Cloud c = las_cloud(2, 1, 100);
  for (auto& p : c.positions) p += Vec3(0.00031, -0.0004, 0.00002);  // a filter moved them
  Cloud r = read_las_bytes(las_bytes(c));
  EXPECT_EQ(r.las->scale, c.las->scale);
  EXPECT_EQ(r.las->offset, c.las->offset);
  for (std::size_t i = 0; i < c.size(); ++i)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(r.positions[i][a], c.positions[i][a], c.las->scale[a] / 2 + 8 * 5e6 * 2.2e-16);
  // Moved beyond 32 bits around the old offset: a new offset, the same scale.
  for (auto& p : c.positions) p.x() += 2e6;
  r = read_las_bytes(las_bytes(c));
  EXPECT_EQ(r.las->scale, c.las->scale);
  EXPECT_NE(r.las->offset.x(), c.las->offset.x());
}

TEST(Las, AFormatIsWidenedForDimensionsItLacks) {
  Cloud c = las_cloud(2, 0, 10);
  c.extras.push_back({"red", "ushort", std::vector<double>(10, 300)});
  const std::string b = las_bytes(c);
  EXPECT_EQ(b[104], 2);
  EXPECT_EQ(b[25], 2);
  c.extras.push_back({"nir", "ushort", std::vector<double>(10, 5)});
  const std::string b8 = las_bytes(c);
  EXPECT_EQ(b8[104], 8);
  EXPECT_EQ(b8[25], 4);
  // The scan angle in whole degrees becomes 0.006-degree steps.
  const Cloud r = read_las_bytes(b8);
  const auto& rank = extra(c, "scan_angle_rank")->values;
  const auto& angle = extra(r, "scan_angle")->values;
  for (std::size_t i = 0; i < 10; ++i) EXPECT_NEAR(angle[i] * 0.006, rank[i], 0.003);
  // A value no format holds is refused.
  for (auto& e : c.extras)
    if (e.name == "classification") e.values[0] = 256;
  EXPECT_NE(iotest::input_error([&] { las_bytes(c); }).find("'classification' of point 0"),
            std::string::npos);
}

TEST(Las, MalformedAndTruncatedFilesAreInputErrors) {
  const std::string good = handmade_12_format3();
  auto message = [](std::string b) { return iotest::input_error([&] { read_las_bytes(b); }); };
  // Every proper prefix of a valid file is an error, never a crash.
  for (std::size_t n = 0; n < good.size(); ++n) ASSERT_NE(message(good.substr(0, n)), "") << n;
  auto edit = [&](std::size_t at, std::uint64_t v, int bytes) {
    std::string b = good;
    put_u(b, at, v, bytes);
    return message(b);
  };
  EXPECT_NE(edit(0, 'X', 1).find("not a LAS file"), std::string::npos);
  EXPECT_NE(edit(24, 2, 1).find("LAS version 2.2"), std::string::npos);
  EXPECT_NE(edit(25, 5, 1).find("LAS version 1.5"), std::string::npos);
  EXPECT_NE(edit(94, 100, 2).find("header size 100"), std::string::npos);
  EXPECT_NE(edit(96, 100, 4).find("inside the 227-byte header"), std::string::npos);
  EXPECT_NE(edit(96, 100000, 4).find("truncated"), std::string::npos);
  EXPECT_NE(edit(104, 11, 1).find("format 11"), std::string::npos);
  EXPECT_NE(edit(104, 0x83, 1).find("Python package"), std::string::npos);
  EXPECT_NE(edit(105, 20, 2).find("shorter than the 34 bytes"), std::string::npos);
  EXPECT_NE(edit(107, 3, 4).find("truncated: the header says 3 points"), std::string::npos);
  EXPECT_NE(edit(100, 1, 4).find("VLR 1 of 1"), std::string::npos);
  {
    std::string b = good;
    put_d(b, 139, 0.0);
    EXPECT_NE(message(b).find("y scale factor"), std::string::npos);
    b = good;
    put_d(b, 171, NAN);
    EXPECT_NE(message(b).find("z offset"), std::string::npos);
  }
  // Extra bytes: a descriptor record of the wrong length, and descriptors that need more
  // bytes than the records have.
  Cloud c = las_cloud(4, 6, 3);
  c.extras.push_back({"f", "float", {1, 2, 3}});
  std::string b = las_bytes(c);
  const std::size_t vlr = 375;  // the only VLR, right after the header
  ASSERT_EQ(u_at(b, vlr + 18, 2), 4u);
  std::string bad = b;
  bad[vlr + 54 + 2] = 10;  // double: 8 bytes where the records have 4
  EXPECT_NE(message(bad).find("extra-bytes descriptors need more"), std::string::npos);
  bad = b;
  bad[vlr + 54 + 2] = 31;
  EXPECT_NE(message(bad).find("data type 31"), std::string::npos);
  bad = b;
  put_u(bad, vlr + 20, 191, 2);
  EXPECT_NE(message(bad), "");
  // 1.4: the two point counts disagree; EVLRs outside the file.
  bad = b;
  put_u(bad, 107, 2, 4);
  EXPECT_NE(message(bad).find("disagrees"), std::string::npos);
  bad = b;
  put_u(bad, 243, 1, 4);
  put_u(bad, 235, b.size() + 1, 8);
  EXPECT_NE(message(bad).find("EVLRs start"), std::string::npos);
  bad += std::string(10, '\0');  // room for less than an EVLR header
  put_u(bad, 235, b.size(), 8);
  EXPECT_NE(message(bad).find("truncated: EVLR 1 of 1"), std::string::npos);
}

TEST(Las, LazIsThePythonPackagesAndSaysSo) {
  iotest::TempDir dir;
  Cloud c;
  c.positions = {Vec3(1, 2, 3)};
  const std::string why = iotest::input_error([&] { write_cloud(c, dir.file("a.laz")); });
  EXPECT_NE(why.find("pointjet.read / pointjet.write with laspy and lazrs"), std::string::npos);
  EXPECT_NE(iotest::input_error([&] { file_format_from_string("laz"); }).find("Python"),
            std::string::npos);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Las, FilesAreDetectedByContentAndExtension) {
  iotest::TempDir dir;
  Cloud c = las_cloud(4, 7, 5);
  write_cloud(c, dir.file("a.las"));
  iotest::write_bytes(dir.file("a.bin"), iotest::read_bytes(dir.file("a.las")));
  EXPECT_EQ(read_cloud(dir.file("a.bin")).size(), 5u);
  EXPECT_EQ(file_format_from_path("X.LAS"), FileFormat::Las);
  EXPECT_EQ(file_format_from_string("las"), FileFormat::Las);
  EXPECT_STREQ(to_string(FileFormat::Las), "las");
  // NaN coordinates have no place on the grid.
  c.positions[2].y() = NAN;
  EXPECT_NE(iotest::input_error([&] { write_cloud(c, dir.file("b.las")); }).find("point 2"),
            std::string::npos);
}

TEST(Las, LidarTileConvertedFromPlyKeepsCoordinatesColourAndLabels) {
  const std::string path = std::string(PJ_SHARED_DATA_DIR) + "/lidar/b9_training.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no lidar data";
  const Cloud ply = read_cloud(path);
  iotest::TempDir dir;
  write_cloud(ply, dir.file("b9.las"));
  const std::string bytes = iotest::read_bytes(dir.file("b9.las"));
  EXPECT_EQ(bytes[104], 7);  // colour: format 7
  const double scale = d_at(bytes, 131);
  EXPECT_LE(scale, 1e-4);
  const Cloud las = read_cloud(dir.file("b9.las"));
  ASSERT_EQ(las.size(), ply.size());
  double worst = 0;
  for (std::size_t i = 0; i < ply.size(); ++i)
    worst = std::max(worst, (las.positions[i] - ply.positions[i]).cwiseAbs().maxCoeff());
  // Half a step, and the rounding of the double x = X scale + offset near 6e5.
  EXPECT_LE(worst, scale / 2 + 8 * 6e5 * 2.2e-16);
  for (const char* name : {"red", "green", "blue", "label"}) {
    ASSERT_TRUE(extra(ply, name)) << name;
    ASSERT_TRUE(extra(las, name)) << name;
    EXPECT_EQ(extra(las, name)->values, extra(ply, name)->values) << name;
  }
  EXPECT_EQ(extra(las, "label")->type, "int");
  // LAS to LAS again: the same bytes for the points.
  write_cloud(las, dir.file("again.las"));
  const std::string again = iotest::read_bytes(dir.file("again.las"));
  const std::size_t at = u_at(bytes, 96, 4), at2 = u_at(again, 96, 4);
  EXPECT_EQ(again.substr(at2), bytes.substr(at));
}
