// `pointjet render` through the CLI: a picture of the asked size is written, and every
// mistake gets a message that says what to do, with the usage (2) or input (1) exit code,
// and leaves no file behind.
#include "cli_runner.hpp"

#include <pointjet/io.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>

namespace {

using pjtest::read_text;
using pjtest::run_cli;
using pjtest::TempDir;

// The width and height in a PNG's IHDR chunk (big-endian, bytes 16..23).
std::pair<std::uint32_t, std::uint32_t> png_size(const std::string& path) {
  const std::string s = read_text(path);
  if (s.size() < 24 || s.compare(1, 3, "PNG") != 0) return {0, 0};
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) v = v << 8 | std::uint8_t(s[at + k]);
    return v;
  };
  return {be32(16), be32(20)};
}

// The unit sphere as plain x y z (no normals, no jets), and with normals.
struct Clouds {
  std::string xyz, ply;
  explicit Clouds(const TempDir& dir) : xyz(dir / "sphere.xyz"), ply(dir / "sphere.ply") {
    const auto s = pointjet::make_sphere(1.0)->sample(3000, 1);
    pointjet::Cloud c;
    c.positions = s.points;
    pointjet::write_cloud(c, xyz);
    c.normals = s.normals;
    pointjet::write_cloud(c, ply);
  }
};

TEST(CliRender, WritesAPictureOfTheAskedSize) {
  TempDir dir;
  const Clouds in(dir);
  const std::string out = dir / "n.png";
  auto r =
      run_cli({"render", in.xyz, "-o", out, "--color", "normal", "--size", "320x240", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(png_size(out), (std::pair<std::uint32_t, std::uint32_t>{320, 240}));
  EXPECT_NE(r.out.find("orthographic"), std::string::npos);
  // Error against the built-in sphere, range given, perspective from an eye.
  const std::string err = dir / "e.png";
  r = run_cli({"render", in.ply, "-o", err, "--color", "error", "--reference", "sphere", "--range",
               "0,2", "--eye", "0,0,4", "--at", "0,0,0", "--perspective", "-q"},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(png_size(err), (std::pair<std::uint32_t, std::uint32_t>{640, 480}));
  EXPECT_NE(r.out.find("given 0 .. 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("perspective"), std::string::npos);
}

TEST(CliRender, MistakesAreExplainedAndWriteNothing) {
  TempDir dir;
  const Clouds in(dir);
  const std::string out = dir / "x.png";
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--color", "curvature"}, 2, "unknown colour 'curvature' (known: quality, mean-curvature"},
      {{"--view", "side"}, 2, "unknown view 'side'"},
      {{"--color", "error"}, 2, "--color error needs --reference"},
      {{"--reference", "box"}, 2, "--reference is used only with --color error"},
      {{"--color", "error", "--reference", "nothere.off"}, 1, "nothere.off: no such file"},
      {{"--eye", "1,2,3"}, 2, "--eye and --at go together"},
      {{"--eye", "0,0,3", "--at", "0,0,0", "--view", "top"}, 2, "alternatives"},
      {{"--up", "0,0,1"}, 2, "--up goes with --eye/--at"},
      {{"--eye", "1,2", "--at", "0,0,0"}, 2, "expected 3 numbers"},
      {{"--size", "640"}, 2, "expected 2 numbers"},
      {{"--size", "8x8"}, 2, "16..8192"},
      {{"--range", "1,0"}, 2, "min < max"},
      {{"--color", "quality"}, 1, "`pointjet jets` estimates it"},
      {{"--color", "k1"},
       1,
       "the principal curvatures k1, k2, which this cloud does not have: `pointjet jets` estimates "
       "them"},
      {{"--eye", "0,0,1", "--at", "0,0,1", "--color", "normal"}, 1, "the same point"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"render", in.xyz, "-o", out, "-q"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run_cli(args, dir);
    EXPECT_EQ(r.code, c.code) << c.args[0] << " " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.says;
  }
  // The picture must be a .png, and never the input.
  auto r = run_cli({"render", in.xyz, "-o", dir / "x.ply", "-q"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("written as .png"), std::string::npos) << r.err;
  r = run_cli({"render", in.xyz, "-o", dir / "missing/x.png", "--color", "normal", "-q"}, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no such folder"), std::string::npos) << r.err;
}

}  // namespace
