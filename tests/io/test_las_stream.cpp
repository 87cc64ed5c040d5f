// The streaming LAS reader of tiled runs (open_point_reader on a .las): in chunks of any
// size it gives the in-core reader's positions bit for bit, and it refuses what the
// in-core reader refuses, with the same message.
#include "io_test_support.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/tiles.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>

using namespace pointjet;

namespace {

// n points on a UTM-sized grid, in LAS 1.<minor> format `format`, with a float extra
// (extra bytes: records longer than the format's) and a VLR before the points (and an
// EVLR after them in 1.4), so that the points start past the header.
Cloud las_cloud(int minor, int format, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  Cloud c;
  c.las = LasHeader{};
  c.las->version_minor = minor;
  c.las->point_format = format;
  c.las->scale = Vec3(0.001, 0.01, 0.0001);
  c.las->offset = Vec3(596000.25, 4243000.5, -50);
  c.las->vlrs.push_back({"LASF_Projection", 2112, "OGC WKT", std::string(777, 'w'), false});
  if (minor == 4) c.las->vlrs.push_back({"someone", 7, "an EVLR", std::string(300, 'e'), true});
  std::uniform_int_distribution<int> grid(-2000000000, 2000000000);
  ExtraProperty f{"amplitude", "float", {}};
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = double(grid(rng)) * c.las->scale[a] + c.las->offset[a];
    c.positions.push_back(p);
    f.values.push_back(float(i) / 3);
  }
  c.extras.push_back(std::move(f));
  return c;
}

// Every point of the stream, read `chunk` at a time.
Points stream_all(PointReader& r, std::size_t chunk) {
  Points all, part;
  while (r.read(part, chunk) > 0) {
    EXPECT_LE(part.size(), chunk);
    all.insert(all.end(), part.begin(), part.end());
  }
  return all;
}

void put_u(std::string& b, std::size_t at, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i, v >>= 8) b[at + std::size_t(i)] = char(v & 0xff);
}

// The messages of the in-core read and of opening the stream (then reading it whole).
std::pair<std::string, std::string> both_errors(const std::string& path) {
  const std::string core = iotest::input_error([&] { read_cloud(path); });
  const std::string stream = iotest::input_error([&] {
    auto r = open_point_reader(path);
    stream_all(*r, 1000);
  });
  return {core, stream};
}

TEST(LasStream, ChunksEqualTheInCoreReadBitForBit) {
  iotest::TempDir dir;
  // LAS 1.0 and 1.1 share 1.2's header: the 1.2 files are patched to them below.
  const std::pair<int, int> cases[] = {{2, 0}, {2, 1}, {2, 2}, {2, 3}, {3, 4},  {3, 5},
                                       {4, 6}, {4, 7}, {4, 8}, {4, 9}, {4, 10}, {4, 1}};
  for (auto [minor, format] : cases) {
    for (int as_minor :
         minor == 2 && format <= 1 ? std::vector<int>{0, 1, 2} : std::vector<int>{minor}) {
      SCOPED_TRACE("LAS 1." + std::to_string(as_minor) + " format " + std::to_string(format));
      const std::string path = dir.file("c.las");
      const Cloud c = las_cloud(minor, format, 1000, unsigned(17 * format + minor));
      write_cloud(c, path);
      if (as_minor != minor) {
        std::string b = iotest::read_bytes(path);
        b[25] = char(as_minor);
        iotest::write_bytes(path, b);
      }
      const Cloud core = read_cloud(path);
      ASSERT_EQ(core.size(), c.size());
      auto reader = open_point_reader(path);
      ASSERT_EQ(reader->size(), c.size());
      for (std::size_t chunk :
           {std::size_t(1), std::size_t(7), std::size_t(333), std::size_t(5000)}) {
        reader->rewind();
        const Points s = stream_all(*reader, chunk);
        ASSERT_EQ(s.size(), core.size()) << chunk;
        for (std::size_t i = 0; i < s.size(); ++i)
          for (int a = 0; a < 3; ++a) {
            // Bit for bit, and the grid's value (scale and offset applied).
            ASSERT_EQ(std::memcmp(&s[i][a], &core.positions[i][a], sizeof(double)), 0)
                << "chunk " << chunk << ", point " << i << ", axis " << a;
            ASSERT_EQ(s[i][a], c.positions[i][a]);
          }
      }
    }
  }
}

TEST(LasStream, RefusesWhatTheInCoreReaderRefusesWithItsMessage) {
  iotest::TempDir dir;
  const std::string path = dir.file("t.las");
  write_cloud(las_cloud(2, 3, 5, 1), path);
  const std::string good = iotest::read_bytes(path);
  // Every proper prefix of the file: truncated headers, VLRs and point records.
  for (std::size_t n = 0; n < good.size(); n += n < 300 ? 1 : 97) {
    iotest::write_bytes(path, good.substr(0, n));
    const auto [core, stream] = both_errors(path);
    ASSERT_NE(core, "") << n;
    ASSERT_EQ(stream, core) << n;
  }
  iotest::write_bytes(path, good.substr(0, good.size() - 1));
  EXPECT_NE(both_errors(path).second.find("truncated: the header says 5 points"),
            std::string::npos);
  // Malformed fields: scale 0, an undefined format, LASzip's compressed bit, the offset to
  // the points inside the header, a VLR past the points.
  auto edit = [&](std::size_t at, std::uint64_t v, int bytes) {
    std::string b = good;
    put_u(b, at, v, bytes);
    iotest::write_bytes(path, b);
    const auto [core, stream] = both_errors(path);
    EXPECT_NE(core, "");
    EXPECT_EQ(stream, core);
    return stream;
  };
  EXPECT_NE(edit(131, 0, 8).find("x scale factor"), std::string::npos);
  EXPECT_NE(edit(104, 11, 1).find("format 11"), std::string::npos);
  EXPECT_NE(edit(104, 0x83, 1).find("Python package"), std::string::npos);
  EXPECT_NE(edit(96, 100, 4).find("inside the 227-byte header"), std::string::npos);
  EXPECT_NE(edit(100, 9, 4).find("VLR"), std::string::npos);
  EXPECT_NE(edit(25, 7, 1).find("LAS version 1.7"), std::string::npos);
}

TEST(LasStream, AFileThatShrinksWhileReadIsAnInputError) {
  iotest::TempDir dir;
  const std::string path = dir.file("t.las");
  // Larger than the stream's buffer, so that the rest is read after the cut.
  write_cloud(las_cloud(4, 6, 100000, 2), path);
  auto reader = open_point_reader(path);
  Points part;
  ASSERT_EQ(reader->read(part, 10), 10u);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  const std::string why = iotest::input_error([&] { stream_all(*reader, 1000); });
  EXPECT_NE(why.find("truncated: the file ends inside point"), std::string::npos) << why;
}

TEST(LasStream, LazIsRefusedWithTheReason) {
  iotest::TempDir dir;
  const std::string path = dir.file("t.laz");
  write_cloud(las_cloud(4, 6, 10, 3), dir.file("t.las"));
  std::filesystem::copy_file(dir.file("t.las"), path);
  const std::string why = iotest::input_error([&] { open_point_reader(path); });
  EXPECT_NE(why.find("LAZ"), std::string::npos) << why;
  EXPECT_NE(why.find("Python package"), std::string::npos) << why;
}

}  // namespace
