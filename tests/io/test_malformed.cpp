// Every reader rejects malformed input with InputError naming the file, the line or byte
// offset, and what was wrong.
#include "io/io_test_support.hpp"

#include <pointjet/io.hpp>

using namespace pointjet;

namespace {

struct Case {
  const char* label;
  FileFormat format;
  std::string data;
  std::vector<std::string> expect;  // substrings of the message
  bool mesh = false;
};

const std::string kPlyHead =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float "
    "z\n";
const std::string kBinHead =
    "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float "
    "y\nproperty float z\nend_header\n";
const std::string kPcdHead =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";

std::vector<Case> cases() {
  return {
      // PLY header
      {"ply magic", FileFormat::Ply, "plx\nformat ascii 1.0\n", {"bad.ply", "not a PLY file"}},
      {"ply format",
       FileFormat::Ply,
       "ply\nformat binary_middle_endian 1.0\nend_header\n",
       {"line 2", "unknown PLY format", "binary_middle_endian"}},
      {"ply version",
       FileFormat::Ply,
       "ply\nformat ascii 2.0\nend_header\n",
       {"line 2", "version"}},
      {"ply no format",
       FileFormat::Ply,
       "ply\nelement vertex 0\nproperty float x\nend_header\n",
       {"no format line"}},
      {"ply no end_header", FileFormat::Ply, kPlyHead, {"line 6", "no end_header"}},
      {"ply keyword",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelemnt vertex 3\n",
       {"line 3", "unknown PLY header keyword", "elemnt"}},
      {"ply type",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\n",
       {"line 4", "unknown property type", "float128"}},
      {"ply list count type",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n",
       {"line 4", "count type"}},
      {"ply property first",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nproperty float x\n",
       {"line 3", "before any element"}},
      {"ply bad element count",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex -4\n",
       {"line 3", "bad element count"}},
      {"ply duplicate property",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n",
       {"line 5", "declared twice"}},
      {"ply no vertex",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nend_header\n",
       {"no vertex element"}},
      {"ply no xyz",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
       {"no x, y and z"}},
      // PLY ascii data
      {"ply ascii truncated",
       FileFormat::Ply,
       kPlyHead + "end_header\n1 2 3\n",
       {"line 8", "truncated", "vertex 1 of 2"}},
      {"ply ascii short record",
       FileFormat::Ply,
       kPlyHead + "end_header\n1 2 3\n4 5\n",
       {"line 9", "too few values", "vertex 1 of 2", "'z'"}},
      {"ply ascii long record",
       FileFormat::Ply,
       kPlyHead + "end_header\n1 2 3 4\n4 5 6\n",
       {"line 8", "more values than the header declares"}},
      {"ply ascii bad number",
       FileFormat::Ply,
       kPlyHead + "end_header\n1 2 3\n4 x5 6\n",
       {"line 9", "bad number", "'x5'", "'y'"}},
      {"ply ascii int range",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty "
       "float z\n"
       "property uchar c\nend_header\n1 2 3 256\n",
       {"line 9", "bad number", "'256'", "uchar"}},
      {"ply ascii fraction for int",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty "
       "float z\n"
       "property int c\nend_header\n1 2 3 1.5\n",
       {"line 9", "bad number", "'1.5'"}},
      {"ply ascii float overflow",
       FileFormat::Ply,
       kPlyHead + "end_header\n1 2 3\n4 5 1e39\n",
       {"line 9", "'1e39'"}},
      {"ply ascii trailing data",
       FileFormat::Ply,
       kPlyHead + "end_header\n1 2 3\n4 5 6\n7 8 9\n",
       {"line 10", "data after the last element"}},
      {"ply ascii count too large",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float "
       "y\nproperty float z\n"
       "end_header\n1 2 3\n",
       {"counts disagree"}},
      // PLY binary data
      {"ply binary truncated",
       FileFormat::Ply,
       kBinHead + std::string(20, '\0'),
       {"byte 115", "truncated", "2 vertex records", "20 bytes"}},
      {"ply binary trailing",
       FileFormat::Ply,
       kBinHead + std::string(26, '\0'),
       {"byte 139", "2 bytes after"}},
      {"ply binary list too long",
       FileFormat::Ply,
       "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float "
       "y\n"
       "property float z\nelement grid 1\nproperty list uchar int idx\nend_header\n" +
           std::string(1, '\xff') + "abcd",
       {"byte", "list 'idx'", "255 items"}},
      {"ply face index",
       FileFormat::Ply,
       kPlyHead + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
                  "0\n3 0 1 2\n",
       {"line 12", "vertex index 2 is outside [0, 2)"},
       true},
      {"ply face too small",
       FileFormat::Ply,
       kPlyHead + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
                  "0\n2 0 1\n",
       {"line 12", "at least 3"},
       true},
      {"ply too many vertices",
       FileFormat::Ply,
       "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n",
       {"too many vertices"}},
      {"ply mesh without faces",
       FileFormat::Ply,
       kPlyHead + "end_header\n0 0 0\n1 1 1\n",
       {"no face element"},
       true},
      // XYZ
      {"xyz columns", FileFormat::Xyz, "1 2 3 4\n", {"bad.xyz", "line 1", "3 (x y z) or 6"}},
      {"xyz changing columns",
       FileFormat::Xyz,
       "1 2 3\n# c\n1 2 3 4 5 6\n",
       {"line 3", "expected 3 columns"}},
      {"xyz bad number",
       FileFormat::Xyz,
       "1 2 3\n1 2 3..\n",
       {"line 2", "bad number", "'3..'", "column 3"}},
      {"xyz empty", FileFormat::Xyz, "# nothing\n\n", {"no points"}},
      // OFF
      {"off magic", FileFormat::Off, "OBJ\n", {"bad.off", "line 1", "not an OFF file"}},
      {"off empty", FileFormat::Off, "", {"it is empty"}},
      {"off counts", FileFormat::Off, "OFF\n3 x 0\n", {"line 2", "counts"}},
      {"off counts too large", FileFormat::Off, "OFF\n3000 0 0\n0 0 0\n", {"line 2", "cannot fit"}},
      {"off truncated vertices",
       FileFormat::Off,
       "OFF\n3 0 0\n0 0 0\n1 1 1\n",
       {"line 4", "truncated", "vertex 2 of 3"}},
      {"off short vertex",
       FileFormat::Off,
       "OFF\n2 0 0\n0 0 0\n1 1\n",
       {"line 4", "vertex 1 has 2 values"}},
      {"off bad number", FileFormat::Off, "OFF\n1 0 0\n0 0 z\n", {"line 3", "bad number", "'z'"}},
      {"off face index",
       FileFormat::Off,
       "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
       {"line 6", "bad vertex index", "'3'", "3 vertices"},
       true},
      {"off negative index",
       FileFormat::Off,
       "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
       {"line 6", "'-1'"},
       true},
      {"off face short",
       FileFormat::Off,
       "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
       {"line 6", "fewer than 3"},
       true},
      {"off truncated faces",
       FileFormat::Off,
       "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
       {"truncated", "face 1 of 2"},
       true},
      {"off trailing",
       FileFormat::Off,
       "OFF\n1 0 0\n0 0 0\n5 5 5\n",
       {"line 4", "data after the last face"}},
      // PCD
      {"pcd compressed",
       FileFormat::Pcd,
       kPcdHead + "DATA binary_compressed\n",
       {"bad.pcd", "line 9", "binary_compressed", "not supported"}},
      {"pcd unknown data",
       FileFormat::Pcd,
       kPcdHead + "DATA zip\n",
       {"line 9", "unknown PCD data encoding"}},
      {"pcd no data line", FileFormat::Pcd, kPcdHead, {"no DATA line"}},
      {"pcd keyword",
       FileFormat::Pcd,
       "VERSION 0.7\nFEILDS x y z\n",
       {"line 2", "unknown PCD header keyword"}},
      {"pcd size count",
       FileFormat::Pcd,
       "FIELDS x y z\nSIZE 4 4\n",
       {"line 2", "2 entries for 3 fields"}},
      {"pcd type",
       FileFormat::Pcd,
       "FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA "
       "ascii\n1 2 3\n",
       {"unknown TYPE/SIZE", "F3"}},
      {"pcd width x height",
       FileFormat::Pcd,
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n",
       {"disagrees with POINTS"}},
      {"pcd ascii truncated",
       FileFormat::Pcd,
       kPcdHead + "DATA ascii\n1 2 3\n",
       {"truncated", "point 1 of 2"}},
      {"pcd ascii short",
       FileFormat::Pcd,
       kPcdHead + "DATA ascii\n1 2 3\n1 2\n",
       {"line 11", "point 1 has 2 values"}},
      {"pcd ascii long",
       FileFormat::Pcd,
       kPcdHead + "DATA ascii\n1 2 3 4\n1 2 3\n",
       {"line 10", "more than 3 values"}},
      {"pcd ascii bad number",
       FileFormat::Pcd,
       kPcdHead + "DATA ascii\n1 2 3\n1 2 #\n",
       {"line 11", "bad number", "'#'"}},
      {"pcd ascii trailing",
       FileFormat::Pcd,
       kPcdHead + "DATA ascii\n1 2 3\n1 2 3\n4 4 4\n",
       {"line 12", "data after the last point"}},
      {"pcd binary truncated",
       FileFormat::Pcd,
       kPcdHead + "DATA binary\n" + std::string(23, '\0'),
       {"byte 97", "truncated", "2 points of 12 bytes"}},
      {"pcd duplicate field",
       FileFormat::Pcd,  // found by fuzz_pcd
       "FIELDS x y z x\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n",
       {"'x' appears twice"}},
      {"pcd array name clash",
       FileFormat::Pcd,
       "FIELDS x y z h h_1\nSIZE 4 4 4 4 4\nTYPE F F F F F\nCOUNT 1 1 1 2 1\nWIDTH 1\nPOINTS "
       "1\nDATA ascii\n1 2 3 4 5 6\n",
       {"'h_1' appears twice"}},
      {"pcd huge count",
       FileFormat::Pcd,  // found by fuzz_pcd (a timeout)
       "FIELDS x y z h\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 41711\nWIDTH 1\nPOINTS 1\nDATA "
       "binary\n",
       {"truncated", "166856 bytes"}},
      {"pcd too many values",
       FileFormat::Pcd,
       "FIELDS x y z h g\nSIZE 4 4 4 4 4\nTYPE F F F F F\nCOUNT 1 1 1 40000 40000\nWIDTH 1\nPOINTS "
       "1\nDATA binary\n",
       {"80003 values per point"}},
      {"pcd no fields", FileFormat::Pcd, "VERSION 0.7\nDATA ascii\n", {"lacks FIELDS"}},
  };
}

}  // namespace

TEST(Malformed, EveryClassIsRejectedWithFileLocationAndReason) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.label);
    const std::string name = std::string("bad.") + to_string(c.format);
    const std::string msg = iotest::input_error([&] {
      if (c.mesh)
        read_mesh_from_buffer(c.data, c.format, name);
      else
        read_cloud_from_buffer(c.data, c.format, name);
    });
    ASSERT_FALSE(msg.empty()) << "no InputError";
    EXPECT_EQ(msg.rfind(name + ": ", 0), 0u) << msg;  // starts with the file name
    for (const auto& e : c.expect)
      EXPECT_NE(msg.find(e), std::string::npos) << "'" << e << "' not in: " << msg;
  }
}

TEST(Malformed, EveryPrefixOfValidFilesIsEitherReadOrRejectedCleanly) {
  // Truncation at every byte of a small file in each format and encoding: never a crash,
  // never anything but InputError, and a prefix that reads has no more points.
  Cloud c = iotest::full_cloud(4);
  c.extras.push_back({"tag", "uchar", {1, 2, 3, 4}});
  std::vector<std::pair<FileFormat, std::string>> files;
  for (PlyEncoding e :
       {PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian, PlyEncoding::Ascii}) {
    WriteOptions o;
    o.format = FileFormat::Ply;
    o.ply_encoding = e;
    std::ostringstream s;
    write_cloud(c, s, o);
    files.emplace_back(FileFormat::Ply, s.str());
  }
  for (PcdEncoding e : {PcdEncoding::Binary, PcdEncoding::Ascii}) {
    WriteOptions o;
    o.format = FileFormat::Pcd;
    o.pcd_encoding = e;
    std::ostringstream s;
    write_cloud(c, s, o);
    files.emplace_back(FileFormat::Pcd, s.str());
  }
  for (FileFormat f : {FileFormat::Xyz, FileFormat::Off}) {
    WriteOptions o;
    o.format = f;
    std::ostringstream s;
    write_cloud(c, s, o);
    files.emplace_back(f, s.str());
  }
  std::size_t rejected = 0, read = 0;
  for (const auto& [format, bytes] : files) {
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      try {
        const Cloud r = read_cloud_from_buffer(std::string_view(bytes).substr(0, n), format, "cut");
        EXPECT_LE(r.size(), c.size());
        ++read;
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("cut: ", 0), 0u) << e.what();
        ++rejected;
      }
    }
  }
  // Text formats lose only the last digits of a number when cut: those prefixes read.
  // Binary ones never do.
  EXPECT_GT(rejected, read);
}

TEST(Malformed, MissingFilesAndFoldersNameThePath) {
  iotest::TempDir dir;
  std::string m = iotest::input_error([&] { read_cloud(dir.file("none.ply")); });
  EXPECT_NE(m.find("none.ply"), std::string::npos);
  EXPECT_NE(m.find("cannot open"), std::string::npos);
  m = iotest::input_error([&] { read_cloud(dir.path().string()); });
  EXPECT_NE(m.find("directory"), std::string::npos);
  iotest::write_bytes(dir.file("words.dat"), "hello world\n");
  m = iotest::input_error([&] { read_cloud(dir.file("words.dat")); });
  EXPECT_NE(m.find("unknown file format"), std::string::npos) << m;
  m = iotest::input_error([&] { read_mesh(dir.file("words.xyz")); });
  EXPECT_FALSE(m.empty());
}
