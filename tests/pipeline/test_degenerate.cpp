// Degenerate neighbourhoods on every backend (§5): never NaN/Inf, the right fallback,
// q = 0, counted. The tolerances that float arithmetic needs are named with their reason.
#include "support/backend_cases.hpp"
#include "support/test_support.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/filters.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <tuple>

using namespace pointjet;

namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  const Vec3 u = a.normalized(), v = b.normalized();
  return std::atan2(u.cross(v).norm(), std::abs(u.dot(v))) * 180.0 / M_PI;
}

// A frame's orthonormality: the OpenCL path returns float frames (re-orthonormalised in
// double on the host, so ~1e-7 is what float's rounding of the normal leaves), the
// reference exact ones up to double round-off.
constexpr double kFrameDouble = 1e-9;
constexpr double kFrameFloat = 1e-6;
// Positions and the fallback plane: float coordinates relative to the cloud's centre
// carry ~6e-8 of the cloud's extent (here ~1 to 100): 1e-5 absolute covers them.
constexpr double kPositionDouble = 1e-12;
constexpr double kPositionFloat = 1e-5;
// Normals of exact planes / lines.
constexpr double kNormalDoubleDeg = 1e-6;
constexpr double kNormalFloatDeg = 1e-2;
constexpr double kAcrossLineDouble = 1e-9;  // |n . direction| of a line's fallback normal
constexpr double kAcrossLineFloat = 1e-5;
// N = k: the fit of a noisy cap; its error is the fit's own, the same on both backends.
constexpr double kCapNormalDeg = 1.0;

using Param = std::tuple<BackendKind, Profile>;
class Degenerate : public ::testing::TestWithParam<Param> {
 protected:
  BackendKind kind() const { return std::get<0>(GetParam()); }
  Profile profile() const { return std::get<1>(GetParam()); }
  bool float_path() const { return kind() == BackendKind::OpenCL; }
  double frame_tol() const { return float_path() ? kFrameFloat : kFrameDouble; }
  double position_tol() const { return float_path() ? kPositionFloat : kPositionDouble; }
  double normal_tol() const { return float_path() ? kNormalFloatDeg : kNormalDoubleDeg; }
  double across_tol() const { return float_path() ? kAcrossLineFloat : kAcrossLineDouble; }

  // Every jet finite, a right-handed orthonormal frame; degenerate ones flat with q = 0.
  void expect_sane(const JetSet& set) const {
    for (const Jet& j : set.jets) {
      ASSERT_TRUE(j.frame.allFinite() && j.origin.allFinite());
      ASSERT_TRUE(std::isfinite(j.k1) && std::isfinite(j.k2) && std::isfinite(j.quality));
      EXPECT_NEAR((j.frame.transpose() * j.frame - Mat3::Identity()).norm(), 0.0, frame_tol());
      EXPECT_NEAR(j.frame.determinant(), 1.0, frame_tol());
      EXPECT_GE(j.quality, 0.0);
      EXPECT_LE(j.quality, 1.0);
      EXPECT_GE(j.k1, j.k2);
      if (j.degenerate) {
        EXPECT_EQ(j.k1, 0.0);
        EXPECT_EQ(j.k2, 0.0);
        EXPECT_EQ(j.quality, 0.0);
      }
    }
  }
  pjtest::BackendFit fit(const Points& p) {
    made_ = pjtest::try_backend(kind());
    return pjtest::fit_on(*made_.backend, p, profile());
  }
  bool available() {
    made_ = pjtest::try_backend(kind());
    return bool(made_.backend);
  }
  pjtest::MadeBackend made_;
};

#define PJ_SKIP_WITHOUT_BACKEND() \
  if (!available()) GTEST_SKIP() << "no OpenCL platform or device: " << made_.why_not

TEST_P(Degenerate, CollinearPointsFallBackWithANormalAcrossTheLine) {
  PJ_SKIP_WITHOUT_BACKEND();
  Points p;
  const Vec3 dir = Vec3(1, 2, -1).normalized();
  for (int i = 0; i < 200; ++i) p.push_back(Vec3(0.5, 0, 1) + 0.01 * i * dir);
  const auto f = fit(p);
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(f.jets.jets[i].normal().dot(dir), 0.0, across_tol());
    EXPECT_LT((f.jets.jets[i].origin - p[i]).norm(), position_tol());
  }
}

TEST_P(Degenerate, AllIdenticalPointsKeepTheirPosition) {
  PJ_SKIP_WITHOUT_BACKEND();
  const Points p(60, Vec3(1, -2, 3));
  const auto f = fit(p);
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
  EXPECT_EQ(f.sd, 0.0);
  for (const Jet& j : f.jets.jets) EXPECT_LT((j.origin - p[0]).norm(), position_tol());
}

// Two clusters of coincident points, 15 each: every neighbourhood holds two distinct
// positions only (a line), so every point falls back.
TEST_P(Degenerate, TwoCoincidentClustersAllFallBack) {
  PJ_SKIP_WITHOUT_BACKEND();
  Points p(15, Vec3(0, 0, 0));
  p.insert(p.end(), 15, Vec3(1, 1, 0));
  const auto f = fit(p);
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
}

// Two well-sampled planar patches far apart: no neighbourhood crosses, none degenerate.
TEST_P(Degenerate, TwoSeparateSurfacesFitNormally) {
  PJ_SKIP_WITHOUT_BACKEND();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  Points p;
  for (int i = 0; i < 400; ++i) p.emplace_back(u(rng), u(rng), 0.0);
  for (int i = 0; i < 400; ++i) p.emplace_back(100 + u(rng), 0.0, u(rng));
  const auto f = fit(p);
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, 0u);
  for (std::size_t i = 0; i < p.size(); ++i)
    EXPECT_LT(angle_deg(f.jets.jets[i].normal(), i < 400 ? Vec3::UnitZ() : Vec3::UnitY()),
              normal_tol());
}

// Five distinct positions (six copies each) on the plane z = 2: a quadric is not
// determined, the PCA plane is: the fallback is that plane.
TEST_P(Degenerate, FewerThanSixDistinctPointsFallBackToThePlane) {
  PJ_SKIP_WITHOUT_BACKEND();
  const Vec3 spots[5] = {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}, {1, 1.5, 2}, {-0.5, 0.7, 2}};
  Points p;
  for (const Vec3& s : spots) p.insert(p.end(), 6, s);
  const auto f = fit(p);
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, p.size());
  for (const Jet& j : f.jets.jets) {
    EXPECT_LT(angle_deg(j.normal(), Vec3::UnitZ()), normal_tol());
    EXPECT_NEAR(j.origin.z(), 2.0, position_tol());
  }
}

// N = k: every neighbourhood is the whole cloud (a noisy cap of a sphere); all fit.
TEST_P(Degenerate, NEqualsKFits) {
  PJ_SKIP_WITHOUT_BACKEND();
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0, 1);
  Points p;
  while (p.size() < 25) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
    if (d.z() > 0.8) p.push_back(d);
  }
  const auto f = fit(p);
  expect_sane(f.jets);
  EXPECT_EQ(f.jets.degenerate, 0u);
  const Jet j = f.jets.jets[0].aligned_to(p[0]);
  EXPECT_LT(angle_deg(j.normal(), p[0]), kCapNormalDeg);
}

// Both backends check a stage's parameters in one place (core/stage_setup): the same
// bad values are the same InputError on each, before any work.
TEST_P(Degenerate, BadParametersAreInputErrors) {
  PJ_SKIP_WITHOUT_BACKEND();
  Points p;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) p.emplace_back(0.1 * i, 0.1 * j, 0.0);
  Backend& b = *made_.backend;
  b.set_points(p, build_neighbors(p, 25));
  for (double c : {0.0, -1.0, double(INFINITY), double(NAN)}) {
    JetParams params;
    params.profile = profile();
    params.robust_c = c;
    EXPECT_THROW(b.estimate_jets(params, 0.1, 0.01), InputError) << c;
  }
  JetParams negative;
  negative.frame_iterations = -1;
  EXPECT_THROW(b.estimate_jets(negative, 0.1, 0.01), InputError);
  EXPECT_THROW(b.estimate_jets({}, NAN, 0.01), InputError);
  EXPECT_THROW(b.estimate_jets({}, 0.1, INFINITY), InputError);
  b.estimate_jets({}, 0.1, 0.01);
  FilterParams f;
  f.profile = profile();
  f.sigma_f = 0;
  PassScales scales;
  scales.sd = 0.1;
  scales.sigma_n = 0.01;
  EXPECT_THROW(b.filter_curvature(f, scales), InputError);
  EXPECT_THROW(b.filter_normals(f, scales, NormalFilter::Noisy), InputError);
  EXPECT_THROW(b.filter_points(f, scales, PointFilter::Drifting), InputError);
}

INSTANTIATE_TEST_SUITE_P(Backends, Degenerate, pjtest::every_backend_and_profile(),
                         pjtest::BackendProfileParamName());

}  // namespace
