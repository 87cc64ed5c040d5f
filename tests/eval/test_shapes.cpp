// Ground truth for the analytic shapes: sampled points lie on the surface, sampling is
// uniform by area, normals are unit and perpendicular, distances are exact.
#include <pointjet/errors.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include "support/test_support.hpp"

#include <cmath>
#include <functional>
#include <numeric>
#include <random>

using namespace pointjet;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct ShapeCase {
  std::string label;
  std::function<std::unique_ptr<Shape>()> make;
  double expected_area;
  bool
      inward_offsets_ok;  // false for the sharp box: inside, near an edge, the other face is closer
};
void PrintTo(const ShapeCase& c, std::ostream* os) { *os << c.label; }

// Independent midpoint rule for the paraboloid area over [x0, x1] x [-w, w].
double paraboloid_area(double a, double b, double w, double x0, double x1, int m = 1500) {
  double sum = 0;
  const double hx = (x1 - x0) / m, hy = 2 * w / m;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double x = x0 + (i + 0.5) * hx, y = -w + (j + 0.5) * hy;
      sum += std::sqrt(1 + 4 * a * a * x * x + 4 * b * b * y * y);
    }
  return sum * hx * hy;
}

std::vector<ShapeCase> all_cases() {
  const double r = 0.2;
  const Vec3 rb(1.0, 1.5, 2.0);
  const Vec3 c = rb / 2 - Vec3::Constant(r);
  return {
      {"plane", [] { return make_plane(2.0); }, 4.0, true},
      {"sphere", [] { return make_sphere(1.5); }, 4 * kPi * 1.5 * 1.5, true},
      {"cylinder", [] { return make_cylinder(0.8, 2.0); }, 2 * kPi * 0.8 * 2.0, true},
      {"torus", [] { return make_torus(1.0, 0.3); }, 4 * kPi * kPi * 1.0 * 0.3, true},
      {"bowl", [] { return make_paraboloid(0.5, 0.25, 1.0); },
       paraboloid_area(0.5, 0.25, 1.0, -1, 1), true},
      {"saddle", [] { return make_paraboloid(0.8, -0.6, 0.7); },
       paraboloid_area(0.8, -0.6, 0.7, -0.7, 0.7), true},
      {"trough", [] { return make_paraboloid(0.0, 0.5, 1.0); },
       paraboloid_area(0.0, 0.5, 1.0, -1, 1), true},
      {"box", [] { return make_box(Vec3(1.0, 2.0, 0.5)); }, 2 * (2.0 + 0.5 + 1.0), false},
      {"rounded_box", [=] { return make_rounded_box(rb, r); },
       8 * (c.y() * c.z() + c.x() * c.z() + c.x() * c.y()) + 4 * kPi * r * c.sum() +
           4 * kPi * r * r,
       true},
  };
}

// Chi-square statistic of observed counts against expected fractions; the bound is about
// 6 standard deviations above the mean of the distribution (dof = bins - 1).
void expect_counts_match(const std::vector<double>& counts, const std::vector<double>& fractions,
                         const std::string& what) {
  double n = 0, fsum = 0;
  for (double c : counts) n += c;
  for (double f : fractions) fsum += f;
  ASSERT_NEAR(fsum, 1.0, 1e-9) << what;
  double chi2 = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double e = n * fractions[i];
    chi2 += (counts[i] - e) * (counts[i] - e) / e;
  }
  const double dof = double(counts.size() - 1);
  pjtest::report(what + " chi2/dof", chi2 / dof);
  EXPECT_LT(chi2, dof + 6 * std::sqrt(2 * dof)) << what;
}

class EveryShape : public ::testing::TestWithParam<ShapeCase> {};

TEST_P(EveryShape, AreaMatchesClosedForm) {
  const auto shape = GetParam().make();
  EXPECT_NEAR(shape->area(), GetParam().expected_area, 1e-6 * GetParam().expected_area);
}

TEST_P(EveryShape, SamplesLieOnTheSurfaceWithUnitNormals) {
  const auto shape = GetParam().make();
  const SurfaceSample s = shape->sample(20000, 11);
  ASSERT_EQ(s.points.size(), 20000u);
  ASSERT_EQ(s.normals.size(), 20000u);
  double worst_distance = 0, worst_unit = 0, worst_agree = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    worst_distance = std::max(worst_distance, shape->distance(s.points[i]));
    worst_unit = std::max(worst_unit, std::abs(s.normals[i].norm() - 1));
    const double agree = std::abs(s.normals[i].dot(shape->normal_at_closest(s.points[i])));
    worst_agree = std::max(worst_agree, 1 - agree);
  }
  pjtest::report(GetParam().label + " max distance of samples", worst_distance);
  EXPECT_LT(worst_distance, 1e-12);
  EXPECT_LT(worst_unit, 1e-12);
  EXPECT_LT(worst_agree, 1e-9);
}

// Along the normal of a sample, the sample stays the closest point: the distance is the
// offset and the normal at the closest point is the sample's normal. This fails for any
// normal that is not perpendicular to the surface.
TEST_P(EveryShape, OffsetsAlongTheNormalAreMeasuredExactly) {
  const auto shape = GetParam().make();
  const SurfaceSample s = shape->sample(5000, 12);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> offset(GetParam().inward_offsets_ok ? -0.02 : 0.0, 0.02);
  double worst = 0, worst_normal = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const double t = offset(rng);
    const Vec3 q = s.points[i] + t * s.normals[i];
    worst = std::max(worst, std::abs(shape->distance(q) - std::abs(t)));
    worst_normal =
        std::max(worst_normal, 1 - std::abs(shape->normal_at_closest(q).dot(s.normals[i])));
  }
  pjtest::report(GetParam().label + " max offset error", worst);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_normal, 1e-9);
}

// Arbitrary points (near and far): the exact distance is never above the distance to the
// nearest of many samples, and never below it by more than the sampling gap.
TEST_P(EveryShape, DistanceAgreesWithBruteForce) {
  const auto shape = GetParam().make();
  const std::size_t n = 300000;
  const SurfaceSample dense = shape->sample(n, 13);
  Vec3 lo = dense.points[0], hi = dense.points[0];
  for (const Vec3& p : dense.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 pad = Vec3::Constant(0.3 * (hi - lo).norm());
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double gap = 5 * std::sqrt(shape->area() / double(n));
  double worst_gap = 0;
  for (int q = 0; q < 150; ++q) {
    const Vec3 t(u(rng), u(rng), u(rng));
    const Vec3 p = (lo - pad) + t.cwiseProduct(hi - lo + 2 * pad);
    double brute = INFINITY;
    for (const Vec3& s : dense.points) brute = std::min(brute, (s - p).squaredNorm());
    brute = std::sqrt(brute);
    const double exact = shape->distance(p);
    EXPECT_LE(exact, brute + 1e-12) << GetParam().label << " at " << p.transpose();
    EXPECT_LT(brute - exact, gap) << GetParam().label << " at " << p.transpose();
    worst_gap = std::max(worst_gap, brute - exact);
  }
  pjtest::report(GetParam().label + " max (brute - exact) / sampling gap", worst_gap / gap);
}

// The box holds every sample and is tight: samples reach each of its faces.
TEST_P(EveryShape, BoundingBoxIsTight) {
  const auto shape = GetParam().make();
  const Eigen::AlignedBox3d box = shape->bounding_box();
  Eigen::AlignedBox3d seen;
  for (const Vec3& p : shape->sample(50000, 14).points) {
    EXPECT_TRUE(box.contains(p));
    seen.extend(p);
  }
  const double tol = 0.02 * box.diagonal().norm();
  EXPECT_LT((seen.min() - box.min()).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((seen.max() - box.max()).cwiseAbs().maxCoeff(), tol);
}

TEST_P(EveryShape, SamplingIsDeterministicForASeed) {
  const auto shape = GetParam().make();
  const SurfaceSample a = shape->sample(1000, 7), b = shape->sample(1000, 7),
                      c = shape->sample(1000, 8);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_NE(a.points, c.points);
}

INSTANTIATE_TEST_SUITE_P(Shapes, EveryShape, ::testing::ValuesIn(all_cases()),
                         [](const auto& info) { return info.param.label; });

// --- uniformity by area, per shape, against fractions computed by hand ----------------

constexpr std::size_t kUniformN = 50000;

TEST(Uniformity, PlaneCells) {
  const auto s = make_plane(2.0)->sample(kUniformN, 21);
  std::vector<double> counts(16, 0);
  for (const Vec3& p : s.points) {
    const int i = std::min(3, int((p.x() + 1) * 2)), j = std::min(3, int((p.y() + 1) * 2));
    counts[i * 4 + j] += 1;
  }
  expect_counts_match(counts, std::vector<double>(16, 1.0 / 16), "plane cells");
}

TEST(Uniformity, SphereBandsOfEqualHeightHoldEqualArea) {
  const auto s = make_sphere(1.5)->sample(kUniformN, 22);
  std::vector<double> counts(20, 0);
  for (const Vec3& p : s.points) {
    const int band = std::min(9, int((p.z() / 1.5 + 1) * 5));
    const int half = p.x() < 0 ? 0 : 1;
    counts[band * 2 + half] += 1;
  }
  expect_counts_match(counts, std::vector<double>(20, 1.0 / 20), "sphere bands");
}

TEST(Uniformity, CylinderHeightAndAngle) {
  const auto s = make_cylinder(0.8, 2.0)->sample(kUniformN, 23);
  std::vector<double> counts(16, 0);
  for (const Vec3& p : s.points) {
    const int i = std::min(3, int((p.z() + 1) * 2));
    const int j = std::min(3, int((std::atan2(p.y(), p.x()) + kPi) / (2 * kPi) * 4));
    counts[i * 4 + j] += 1;
  }
  expect_counts_match(counts, std::vector<double>(16, 1.0 / 16), "cylinder cells");
}

TEST(Uniformity, TorusOuterSideHoldsMoreArea) {
  const double R = 1.0, r = 0.3;
  const auto s = make_torus(R, r)->sample(kUniformN, 24);
  const int bins = 8;
  std::vector<double> counts(bins, 0), fractions(bins);
  for (const Vec3& p : s.points) {
    const double theta = std::atan2(p.z(), std::hypot(p.x(), p.y()) - R) + kPi;  // [0, 2 pi)
    counts[std::min(bins - 1, int(theta / (2 * kPi) * bins))] += 1;
  }
  for (int b = 0; b < bins; ++b) {
    // Area of theta in [t0, t1] (theta measured from the inner equator): 2 pi r (R dt - r d(sin)).
    const double t0 = 2 * kPi * b / bins - kPi, t1 = 2 * kPi * (b + 1) / bins - kPi;
    fractions[b] = (R * (t1 - t0) + r * (std::sin(t1) - std::sin(t0))) / (2 * kPi * R);
  }
  expect_counts_match(counts, fractions, "torus tube angle");
}

TEST(Uniformity, ParaboloidStripsFollowTheAreaElement) {
  const double a = 0.9, b = 0.3, w = 1.0;
  const auto shape = make_paraboloid(a, b, w);
  const auto s = shape->sample(kUniformN, 25);
  const int bins = 8;
  std::vector<double> counts(bins, 0), fractions(bins);
  for (const Vec3& p : s.points) counts[std::min(bins - 1, int((p.x() + w) / (2 * w) * bins))] += 1;
  for (int i = 0; i < bins; ++i)
    fractions[i] =
        paraboloid_area(a, b, w, -w + 2 * w * i / bins, -w + 2 * w * (i + 1) / bins, 600) /
        shape->area();
  fractions.back() = 1.0 - std::accumulate(fractions.begin(), fractions.end() - 1, 0.0);
  expect_counts_match(counts, fractions, "paraboloid strips");
}

TEST(Uniformity, BoxFacesByArea) {
  const Vec3 size(1.0, 2.0, 0.5);
  const auto s = make_box(size)->sample(kUniformN, 26);
  std::vector<double> counts(6, 0), fractions(6);
  for (const Vec3& n : s.normals) {
    int a = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[a])) a = k;
    counts[2 * a + (n[a] > 0)] += 1;
  }
  const double total = 2 * (size.x() * size.y() + size.y() * size.z() + size.x() * size.z());
  for (int a = 0; a < 3; ++a)
    fractions[2 * a] = fractions[2 * a + 1] = size[(a + 1) % 3] * size[(a + 2) % 3] / total;
  expect_counts_match(counts, fractions, "box faces");
}

TEST(Uniformity, RoundedBoxFacesEdgesCorners) {
  const Vec3 size(1.0, 1.5, 2.0);
  const double r = 0.2;
  const auto shape = make_rounded_box(size, r);
  const auto s = shape->sample(kUniformN, 27);
  const Vec3 c = size / 2 - Vec3::Constant(r);
  std::vector<double> counts(3, 0);
  for (const Vec3& p : s.points) {
    int beyond = 0;  // how many coordinates lie past the inner box: 1 face, 2 edge, 3 corner
    for (int a = 0; a < 3; ++a) beyond += std::abs(p[a]) > c[a] + 1e-12;
    ASSERT_GE(beyond, 1);
    counts[beyond - 1] += 1;
  }
  const double faces = 8 * (c.y() * c.z() + c.x() * c.z() + c.x() * c.y());
  const double edges = 4 * kPi * r * c.sum(), corners = 4 * kPi * r * r;
  const double total = faces + edges + corners;
  expect_counts_match(counts, {faces / total, edges / total, corners / total}, "rounded box parts");
}

// --- known values ----------------------------------------------------------------------

TEST(KnownDistances, ClosedFormCases) {
  EXPECT_NEAR(make_sphere(1.5)->distance(Vec3::Zero()), 1.5, 1e-15);
  EXPECT_NEAR(make_sphere(1.5)->distance(Vec3(0, 0, 3)), 1.5, 1e-15);
  EXPECT_NEAR(make_plane(2.0)->distance(Vec3(2, 0, 1)), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(make_cylinder(1.0, 2.0)->distance(Vec3(1, 0, 3)), 2.0, 1e-15);
  EXPECT_NEAR(make_cylinder(1.0, 2.0)->distance(Vec3(0, 0, 0)), 1.0, 1e-15);
  EXPECT_NEAR(make_torus(1.0, 0.3)->distance(Vec3(0, 0, 0)), 0.7, 1e-15);
  EXPECT_NEAR(make_torus(1.0, 0.3)->distance(Vec3(1, 0, 0)), 0.3, 1e-15);
  EXPECT_NEAR(make_box(Vec3(1, 2, 0.5))->distance(Vec3::Zero()), 0.25, 1e-15);
  EXPECT_NEAR(make_box(Vec3(1, 2, 0.5))->distance(Vec3(1.5, 2, 0.25)), std::sqrt(2.0), 1e-15);
  // Rounded corner: from the inner box's corner (0.3, 0.3, 0.3) the surface is 0.2 away.
  const auto rounded = make_rounded_box(Vec3(1, 1, 1), 0.2);
  EXPECT_NEAR(rounded->distance(Vec3(1.3, 1.3, 1.3)), std::sqrt(3.0) - 0.2, 1e-14);
  EXPECT_NEAR(rounded->distance(Vec3::Zero()), 0.5, 1e-15);
  const Vec3 n = rounded->normal_at_closest(Vec3(-1, 1, 1));
  EXPECT_NEAR(n.dot(Vec3(-1, 1, 1).normalized()), 1.0, 1e-15);
}

TEST(KnownDistances, ParaboloidAboveItsFocusSeesACircle) {
  // z = (x^2 + y^2) / 2 seen from (0, 0, 3): the closest points form the circle rho = 2,
  // z = 2 (distance sqrt(5) < 3, the apex). The degenerate branch must find it.
  const auto bowl = make_paraboloid(0.5, 0.5, 3.0);
  EXPECT_NEAR(bowl->distance(Vec3(0, 0, 3)), std::sqrt(5.0), 1e-12);
  // Unequal curvatures: lambda = 1 / (2a) = 1 gives y = 0, x^2 = (3 - 1) / a = 4, the
  // point (2, 0, 2); the y-direction candidate (0, 1.58, 0.5) is farther.
  const auto oval = make_paraboloid(0.5, 0.2, 3.0);
  EXPECT_NEAR(oval->distance(Vec3(0, 0, 3)), std::sqrt(5.0), 1e-12);
  // Beyond the patch: nearest is the corner (1, 1, 0.5 + 0.25).
  const auto small = make_paraboloid(0.5, 0.25, 1.0);
  EXPECT_NEAR(small->distance(Vec3(3, 3, 0.75)), std::sqrt(8.0), 1e-12);
}

// --- noise and the factory ----------------------------------------------------------------

TEST(Noise, GaussianWithTheRequestedSigma) {
  const double sigma = 0.1;
  Points pts(50000, Vec3::Zero());
  add_gaussian_noise(pts, sigma, 3);
  std::vector<double> coords;
  double within_one_sigma = 0;
  for (const Vec3& p : pts)
    for (int a = 0; a < 3; ++a) {
      coords.push_back(p[a]);
      within_one_sigma += std::abs(p[a]) < sigma;
    }
  const double m = pjtest::mean(coords);
  const double sd = pjtest::rms(coords);
  pjtest::report("noise sd / sigma", sd / sigma);
  EXPECT_LT(std::abs(m), 4 * sigma / std::sqrt(double(coords.size())));
  EXPECT_NEAR(sd / sigma, 1.0, 0.01);
  EXPECT_NEAR(within_one_sigma / coords.size(), 0.682689, 0.006);

  Points again(50000, Vec3::Zero());
  add_gaussian_noise(again, sigma, 3);
  EXPECT_EQ(pts, again);
  Points untouched(10, Vec3::Ones());
  add_gaussian_noise(untouched, 0.0, 3);
  EXPECT_EQ(untouched, Points(10, Vec3::Ones()));
  EXPECT_THROW(add_gaussian_noise(untouched, -1.0, 3), InputError);
  EXPECT_THROW(add_gaussian_noise(untouched, NAN, 3), InputError);
}

TEST(Factory, EveryNameAndBadInput) {
  for (const char* name :
       {"plane", "sphere", "cylinder", "torus", "box", "rounded-box", "paraboloid"}) {
    const auto shape = make_shape(name);
    EXPECT_EQ(shape->name(), name);
    EXPECT_GT(shape->area(), 0.0);
  }
  EXPECT_THROW(make_shape("teapot"), InputError);
  EXPECT_THROW(make_sphere(-1.0), InputError);
  EXPECT_THROW(make_sphere(NAN), InputError);
  EXPECT_THROW(make_torus(1.0, 1.0), InputError);
  EXPECT_THROW(make_cylinder(1.0, 0.0), InputError);
  EXPECT_THROW(make_box(Vec3(1, 0, 1)), InputError);
  EXPECT_THROW(make_rounded_box(Vec3(1, 1, 1), 0.6), InputError);
  EXPECT_THROW(make_rounded_box(Vec3(1, 1, 1), 0.0), InputError);
  EXPECT_THROW(make_paraboloid(INFINITY, 0.0, 1.0), InputError);
  EXPECT_THROW(make_paraboloid(1.0, 0.0, -1.0), InputError);
}

}  // namespace
