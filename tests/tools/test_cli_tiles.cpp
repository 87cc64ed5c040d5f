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

TEST(CliTiles, TiledDenoiseEqualsInCore) {
  TempDir dir;
  auto r = run_cli({"sample", "sphere", "-n", "3000", "--noise", "0.2", "-o", dir / "in.ply", "-q"},
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli(
      {"denoise", dir / "in.ply", "-o", dir / "core.ply", "--backend", "cpu", "-k", "12", "-q"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const double sd = number_after(r.out, "\n  s_d");
  r = run_cli({"denoise", dir / "in.ply", "-o", dir / "tiled.ply", "--backend", "cpu", "-k", "12",
               "--tiles", "0.7", "-q"},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(", 9 tiles of 0.7"), std::string::npos) << r.out;  // 3 x 3 on [-1, 1]
  const pointjet::Cloud core = pointjet::read_cloud(dir / "core.ply");
  const pointjet::Cloud tiled = pointjet::read_cloud(dir / "tiled.ply");
  ASSERT_EQ(core.size(), tiled.size());
  ASSERT_TRUE(tiled.has_normals() && tiled.has_curvatures());
  double worst = 0;
  for (std::size_t i = 0; i < core.size(); ++i)
    worst = std::max(worst, (core.positions[i] - tiled.positions[i]).norm());
  EXPECT_LE(worst, 1e-6 * sd);
}

// A LAS input streams too (docs/tiles.md): the tiled run equals the in-core run of the file.
TEST(CliTiles, TiledDenoiseOfLasEqualsInCore) {
  TempDir dir;
  auto r = run_cli({"sample", "sphere", "-n", "2000", "--noise", "0.2", "-o", dir / "in.las", "-q"},
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli(
      {"denoise", dir / "in.las", "-o", dir / "core.ply", "--backend", "cpu", "-k", "12", "-q"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const double sd = number_after(r.out, "\n  s_d");
  r = run_cli({"denoise", dir / "in.las", "-o", dir / "tiled.ply", "--backend", "cpu", "-k", "12",
               "--tiles", "0.7", "-q"},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2000 points -> "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(", 9 tiles of 0.7"), std::string::npos) << r.out;
  const pointjet::Cloud core = pointjet::read_cloud(dir / "core.ply");
  const pointjet::Cloud tiled = pointjet::read_cloud(dir / "tiled.ply");
  ASSERT_EQ(core.size(), tiled.size());
  double worst = 0;
  for (std::size_t i = 0; i < core.size(); ++i)
    worst = std::max(worst, (core.positions[i] - tiled.positions[i]).norm());
  EXPECT_LE(worst, 1e-6 * sd);
  // LAZ is the Python package's: refused with the reason, nothing written.
  std::filesystem::copy_file(dir / "in.las", dir / "in.laz");
  r = run_cli({"denoise", dir / "in.laz", "-o", dir / "z.ply", "--tiles", "0.7", "-q"}, dir);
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
