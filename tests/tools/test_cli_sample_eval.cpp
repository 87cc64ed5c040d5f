// `sample` and `eval` through the CLI against ground truth: samples lie on the exact
// surface, noise is alpha x s_d, the vertex protocol moves vertices by the stated sigma,
// a mesh and the equal built-in shape agree, and the normal error reads a known angle.
#include "cli_runner.hpp"
#include "support/test_support.hpp"

#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

namespace {

using pjtest::number_after;
using pjtest::read_text;
using pjtest::run_cli;
using pjtest::TempDir;
using pointjet::Vec3;

double json_number(const std::string& json, const std::string& key) {
  return number_after(json, "\"" + key + "\":");
}

// The unit cube centred at the origin as 12 triangles: the built-in "box".
void write_cube(const std::string& path) {
  pointjet::Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(Vec3((i & 1) - 0.5, ((i >> 1) & 1) - 0.5, ((i >> 2) & 1) - 0.5));
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({q[0], q[1], q[2]});
    m.faces.push_back({q[0], q[2], q[3]});
  }
  pointjet::write_mesh(m, path);
}

// An n x n grid of spacing h in the plane z = 0, two triangles per cell.
pointjet::Mesh grid_mesh(int n, double h) {
  pointjet::Mesh m;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m.vertices.push_back(Vec3(i * h, j * h, 0));
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = a + 1, c = a + n, d = c + 1;
      m.faces.push_back({a, c, d});
      m.faces.push_back({a, d, b});
    }
  return m;
}

TEST(CliSampleEval, SamplesLieOnTheExactSurfaceAndAreDeterministic) {
  TempDir dir;
  for (const char* shape : {"sphere", "cylinder", "torus", "box"}) {
    const std::string a = dir / (std::string(shape) + "_a.ply");
    const std::string b = dir / (std::string(shape) + "_b.ply");
    const std::string c = dir / (std::string(shape) + "_c.ply");
    ASSERT_EQ(run_cli({"sample", shape, "-n", "20000", "--seed", "7", "-o", a, "-q"}, dir).code, 0);
    ASSERT_EQ(run_cli({"sample", shape, "-n", "20000", "--seed", "7", "-o", b, "-q"}, dir).code, 0);
    ASSERT_EQ(run_cli({"sample", shape, "-n", "20000", "--seed", "8", "-o", c, "-q"}, dir).code, 0);
    EXPECT_EQ(read_text(a), read_text(b)) << shape << ": same seed, different points";
    EXPECT_NE(read_text(a), read_text(c)) << shape << ": different seeds, same points";
    EXPECT_EQ(pointjet::read_cloud(a).size(), 20000u);
    const auto r = run_cli({"eval", a, shape, "--json", "-q"}, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_LT(json_number(r.out, "max"), 1e-12) << shape << "\n" << r.out;
    EXPECT_EQ(json_number(r.out, "points"), 20000) << r.out;
  }
}

TEST(CliSampleEval, NoiseIsAlphaTimesTheCleanSpacing) {
  TempDir dir;
  const std::string noisy = dir / "noisy.ply";
  const auto s =
      run_cli({"sample", "sphere", "-n", "20000", "--noise", "0.5", "-o", noisy, "-q"}, dir);
  ASSERT_EQ(s.code, 0) << s.err;
  const double sigma = number_after(s.out, "sigma =");
  const double sd = number_after(s.out, "s_d =");
  EXPECT_NEAR(sigma, 0.5 * sd, 1e-5 * sd) << s.out;
  const auto r = run_cli({"eval", noisy, "sphere", "--json", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  // On a sphere 40 s_d in radius the distance is the radial part of the noise: RMS = sigma.
  EXPECT_NEAR(json_number(r.out, "rms"), sigma, 0.03 * sigma) << r.out;
  EXPECT_NEAR(json_number(r.out, "rms_sd"), 0.5, 0.015) << r.out;
  EXPECT_NEAR(json_number(r.out, "sd"), sd, 1e-5 * sd) << "eval's s_d is the protocol's";
  EXPECT_NEAR(json_number(r.out, "diagonal"), 2 * std::sqrt(3.0), 1e-6) << r.out;
  pjtest::report("sphere noise 0.5 s_d: eval rms in s_d", json_number(r.out, "rms_sd"));
}

TEST(CliSampleEval, MeshAndBuiltInBoxAgree) {
  TempDir dir;
  const std::string cube = dir / "cube.off";
  write_cube(cube);
  const std::string from_mesh = dir / "from_mesh.ply", from_box = dir / "from_box.ply";
  ASSERT_EQ(run_cli({"sample", cube, "-n", "20000", "--normals", "-o", from_mesh, "-q"}, dir).code,
            0);
  ASSERT_EQ(run_cli({"sample", "box", "-n", "20000", "-o", from_box, "-q"}, dir).code, 0);
  for (const auto& [cloud, reference] : std::vector<std::pair<std::string, std::string>>{
           {from_mesh, "box"}, {from_mesh, cube}, {from_box, cube}}) {
    const auto r = run_cli({"eval", cloud, reference, "--json", "-q"}, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_LT(json_number(r.out, "max"), 1e-12) << cloud << " vs " << reference << "\n" << r.out;
    EXPECT_NEAR(json_number(r.out, "diagonal"), std::sqrt(3.0), 1e-12) << r.out;
  }
  // The mesh sample carries its face normals: exact against the box.
  const auto r = run_cli({"eval", from_mesh, "box", "--json", "-q"}, dir);
  EXPECT_NE(r.out.find("\"has_normals\": true"), std::string::npos) << r.out;
  EXPECT_LT(json_number(r.out, "normal_p95_deg"), 1e-6) << r.out;
}

TEST(CliSampleEval, VertexProtocolMovesEachVertexBySigma) {
  TempDir dir;
  const pointjet::Mesh grid = grid_mesh(40, 0.01);
  const std::string mesh = dir / "grid.off";
  pointjet::write_mesh(grid, mesh);
  // Mean edge length, each edge once: 2 x 39 x 40 axis edges of h, 39 x 39 diagonals of h sqrt2.
  const double axis = 2.0 * 39 * 40, diagonal = 39.0 * 39;
  const double edge = 0.01 * (axis + diagonal * std::sqrt(2.0)) / (axis + diagonal);

  const std::string clean = dir / "clean.ply", noisy = dir / "noisy.ply";
  ASSERT_EQ(run_cli({"sample", mesh, "--vertices", "-o", clean, "-q"}, dir).code, 0);
  const auto s = run_cli({"sample", mesh, "--vertices", "--noise", "0.2", "-o", noisy, "-q"}, dir);
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NEAR(number_after(s.out, "sigma ="), 0.2 * edge, 1e-5 * edge) << s.out;

  const auto c = pointjet::read_cloud(clean), n = pointjet::read_cloud(noisy);
  ASSERT_EQ(c.size(), grid.vertices.size());
  ASSERT_EQ(n.size(), grid.vertices.size());
  std::vector<double> offsets;
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c.positions[i], grid.vertices[i]) << i;
    for (int a = 0; a < 3; ++a) offsets.push_back(n.positions[i][a] - grid.vertices[i][a]);
  }
  EXPECT_NEAR(pjtest::rms(offsets), 0.2 * edge, 0.05 * 0.2 * edge);
  pjtest::report("vertex protocol: rms offset / (0.2 x mean edge)",
                 pjtest::rms(offsets) / (0.2 * edge));
}

TEST(CliSampleEval, NormalErrorReadsAKnownAngle) {
  TempDir dir;
  const std::string exact = dir / "exact.ply";
  ASSERT_EQ(run_cli({"sample", "sphere", "-n", "20000", "--normals", "-o", exact, "-q"}, dir).code,
            0);
  auto cloud = pointjet::read_cloud(exact);
  ASSERT_TRUE(cloud.has_normals());
  // Tilt every normal by 10 degrees (odd indices also flipped: the error is unoriented).
  const double angle = 10.0 * M_PI / 180.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3 n = cloud.normals[i];
    const Vec3 t = n.unitOrthogonal();
    cloud.normals[i] = (std::cos(angle) * n + std::sin(angle) * t) * (i % 2 ? -1.0 : 1.0);
  }
  const std::string tilted = dir / "tilted.ply";
  pointjet::write_cloud(cloud, tilted);
  auto r = run_cli({"eval", exact, "sphere", "--json", "-q"}, dir);
  EXPECT_LT(json_number(r.out, "normal_p95_deg"), 1e-6) << r.out;
  r = run_cli({"eval", tilted, "sphere", "--json", "-q"}, dir);
  EXPECT_NEAR(json_number(r.out, "normal_mean_deg"), 10.0, 1e-6) << r.out;
  EXPECT_NEAR(json_number(r.out, "normal_p95_deg"), 10.0, 1e-6) << r.out;
  // The text output says the same.
  r = run_cli({"eval", tilted, "sphere", "-q"}, dir);
  EXPECT_NEAR(number_after(r.out, "normal error   mean"), 10.0, 1e-3) << r.out;
}

TEST(CliSampleEval, JsonAndTextAgreeAndSdCanBeGiven) {
  TempDir dir;
  const std::string noisy = dir / "noisy.xyz";
  ASSERT_EQ(
      run_cli({"sample", "torus", "-n", "20000", "--noise", "1", "-o", noisy, "-q"}, dir).code, 0);
  const auto text = run_cli({"eval", noisy, "torus", "-q"}, dir);
  const auto json = run_cli({"eval", noisy, "torus", "--json", "-q"}, dir);
  ASSERT_EQ(text.code, 0) << text.err;
  ASSERT_EQ(json.code, 0) << json.err;
  for (const char* key : {"rms", "mean", "max"}) {
    const double t = number_after(text.out, std::string("\n  ") + key + " ");
    const double j = json_number(json.out, key);
    EXPECT_NEAR(t, j, 1e-5 * j) << key << "\n" << text.out << json.out;
  }
  EXPECT_NE(json.out.find("\"normal_mean_deg\": null"), std::string::npos) << json.out;
  EXPECT_NE(text.out.find("n/a"), std::string::npos) << text.out;
  const double rms = json_number(json.out, "rms");
  EXPECT_LE(json_number(json.out, "mean"), rms);
  EXPECT_LE(rms, json_number(json.out, "max"));
  const auto given = run_cli({"eval", noisy, "torus", "--json", "--sd", "0.5", "-q"}, dir);
  EXPECT_NEAR(json_number(given.out, "rms_sd"), rms / 0.5, 1e-6 * rms) << given.out;
}

TEST(CliSampleEval, PerPointFiguresAreTheExactDistances) {
  TempDir dir;
  const std::string noisy = dir / "noisy.ply", figures = dir / "figures.ply";
  ASSERT_EQ(
      run_cli({"sample", "sphere", "-n", "5000", "--noise", "1", "--normals", "-o", noisy, "-q"},
              dir)
          .code,
      0);
  const auto r = run_cli({"eval", noisy, "sphere", "--per-point", figures, "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cloud = pointjet::read_cloud(figures);
  ASSERT_EQ(cloud.size(), 5000u);
  const pointjet::ExtraProperty* distance = nullptr;
  const pointjet::ExtraProperty* error = nullptr;
  for (const auto& e : cloud.extras) {
    if (e.name == "distance") distance = &e;
    if (e.name == "normal_error_deg") error = &e;
  }
  ASSERT_NE(distance, nullptr);
  ASSERT_NE(error, nullptr);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // Unit sphere: the distance is | |p| - 1 |, the normal error the angle to the radius.
    const Vec3 p = cloud.positions[i];
    EXPECT_NEAR(distance->values[i], std::abs(p.norm() - 1.0), 1e-12) << i;
    const double cosine = std::min(1.0, std::abs(cloud.normals[i].dot(p.normalized())));
    EXPECT_NEAR(error->values[i], std::acos(cosine) * 180.0 / M_PI, 1e-6) << i;
  }
  EXPECT_EQ(run_cli({"eval", noisy, "sphere", "--per-point", noisy, "-q"}, dir).code, 2)
      << "refuses to overwrite its input";
}

TEST(CliSampleEval, BadSourcesAreRefused) {
  TempDir dir;
  auto r = run_cli({"sample", "dodecahedron", "-o", dir / "o.ply", "-q"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("sphere"), std::string::npos) << "should list the shapes: " << r.err;
  r = run_cli({"sample", "sphere", "--vertices", "-o", dir / "o.ply", "-q"}, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  const std::string cloud = dir / "cloud.xyz";
  { std::ofstream(cloud) << "0 0 0\n1 0 0\n0 1 0\n"; }
  r = run_cli({"eval", cloud, cloud, "-q"}, dir);  // a reference without faces
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("cloud.xyz"), std::string::npos) << r.err;
  r = run_cli({"eval", cloud, dir / "missing.off", "-q"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("missing.off"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
}

}  // namespace
