// `--tiles` end to end: the tiled output equals the in-core one on every point (the cloud
// is its own sample, so the scales are the in-core run's), bad options are refused.
#include "cli_runner.hpp"
#include "support/test_support.hpp"

#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include <filesystem>

namespace {

using pjtest::number_after;
using pjtest::run_cli;
using pjtest::TempDir;

// Samples a sphere to `input`, denoises it in core and in 3 x 3 tiles, and checks that
// both agree within 1e-6 s_d. Returns the tiled run's stdout.
std::string expect_tiled_equals_in_core(const TempDir& dir, const std::string& input,
                                        const char* points) {
  auto r =
      run_cli({"sample", "sphere", "-n", points, "--noise", "0.2", "-o", dir / input, "-q"}, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  r = run_cli(
      {"denoise", dir / input, "-o", dir / "core.ply", "--backend", "cpu", "-k", "12", "-q"}, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  const double sd = number_after(r.out, "\n  s_d");
  r = run_cli({"denoise", dir / input, "-o", dir / "tiled.ply", "--backend", "cpu", "-k", "12",
               "--tiles", "0.7", "-q"},
              dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(", 9 tiles of 0.7"), std::string::npos) << r.out;  // 3 x 3 on [-1, 1]
  const pointjet::Cloud core = pointjet::read_cloud(dir / "core.ply");
  const pointjet::Cloud tiled = pointjet::read_cloud(dir / "tiled.ply");
  EXPECT_EQ(core.size(), tiled.size());
  EXPECT_TRUE(tiled.has_normals() && tiled.has_curvatures());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(core.size(), tiled.size()); ++i)
    worst = std::max(worst, (core.positions[i] - tiled.positions[i]).norm());
  EXPECT_LE(worst, 1e-6 * sd);
  return r.out;
}

TEST(CliTiles, TiledDenoiseEqualsInCore) {
  TempDir dir;
  expect_tiled_equals_in_core(dir, "in.ply", "3000");
}

// A LAS input streams too (docs/tiles.md): the tiled run equals the in-core run of the file.
TEST(CliTiles, TiledDenoiseOfLasEqualsInCore) {
  TempDir dir;
  const std::string out = expect_tiled_equals_in_core(dir, "in.las", "2000");
  EXPECT_NE(out.find("2000 points -> "), std::string::npos) << out;
  // LAZ is the Python package's: refused with the reason, nothing written.
  std::filesystem::copy_file(dir / "in.las", dir / "in.laz");
  const auto r =
      run_cli({"denoise", dir / "in.laz", "-o", dir / "z.ply", "--tiles", "0.7", "-q"}, dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("Python package"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "z.ply"));
}

TEST(CliTiles, RefusesBadOptions) {
  TempDir dir;
  auto r = run_cli({"sample", "sphere", "-n", "500", "-o", dir / "in.ply", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli({"denoise", dir / "in.ply", "-o", dir / "o.xyz", "--tiles", "0.5", "-q"}, dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("binary PLY"), std::string::npos) << r.err;
  r = run_cli({"denoise", dir / "in.ply", "-o", dir / "o.ply", "--tiles", "big", "-q"}, dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--tiles"), std::string::npos) << r.err;
  r = run_cli(
      {"denoise", dir / "in.ply", "-o", dir / "o.ply", "--tiles", "auto", "--memory", "lots", "-q"},
      dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--memory"), std::string::npos) << r.err;
  r = run_cli({"enhance", dir / "in.ply", "-o", dir / "o.ply", "--tiles", "0.5", "-q"}, dir);
  EXPECT_NE(r.code, 0);
}

}  // namespace
