// SPEC 8 ground truth for the reference jets: plane, sphere (at three scales), cylinder,
// paraboloid apex, for both profiles, k = 25.
#include "reference/jet_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace pointjet;
using pjtest::angle_deg;

namespace {

class GroundTruth : public ::testing::TestWithParam<Profile> {};

// A tilted, shifted plane, so that rounding in every coordinate takes part.
TEST_P(GroundTruth, PlaneIsFlatExactAndPerfectQuality) {
  SurfaceSample s = make_plane(2.0)->sample(20000, 11);
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3& p : s.points) p = R * p + Vec3(3, -2, 5);
  const Vec3 truth = R.col(2);
  const auto f = pjtest::fit_cloud(s.points, GetParam());
  double max_k = 0, max_angle = 0, min_q = 1;
  for (const Jet& j : f.jets.jets) {
    max_k = std::max({max_k, std::abs(j.k1), std::abs(j.k2)});
    max_angle = std::max(max_angle, angle_deg(j.normal(), truth));
    min_q = std::min(min_q, j.quality);
  }
  const std::string p = pjtest::name(GetParam());
  pjtest::report(p + " plane max |k|", max_k);
  pjtest::report(p + " plane max normal error (deg)", max_angle);
  pjtest::report(p + " plane min quality", min_q);
  EXPECT_LT(max_k, 1e-9);
  EXPECT_LT(max_angle, 1e-6);
  EXPECT_NEAR(min_q, 1.0, 1e-12);
  EXPECT_EQ(f.jets.degenerate, 0u);
}

// Unit sphere, outward normals: the surface bends away from +n, so k1 = k2 = -1/R.
void check_sphere(Profile profile, double scale) {
  SurfaceSample s = make_sphere(1.0)->sample(20000, 7);
  for (Vec3& p : s.points) p *= scale;
  const auto f = pjtest::fit_cloud(s.points, profile);
  std::vector<double> curv_err, normal_err;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Jet j = f.jets.jets[i].aligned_to(s.normals[i]);
    const double expected = -1.0 / scale;
    curv_err.push_back(std::max(std::abs(j.k1 - expected), std::abs(j.k2 - expected)) * scale);
    normal_err.push_back(angle_deg(j.normal(), s.normals[i]));
  }
  const std::string tag = std::string(pjtest::name(profile)) + " sphere x" + std::to_string(scale);
  pjtest::report(tag + " median relative curvature error", pjtest::median(curv_err));
  pjtest::report(tag + " median normal error (deg)", pjtest::median(normal_err));
  EXPECT_LT(pjtest::median(curv_err), 0.01);
  EXPECT_LT(pjtest::median(normal_err), 0.1);
  EXPECT_EQ(f.jets.degenerate, 0u);
}

TEST_P(GroundTruth, SphereCurvatureAndNormals) { check_sphere(GetParam(), 1.0); }
TEST_P(GroundTruth, SphereIsScaleFreeLarge) { check_sphere(GetParam(), 1000.0); }
TEST_P(GroundTruth, SphereIsScaleFreeSmall) { check_sphere(GetParam(), 0.001); }

// Cylinder of radius 1 about z: seen from the inside normal it bends towards +n around
// the circumference (k1 = 1/R, e_x tangent to the circle) and not at all along the axis.
TEST_P(GroundTruth, CylinderPrincipalCurvaturesAndDirection) {
  const SurfaceSample s = make_cylinder(1.0, 2.0)->sample(20000, 5);
  const auto f = pjtest::fit_cloud(s.points, GetParam());
  std::vector<double> k1_err, k2_err, dir_err;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Vec3& p = s.points[i];
    if (std::abs(p.z()) > 0.8) continue;  // the open rims' one-sided neighbourhoods
    const Vec3 inward(-p.x(), -p.y(), 0.0);
    const Jet j = f.jets.jets[i].aligned_to(inward.normalized());
    k1_err.push_back(std::abs(j.k1 - 1.0));
    k2_err.push_back(std::abs(j.k2));
    dir_err.push_back(angle_deg(j.ex(), Vec3(-p.y(), p.x(), 0.0)));
  }
  const std::string p = pjtest::name(GetParam());
  pjtest::report(p + " cylinder median |k1 - 1/R| R", pjtest::median(k1_err));
  pjtest::report(p + " cylinder median |k2| R", pjtest::median(k2_err));
  pjtest::report(p + " cylinder median e_x angle to circumference (deg)", pjtest::median(dir_err));
  EXPECT_LT(pjtest::median(k1_err), 0.02);
  EXPECT_LT(pjtest::median(k2_err), 0.02);
  EXPECT_LT(pjtest::median(dir_err), 1.0);
}

// z = a x^2 + b y^2 at its apex: normal +z, k1 = 2a along x, k2 = 2b along y.
TEST_P(GroundTruth, ParaboloidApexCurvatures) {
  const double a = 0.5, b = 0.2;
  SurfaceSample s = make_paraboloid(a, b, 1.0)->sample(20000, 3);
  s.points.push_back(Vec3::Zero());  // the apex itself
  const auto f = pjtest::fit_cloud(s.points, GetParam());
  const Jet j = f.jets.jets.back().aligned_to(Vec3::UnitZ());
  const std::string p = pjtest::name(GetParam());
  pjtest::report(p + " paraboloid apex k1 / 2a - 1", j.k1 / (2 * a) - 1);
  pjtest::report(p + " paraboloid apex k2 / 2b - 1", j.k2 / (2 * b) - 1);
  EXPECT_NEAR(j.k1, 2 * a, 0.01 * 2 * a);
  EXPECT_NEAR(j.k2, 2 * b, 0.01 * 2 * b);
  EXPECT_LT(angle_deg(j.normal(), Vec3::UnitZ()), 0.1);
  EXPECT_LT(angle_deg(j.ex(), Vec3::UnitX()), 1.0);
}

// SPEC 1.7: quality is high on smooth, well-sampled, noise-free surfaces. On clean data
// the robust profile measures residuals against sigma_n floored at 1e-2 s_d (fit_cloud,
// as the pipeline): with the measured sigma_n (only the jets' misfit) a torus fell to 0.54.
TEST_P(GroundTruth, SmoothCleanSurfacesHaveHighQuality) {
  for (const char* shape : {"sphere", "torus", "cylinder"}) {
    const SurfaceSample s = make_shape(shape)->sample(20000, 13);
    const auto f = pjtest::fit_cloud(s.points, GetParam());
    std::vector<double> q;
    for (const Jet& j : f.jets.jets) q.push_back(j.quality);
    const std::string tag = std::string(pjtest::name(GetParam())) + " clean " + shape + " quality ";
    pjtest::report(tag + "mean", pjtest::mean(q));
    pjtest::report(tag + "p10", pjtest::quantile(q, 0.1));
    EXPECT_GT(pjtest::mean(q), 0.95) << shape;
  }
}

INSTANTIATE_TEST_SUITE_P(Profiles, GroundTruth, ::testing::Values(Profile::Paper, Profile::Robust),
                         [](const auto& info) { return std::string(pjtest::name(info.param)); });

}  // namespace
