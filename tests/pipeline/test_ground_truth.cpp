// Ground truth for the jets of every backend: plane, sphere (at three scales), cylinder,
// paraboloid apex, for both profiles, k = 25. The same truths hold on both backends; the
// tolerances that float arithmetic needs are named below with their reason.
#include "support/backend_cases.hpp"
#include "support/test_support.hpp"

#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <string>
#include <tuple>

using namespace pointjet;

namespace {

// Unoriented angle between two directions, degrees (atan2: accurate for tiny angles).
double angle_deg(const Vec3& a, const Vec3& b) {
  const Vec3 u = a.normalized(), v = b.normalized();
  return std::atan2(u.cross(v).norm(), std::abs(u.dot(v))) * 180.0 / M_PI;
}

// What an exact plane must give. Double keeps the round-off of a fit far below any
// scale of the problem (measured: max |k| s_d 4e-14, normals 2e-12 degrees). Float
// coordinates (the OpenCL path, relative to the cloud's centre) carry ~1e-7 relative
// error, which the fit over a neighbourhood of a few s_d turns into max |k| s_d ~2e-6 and
// normals within ~1e-4 degrees (measured): the float bounds leave a 5-10x margin.
struct PlaneTolerance {
  double curvature_x_sd;  // max |k| s_d (dimensionless)
  double normal_deg;      // max normal error
  double quality;         // 1 - min quality
};
constexpr PlaneTolerance kPlaneDouble{1e-12, 1e-6, 1e-12};
constexpr PlaneTolerance kPlaneFloat{1e-5, 1e-3, 1e-4};
// Smooth surfaces: the fits' own (third-order) errors dominate on both backends; the
// OpenCL path agrees with the reference within 1e-3 relative (tests/opencl), far below.
constexpr double kSphereCurvature = 0.01;    // median relative curvature error
constexpr double kSphereNormalDeg = 0.1;     // median normal error
constexpr double kCylinderCurvature = 0.02;  // median |k - k_true| R
constexpr double kCylinderDirectionDeg = 1.0;
constexpr double kApexCurvature = 0.01;  // relative
constexpr double kApexNormalDeg = 0.1;
constexpr double kApexDirectionDeg = 1.0;
constexpr double kCleanMeanQuality = 0.95;

using Param = std::tuple<BackendKind, Profile>;
class GroundTruth : public ::testing::TestWithParam<Param> {
 protected:
  BackendKind kind() const { return std::get<0>(GetParam()); }
  Profile profile() const { return std::get<1>(GetParam()); }
  std::string tag() const {
    return std::string(pjtest::backend_name(kind())) + " " + to_string(profile());
  }
};

// A tilted, shifted plane, so that rounding in every coordinate takes part.
TEST_P(GroundTruth, PlaneIsFlatExactAndPerfectQuality) {
  SurfaceSample s = make_plane(2.0)->sample(20000, 11);
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3& p : s.points) p = R * p + Vec3(3, -2, 5);
  const Vec3 truth = R.col(2);
  PJ_BACKEND_OR_SKIP(backend, kind());
  const auto f = pjtest::fit_on(*backend, s.points, profile());
  double max_k = 0, max_angle = 0, min_q = 1;
  for (const Jet& j : f.jets.jets) {
    max_k = std::max({max_k, std::abs(j.k1), std::abs(j.k2)});
    max_angle = std::max(max_angle, angle_deg(j.normal(), truth));
    min_q = std::min(min_q, j.quality);
  }
  const PlaneTolerance& tol = kind() == BackendKind::OpenCL ? kPlaneFloat : kPlaneDouble;
  pjtest::report(tag() + " plane max |k| s_d", max_k * f.sd);
  pjtest::report(tag() + " plane max normal error (deg)", max_angle);
  pjtest::report(tag() + " plane 1 - min quality", 1 - min_q);
  EXPECT_LT(max_k * f.sd, tol.curvature_x_sd);
  EXPECT_LT(max_angle, tol.normal_deg);
  EXPECT_LT(1 - min_q, tol.quality);
  EXPECT_EQ(f.jets.degenerate, 0u);
}

// Unit sphere, outward normals: the surface bends away from +n, so k1 = k2 = -1/R.
void check_sphere(BackendKind kind, Profile profile, double scale) {
  SurfaceSample s = make_sphere(1.0)->sample(20000, 7);
  for (Vec3& p : s.points) p *= scale;
  PJ_BACKEND_OR_SKIP(backend, kind);
  const auto f = pjtest::fit_on(*backend, s.points, profile);
  std::vector<double> curv_err, normal_err;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Jet j = f.jets.jets[i].aligned_to(s.normals[i]);
    const double expected = -1.0 / scale;
    curv_err.push_back(std::max(std::abs(j.k1 - expected), std::abs(j.k2 - expected)) * scale);
    normal_err.push_back(angle_deg(j.normal(), s.normals[i]));
  }
  const std::string tag = std::string(pjtest::backend_name(kind)) + " " + to_string(profile) +
                          " sphere x" + std::to_string(scale);
  pjtest::report(tag + " median relative curvature error", pjtest::median(curv_err));
  pjtest::report(tag + " median normal error (deg)", pjtest::median(normal_err));
  EXPECT_LT(pjtest::median(curv_err), kSphereCurvature);
  EXPECT_LT(pjtest::median(normal_err), kSphereNormalDeg);
  EXPECT_EQ(f.jets.degenerate, 0u);
}

TEST_P(GroundTruth, SphereCurvatureAndNormals) { check_sphere(kind(), profile(), 1.0); }
TEST_P(GroundTruth, SphereIsScaleFreeLarge) { check_sphere(kind(), profile(), 1000.0); }
TEST_P(GroundTruth, SphereIsScaleFreeSmall) { check_sphere(kind(), profile(), 0.001); }

// Cylinder of radius 1 about z: seen from the inside normal it bends towards +n around
// the circumference (k1 = 1/R, e_x tangent to the circle) and not at all along the axis.
TEST_P(GroundTruth, CylinderPrincipalCurvaturesAndDirection) {
  const SurfaceSample s = make_cylinder(1.0, 2.0)->sample(20000, 5);
  PJ_BACKEND_OR_SKIP(backend, kind());
  const auto f = pjtest::fit_on(*backend, s.points, profile());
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
  pjtest::report(tag() + " cylinder median |k1 - 1/R| R", pjtest::median(k1_err));
  pjtest::report(tag() + " cylinder median |k2| R", pjtest::median(k2_err));
  pjtest::report(tag() + " cylinder median e_x angle to circumference (deg)",
                 pjtest::median(dir_err));
  EXPECT_LT(pjtest::median(k1_err), kCylinderCurvature);
  EXPECT_LT(pjtest::median(k2_err), kCylinderCurvature);
  EXPECT_LT(pjtest::median(dir_err), kCylinderDirectionDeg);
}

// z = a x^2 + b y^2 at its apex: normal +z, k1 = 2a along x, k2 = 2b along y.
TEST_P(GroundTruth, ParaboloidApexCurvatures) {
  const double a = 0.5, b = 0.2;
  SurfaceSample s = make_paraboloid(a, b, 1.0)->sample(20000, 3);
  s.points.push_back(Vec3::Zero());  // the apex itself
  PJ_BACKEND_OR_SKIP(backend, kind());
  const auto f = pjtest::fit_on(*backend, s.points, profile());
  const Jet j = f.jets.jets.back().aligned_to(Vec3::UnitZ());
  pjtest::report(tag() + " paraboloid apex k1 / 2a - 1", j.k1 / (2 * a) - 1);
  pjtest::report(tag() + " paraboloid apex k2 / 2b - 1", j.k2 / (2 * b) - 1);
  EXPECT_NEAR(j.k1, 2 * a, kApexCurvature * 2 * a);
  EXPECT_NEAR(j.k2, 2 * b, kApexCurvature * 2 * b);
  EXPECT_LT(angle_deg(j.normal(), Vec3::UnitZ()), kApexNormalDeg);
  EXPECT_LT(angle_deg(j.ex(), Vec3::UnitX()), kApexDirectionDeg);
}

// §4: quality is high on smooth, well-sampled, noise-free surfaces. On clean data
// the robust profile measures residuals against sigma_n floored at 1e-2 s_d (fit_on, as
// the pipeline): with the measured sigma_n (only the jets' misfit) a torus falls to 0.54.
TEST_P(GroundTruth, SmoothCleanSurfacesHaveHighQuality) {
  for (const char* shape : {"sphere", "torus", "cylinder"}) {
    const SurfaceSample s = make_shape(shape)->sample(20000, 13);
    PJ_BACKEND_OR_SKIP(backend, kind());
    const auto f = pjtest::fit_on(*backend, s.points, profile());
    std::vector<double> q;
    for (const Jet& j : f.jets.jets) q.push_back(j.quality);
    pjtest::report(tag() + " clean " + shape + " mean quality", pjtest::mean(q));
    EXPECT_GT(pjtest::mean(q), kCleanMeanQuality) << shape;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, GroundTruth, pjtest::every_backend_and_profile(),
                         pjtest::BackendProfileParamName());

}  // namespace
