// Files through the CLI: bad input exits 1 naming the file, the input is never
// overwritten, a failed run leaves no output behind, and `info` reports true numbers.
#include "cli_runner.hpp"
#include "support/test_support.hpp"

#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace {

using pjtest::number_after;
using pjtest::read_text;
using pjtest::run_cli;
using pjtest::TempDir;

// An n x n grid in the plane z = 0.5 with spacing h, as XYZ text.
void write_grid(const std::string& path, int n, double h) {
  std::ofstream out(path);
  out.precision(17);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out << i * h << " " << j * h << " " << 0.5 << "\n";
}

TEST(CliFiles, MalformedInputExitsWith1AndNamesTheFile) {
  TempDir dir;
  const std::string bad_number = dir / "bad_number.xyz";
  { std::ofstream(bad_number) << "0 0 0\n1 0 0\n1 2 abc\n"; }
  const std::string truncated = dir / "truncated.ply";
  {
    std::ofstream out(truncated, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 100\n"
           "property float x\nproperty float y\nproperty float z\nend_header\n";
    const float xyz[3] = {1, 2, 3};
    out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);  // 1 of 100 vertices
  }
  const std::string garbage = dir / "garbage.pcd";
  { std::ofstream(garbage) << "this is not a point cloud\n"; }
  for (const std::string& input : {bad_number, truncated, garbage}) {
    const std::string name = std::filesystem::path(input).filename().string();
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"denoise", input, "-o", dir / "out.ply"},
          std::vector<std::string>{"info", input},
          std::vector<std::string>{"eval", input, "sphere"}}) {
      const auto r = run_cli(args, dir);
      EXPECT_EQ(r.code, 1) << args[0] << " " << name << ": " << r.err;
      EXPECT_NE(r.err.find(name), std::string::npos) << args[0] << ": " << r.err;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out.ply"));

  // Well-formed but unusable: fewer points than k. The message still names the file.
  const std::string few = dir / "few.xyz";
  { std::ofstream(few) << "0 0 0\n1 0 0\n0 1 0\n"; }
  const auto r = run_cli({"denoise", few, "-o", dir / "out.ply", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("few.xyz"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.ply"));
}

TEST(CliFiles, RefusesToOverwriteTheInput) {
  TempDir dir;
  const std::string in = dir / "cloud.xyz";
  write_grid(in, 20, 0.1);
  const std::string before = read_text(in);
  std::filesystem::create_hard_link(in, dir / "alias.xyz");
  for (const std::string& out :
       {in, (dir.path() / "." / "cloud.xyz").string(), dir / "alias.xyz"}) {
    const auto r = run_cli({"smooth", in, "-o", out, "--quiet"}, dir);
    EXPECT_EQ(r.code, 2) << out << ": " << r.err;
    EXPECT_NE(r.err.find("overwrite"), std::string::npos) << r.err;
  }
  EXPECT_EQ(read_text(in), before);
}

TEST(CliFiles, FailedRunLeavesNoOutput) {
  TempDir dir;
  const std::string in = dir / "cloud.xyz";
  write_grid(in, 20, 0.1);
  // Unknown output format: refused before any work, nothing written.
  auto r = run_cli({"jets", in, "-o", dir / "out.unknown", "--quiet"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("out.unknown"), std::string::npos) << r.err;
  // Output folder missing: exit 1, no stray temporary file anywhere in the test folder.
  r = run_cli({"jets", in, "-o", dir / "missing/out.ply", "--quiet"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  // A failing run (bad input) leaves an existing output as it was.
  const std::string existing = dir / "existing.ply";
  { std::ofstream(existing) << "keep me"; }
  const std::string bad = dir / "bad.xyz";
  { std::ofstream(bad) << "1 2 3\n4 5\n"; }
  r = run_cli({"jets", bad, "-o", existing, "--quiet"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(read_text(existing), "keep me");
  auto files = dir.files();
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"bad.xyz", "cloud.xyz", "existing.ply"}));
}

TEST(CliFiles, OutputFormatFollowsTheExtensionAndOptions) {
  TempDir dir;
  const std::string in = dir / "grid.xyz";
  write_grid(in, 30, 0.1);
  const auto input = pointjet::read_cloud(in);
  struct Case {
    std::string name;
    std::vector<std::string> options;
    std::string header;  // text the file must contain
    double tolerance;    // on positions read back
  };
  const std::vector<Case> cases = {
      {"out.ply", {}, "format binary_little_endian", 0},
      {"ascii.ply", {"--ascii"}, "format ascii", 0},
      {"float.ply", {"--precision", "float"}, "property float x", 1e-6},
      {"dirs.ply", {"--directions"}, "property double d1x", 0},
      {"out.pcd", {}, "DATA binary", 1e-6},
      {"out.xyz", {}, "", 1e-12},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"jets", in, "-o", dir / c.name, "--backend", "cpu", "-q"};
    args.insert(args.end(), c.options.begin(), c.options.end());
    const auto r = run_cli(args, dir);
    ASSERT_EQ(r.code, 0) << c.name << ": " << r.err;
    EXPECT_NE(read_text(dir / c.name).find(c.header), std::string::npos) << c.name;
    const auto out = pointjet::read_cloud(dir / c.name);
    ASSERT_EQ(out.size(), input.size()) << c.name;
    ASSERT_TRUE(out.has_normals()) << c.name;
    for (std::size_t i = 0; i < out.size(); ++i)
      ASSERT_LE((out.positions[i] - input.positions[i]).norm(), c.tolerance) << c.name << " " << i;
  }
}

TEST(CliFiles, InfoReportsCountsBoundingBoxAndSpacing) {
  TempDir dir;
  const int n = 40;
  const double h = 0.01;
  const std::string in = dir / "grid.xyz";
  write_grid(in, n, h);
  // The 3D s_d (docs/method.md §2) by brute force: per point, the mean distance to its 6 nearest
  // others.
  std::vector<double> xs, ys;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) xs.push_back(i * h), ys.push_back(j * h);
  double sd = 0;
  for (std::size_t a = 0; a < xs.size(); ++a) {
    std::vector<double> d;
    for (std::size_t b = 0; b < xs.size(); ++b)
      if (a != b) d.push_back(std::hypot(xs[a] - xs[b], ys[a] - ys[b]));
    std::partial_sort(d.begin(), d.begin() + 6, d.end());
    sd += (d[0] + d[1] + d[2] + d[3] + d[4] + d[5]) / 6;
  }
  sd /= xs.size();

  const auto r = run_cli({"info", in, "--quiet"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(number_after(r.out, "points"), n * n) << r.out;
  const double extent = (n - 1) * h;
  EXPECT_NEAR(number_after(r.out, "bbox diagonal"), std::sqrt(2.0) * extent, 1e-5) << r.out;
  EXPECT_NEAR(number_after(r.out, "s_d "), sd, 1e-5 * sd) << r.out;
  // The grid is flat: the tangent-plane s_d (median) is the interior value (4 h + 2 sqrt2 h) / 6.
  EXPECT_NEAR(number_after(r.out, "s_d tangent"), h * (4 + 2 * std::sqrt(2.0)) / 6, 1e-5) << r.out;
  EXPECT_NE(r.out.find("x y z"), std::string::npos) << r.out;
  pjtest::report("info s_d of a 40x40 grid, h = 0.01", number_after(r.out, "s_d "));
}

TEST(CliFiles, InfoListsPropertiesItCarries) {
  TempDir dir;
  const std::string in = dir / "props.ply";
  {
    std::ofstream out(in);
    out << "ply\nformat ascii 1.0\ncomment made by a test\nelement vertex 3\n"
           "property float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\n"
           "property uchar intensity\nend_header\n"
           "0 0 0 0 0 1 10\n1 0 0 0 0 1 20\n0 1 0 0 0 1 30\n";
  }
  const auto r = run_cli({"info", in, "--quiet"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(number_after(r.out, "points"), 3) << r.out;
  EXPECT_NE(r.out.find("nx ny nz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("intensity (uchar)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("format         ply"), std::string::npos) << r.out;

  const std::string mesh = dir / "tetra.off";
  {
    std::ofstream(mesh)
        << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n";
  }
  const auto m = run_cli({"info", mesh, "--quiet"}, dir);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(number_after(m.out, "points"), 4) << m.out;
  EXPECT_EQ(number_after(m.out, "faces"), 4) << m.out;
}

}  // namespace
