// The benchmark protocols (docs/peers.md) and evaluate(): s_d, noise level, distances and normal
// errors against values that follow from the definitions.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include "eval/eval_test_support.hpp"
#include "support/test_support.hpp"

#include <random>

using namespace pointjet;
using pjtest::torus_mesh;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Mean distance to the k-th nearest neighbour of a Poisson process of density rho in the
// plane: Gamma(k + 1/2) / (Gamma(k) sqrt(pi rho)). The 3D s_d (docs/method.md §2) averages k
// = 1..6.
double expected_planar_sd(double rho) {
  double s = 0;
  for (int k = 1; k <= 6; ++k) s += std::tgamma(k + 0.5) / std::tgamma(double(k));
  return s / 6 / std::sqrt(kPi * rho);
}

std::vector<double> coordinate_offsets(const Points& a, const Points& b) {
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) d.push_back(a[i][c] - b[i][c]);
  return d;
}

TEST(Protocol, SampledCaseHasTheExpectedSpacingAndNoise) {
  // A sphere has no boundary to bias s_d; at this density it is flat to the neighbours.
  const auto sphere = make_sphere(1.0);
  const std::size_t n = 30000;
  const NoisyCase c = make_sampled_case(*sphere, n, 0.5, 42);
  const double expected = expected_planar_sd(n / sphere->area());
  pjtest::report("sphere s_d / Poisson expectation", c.sd / expected);
  EXPECT_NEAR(c.sd / expected, 1.0, 0.015);
  EXPECT_DOUBLE_EQ(c.sigma, 0.5 * c.sd);
  const double sd = pjtest::rms(coordinate_offsets(c.noisy, c.clean));
  pjtest::report("noise per coordinate / sigma", sd / c.sigma);
  EXPECT_NEAR(sd / c.sigma, 1.0, 0.01);
  ASSERT_EQ(c.clean_normals.size(), n);
  EXPECT_NEAR(c.clean_normals[7].dot(c.clean[7]), 1.0, 1e-12);  // radial, unit sphere

  const NoisyCase again = make_sampled_case(*sphere, n, 0.5, 42);
  EXPECT_EQ(again.noisy, c.noisy);
  const NoisyCase other = make_sampled_case(*sphere, n, 0.5, 43);
  EXPECT_NE(other.clean, c.clean);
  EXPECT_THROW(make_sampled_case(*sphere, n, -0.1, 1), InputError);
  EXPECT_THROW(make_sampled_case(*sphere, 3, 0.5, 1), InputError);
}

TEST(Protocol, VertexCaseUsesTheMeanEdgeLength) {
  const Mesh mesh = torus_mesh(120, 60, 1.0, 0.4);
  const NoisyCase c = make_vertex_case(mesh, 0.2, 5);
  EXPECT_DOUBLE_EQ(c.sigma, 0.2 * mean_edge_length(mesh));
  EXPECT_NEAR(pjtest::rms(coordinate_offsets(c.noisy, c.clean)) / c.sigma, 1.0, 0.015);
  // Vertex normals of a fine torus mesh are the torus normals.
  const auto torus = make_torus(1.0, 0.4);
  double worst = 0;
  for (std::size_t i = 0; i < c.clean.size(); ++i)
    worst = std::max(
        worst, unoriented_angle_deg(c.clean_normals[i], torus->normal_at_closest(c.clean[i])));
  pjtest::report("torus mesh: max vertex normal error (deg)", worst);
  EXPECT_LT(worst, 0.5);
  EXPECT_GT(c.sd, 0.0);
}

TEST(Evaluate, NoisySphereDistancesFollowTheNoise) {
  // Isotropic noise sigma << R: the distance to the sphere is |radial component|, a
  // half-normal: RMS sigma, mean sigma sqrt(2/pi).
  const auto sphere = make_sphere(1.0);
  const NoisyCase c = make_sampled_case(*sphere, 30000, 0.5, 7);
  EvaluateOptions opt;
  opt.sd = c.sd;
  const Metrics m = evaluate(c.noisy, {}, *sphere, opt);
  pjtest::report("rms / sigma", m.rms / c.sigma);
  pjtest::report("mean / (sigma sqrt(2/pi))", m.mean / (c.sigma * std::sqrt(2 / kPi)));
  EXPECT_EQ(m.points, c.noisy.size());
  EXPECT_NEAR(m.rms / c.sigma, 1.0, 0.02);
  EXPECT_NEAR(m.mean / (c.sigma * std::sqrt(2 / kPi)), 1.0, 0.02);
  EXPECT_NEAR(m.rms_sd, 0.5, 0.01);
  EXPECT_GT(m.max_sd, 3.5 * 0.5);
  EXPECT_LT(m.max_sd, 5.5 * 0.5);
  EXPECT_NEAR(m.diagonal, 2 * std::sqrt(3.0), 1e-12);
  EXPECT_DOUBLE_EQ(m.rms_diagonal, m.rms / m.diagonal);
  EXPECT_FALSE(m.has_normals);
  EXPECT_TRUE(std::isnan(m.normal_mean_deg));

  // Without a given s_d, evaluate takes the protocol's: clean samples of the surface.
  const Metrics self = evaluate(c.noisy, {}, *sphere);
  EXPECT_NEAR(self.sd / c.sd, 1.0, 0.01);
}

TEST(Evaluate, NormalErrorsInDegrees) {
  const auto sphere = make_sphere(1.0);
  const SurfaceSample s = sphere->sample(20000, 8);
  EXPECT_LT(evaluate(s.points, s.normals, *sphere).normal_mean_deg, 1e-6);
  // Each normal tilted by 10 degrees about a tangent axis, and flipped for half of them:
  // unoriented error exactly 10.
  Points tilted(s.normals.size());
  for (std::size_t i = 0; i < s.normals.size(); ++i) {
    const Vec3 axis = s.normals[i].unitOrthogonal();
    tilted[i] = Eigen::AngleAxisd(10 * kPi / 180, axis) * s.normals[i] * (i % 2 ? -1.0 : 1.0);
  }
  const Metrics m = evaluate(s.points, tilted, *sphere);
  EXPECT_NEAR(m.normal_mean_deg, 10.0, 1e-9);
  EXPECT_NEAR(m.normal_p95_deg, 10.0, 1e-9);
  // A spread of errors: i-th point tilted by 90 * i / n degrees: p95 is 85.5.
  for (std::size_t i = 0; i < s.normals.size(); ++i) {
    const double deg = 90.0 * double(i) / double(s.normals.size() - 1);
    tilted[i] = Eigen::AngleAxisd(deg * kPi / 180, s.normals[i].unitOrthogonal()) * s.normals[i];
  }
  const Metrics spread = evaluate(s.points, tilted, *sphere);
  EXPECT_NEAR(spread.normal_mean_deg, 45.0, 1e-6);
  EXPECT_NEAR(spread.normal_p95_deg, 85.5, 0.01);
}

TEST(Evaluate, MeshAndAnalyticTorusAgreeToTheChordError) {
  const double R = 1.0, r = 0.4;
  const int nu = 200, nv = 100;
  const Mesh mesh = torus_mesh(nu, nv, R, r);
  const auto torus = make_torus(R, r);
  const auto surface = make_mesh_surface(mesh);
  const NoisyCase c = make_sampled_case(*torus, 20000, 1.0, 9);
  // The mesh lies inside the torus by at most the sagitta of its longest chords.
  const double h_outer = 2 * kPi * (R + r) / nu, h_tube = 2 * kPi * r / nv;
  const double sagitta = h_outer * h_outer / (8 * (R + r)) + h_tube * h_tube / (8 * r);
  const auto dm = point_distances(c.noisy, *surface);
  const auto dt = point_distances(c.noisy, *torus);
  double worst = 0;
  for (std::size_t i = 0; i < dm.size(); ++i) worst = std::max(worst, std::abs(dm[i] - dt[i]));
  pjtest::report("max |mesh - analytic| / sagitta", worst / sagitta);
  EXPECT_LT(worst, sagitta);
  EvaluateOptions opt;
  opt.sd = c.sd;
  const Metrics mm = evaluate(c.noisy, c.clean_normals, mesh, opt);
  const Metrics mt = evaluate(c.noisy, c.clean_normals, *torus, opt);
  EXPECT_NEAR(mm.rms_sd, mt.rms_sd, 0.02);
  EXPECT_NEAR(mm.normal_mean_deg, mt.normal_mean_deg, 1.0);
}

TEST(Evaluate, BadInput) {
  const auto sphere = make_sphere(1.0);
  EXPECT_THROW(evaluate({}, {}, *sphere), InputError);
  EXPECT_THROW(evaluate({Vec3(1, 0, 0), Vec3(0, 1, 0)}, {Vec3(1, 0, 0)}, *sphere), InputError);
  EXPECT_THROW(evaluate({Vec3(NAN, 0, 0)}, {}, *sphere), InputError);
  EXPECT_EQ(to_string(evaluate({Vec3(2, 0, 0)}, {}, *sphere, {0.5, 1})).rfind("rms 2 sd", 0), 0u);
}

TEST(Evaluate, FandiskInputAtHalfSd) {
  const std::string dir = pjtest::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data is absent";
  const auto fandisk = make_mesh_surface(read_mesh(dir + "/meshes/fandisk.off"));
  const NoisyCase c = make_sampled_case(*fandisk, 30000, 0.5, 11);
  EvaluateOptions opt;
  opt.sd = c.sd;
  const Metrics m = evaluate(c.noisy, c.clean_normals, *fandisk, opt);
  pjtest::report("fandisk 0.5 s_d input: rms (s_d)", m.rms_sd);
  pjtest::report("fandisk 0.5 s_d input: max (s_d)", m.max_sd);
  pjtest::report("fandisk 0.5 s_d input: normal mean (deg)", m.normal_mean_deg);
  pjtest::report("fandisk 0.5 s_d input: normal p95 (deg)", m.normal_p95_deg);
  // Away from creases the distance is the normal component of the noise (RMS 0.5 s_d);
  // near convex creases it is a little less.
  EXPECT_GT(m.rms_sd, 0.45);
  EXPECT_LT(m.rms_sd, 0.505);
  // At the clean points the sample's own face is closest: no error.
  const Metrics clean = evaluate(c.clean, c.clean_normals, *fandisk, opt);
  EXPECT_LT(clean.normal_p95_deg, 1e-6);
  // At the noisy points the closest face is often a neighbour of the sample's face, and
  // fandisk's curved parts are tessellated: a few degrees between neighbouring faces.
  // This is the floor of the protocol's normal error on fandisk at this noise, for any method.
  EXPECT_GT(m.normal_mean_deg, 0.5);
  EXPECT_LT(m.normal_mean_deg, 4.0);
  EXPECT_LT(m.normal_p95_deg, 8.0);
}

}  // namespace
