// The filter stages of the reference path on their own (§6, 4, 5): re-projection,
// the stable ray-quadric intersection, the non-drifting filter's zero tangential motion,
// determinism, and the underflow rule.
#include <pointjet/errors.hpp>
#include <pointjet/filters.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/shapes.hpp>

#include "core/jet_geometry.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <optional>

#include <Eigen/Geometry>
#include <cmath>

using namespace pointjet;

namespace {

// A jet at `origin` with normal `normal` and e_x as close to `ex_hint` as possible.
Jet make_jet(const Vec3& origin, const Vec3& normal, double k1, double k2,
             const Vec3& ex_hint = Vec3::UnitX()) {
  Jet j;
  j.origin = origin;
  const Vec3 n = normal.normalized();
  const Vec3 ex = (ex_hint - n * n.dot(ex_hint)).normalized();
  j.frame.col(0) = ex;
  j.frame.col(1) = n.cross(ex);
  j.frame.col(2) = n;
  j.k1 = k1;
  j.k2 = k2;
  j.set_quality(1);
  return j;
}

// A noisy sphere with its table, jets and scales: the input of one robust pass.
struct SpherePass {
  Points points;
  NeighborTable table;
  JetSet jets;
  PassScales scales;
  JetParams jp;
  FilterParams fp;

  explicit SpherePass(std::size_t n = 20000, double noise = 0.5) {
    auto sphere = make_sphere(1.0);
    points = sphere->sample(n, 11).points;
    table = build_neighbors(points, 25);
    scales.sd = sampling_distance(table);
    add_gaussian_noise(points, noise * scales.sd, 12);
    table = build_neighbors(points, 25);
    scales.sd = tangent_sampling_distance(points, table);
    scales.sigma_n = noise_level(jet_noise_samples(points, table, jp));
    jets = estimate_jets(points, table, jp, scales.sd, scales.sigma_n);
  }
};

}  // namespace

TEST(Reprojection, RecoversPrincipalCurvaturesOfATensor) {
  // Gamma = 1/2 k1 e1 e1^T + 1/2 k2 e2 e2^T in a rotated frame, re-projected onto its
  // own normal with an arbitrary basis of the plane: k1, k2, e_x come back exactly.
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 e1 = R.col(0), e2 = R.col(1), n = R.col(2);
  const Mat3 G = 0.5 * 3.0 * e1 * e1.transpose() + 0.5 * (-1.25) * e2 * e2.transpose();
  const Vec3 bx = (std::cos(0.3) * e1 + std::sin(0.3) * e2), by = n.cross(bx);
  const Jet j = reproject_gamma(G, n, bx, by);
  EXPECT_NEAR(j.k1, 3.0, 1e-12);
  EXPECT_NEAR(j.k2, -1.25, 1e-12);
  EXPECT_NEAR(std::abs(j.ex().dot(e1)), 1.0, 1e-12);
  EXPECT_NEAR(j.ex().cross(j.ey()).dot(n), 1.0, 1e-12);  // right-handed, e_z = n
  EXPECT_LT((j.gamma() - G).norm(), 1e-12);
}

TEST(Reprojection, JetUpdateOntoATiltedNormalDropsTheNormalComponent) {
  // A cylinder-like jet (k1 = 2, k2 = 0) re-oriented onto a normal tilted by 5 degrees
  // about e_x keeps k1 exactly (e_x is still in the plane) and gains no k2.
  const Jet j = make_jet(Vec3(1, 2, 3), Vec3(0, 0, 1), 2.0, 0.0);
  const Vec3 tilted = Eigen::AngleAxisd(5.0 * M_PI / 180.0, j.ex()) * j.normal();
  const Jet u = detail::reorient_jet(j, tilted);
  EXPECT_NEAR(u.k1, 2.0, 1e-12);
  EXPECT_NEAR(u.k2, 0.0, 1e-12);
  EXPECT_LT((u.normal() - tilted).norm(), 1e-12);
  EXPECT_EQ(u.origin, j.origin);
  // Handed the opposite sign, the update aligns first: the same surface comes out.
  const Jet v = detail::reorient_jet(j, -tilted);
  EXPECT_LT((v.gamma() + u.gamma()).norm(), 1e-12);
}

TEST(RayQuadric, StableRootOnANearlyFlatJet) {
  // A jet with curvature 1e-9 and a ray 0.3 above it along -e_z: the root is 0.3 to
  // full precision, where the naive formula (-B - sqrt(B^2 - 4AC)) / 2A loses every digit.
  const Jet j = make_jet(Vec3::Zero(), Vec3::UnitZ(), 1e-9, 1e-10);
  const Vec3 p(0.01, -0.02, 0.3);
  const std::optional<double> t = intersect_ray_jet(j, p, Vec3(0, 0, -1));
  ASSERT_TRUE(t);
  const double h = 0.5e-9 * 0.01 * 0.01 + 0.5e-10 * 0.02 * 0.02;
  EXPECT_NEAR(*t, 0.3 - h, 1e-15);
  // Exactly flat (A == 0): the linear root.
  const Jet flat = make_jet(Vec3::Zero(), Vec3::UnitZ(), 0, 0);
  const std::optional<double> t_flat = intersect_ray_jet(flat, p, Vec3(0, 0, 1));
  ASSERT_TRUE(t_flat);
  EXPECT_DOUBLE_EQ(*t_flat, -0.3);
}

TEST(RayQuadric, CurvedJetSmallestRootAndMiss) {
  // z = x^2 / 2 (k1 = 1): the ray from (1, 0, 2) down -e_z meets it at z = 0.5: t = 1.5.
  const Jet j = make_jet(Vec3::Zero(), Vec3::UnitZ(), 1.0, 0.0);
  const std::optional<double> down = intersect_ray_jet(j, Vec3(1, 0, 2), Vec3(0, 0, -1));
  ASSERT_TRUE(down);
  EXPECT_NEAR(*down, 1.5, 1e-14);
  // A horizontal ray below the parabola never meets it.
  EXPECT_FALSE(intersect_ray_jet(j, Vec3(0, 0, -1), Vec3(1, 0, 0)));
  // A horizontal ray above meets it twice (x = +-sqrt(2)); the nearer root is taken.
  const std::optional<double> across = intersect_ray_jet(j, Vec3(0.5, 0, 1), Vec3(1, 0, 0));
  ASSERT_TRUE(across);
  EXPECT_NEAR(*across, std::sqrt(2.0) - 0.5, 1e-14);
}

TEST(NonDrifting, TangentialDisplacementIsZero) {
  SpherePass s;
  const Points normals =
      filter_normals(s.points, s.table, s.jets, s.fp, s.scales, NormalFilter::LessNoisy).value;
  const JetSet updated = update_jets(s.jets, normals);
  const Filtered<Points> filtered =
      filter_points(s.points, s.table, updated, s.fp, s.scales, PointFilter::NonDrifting);
  const Points& moved = filtered.value;
  const FilterCounts& c = filtered.counts;
  double worst = 0, moved_max = 0;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    const Vec3 d = moved[i] - s.points[i];
    const Vec3 n = updated.jets[i].normal();
    const double tangential = (d - d.dot(n) * n).norm();
    // Relative to the point's coordinates: what round-off allows for p + t n.
    worst = std::max(worst, tangential / s.points[i].norm());
    moved_max = std::max(moved_max, d.norm());
  }
  pjtest::report("non-drifting max tangential / |p|", worst);
  pjtest::report("non-drifting max displacement / s_d", moved_max / s.scales.sd);
  pjtest::report("non-drifting missed rays", double(c.missed_rays));
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(moved_max, 0.1 * s.scales.sd);  // it did move (along the normals)
}

TEST(Filters, ResultsDoNotDependOnThreadCount) {
  SpherePass s(8000);
  RunOptions one{1, {}}, two{2, {}};
  const JetSet c1 = filter_curvature(s.points, s.table, s.jets, s.fp, s.scales, one).value;
  const JetSet c2 = filter_curvature(s.points, s.table, s.jets, s.fp, s.scales, two).value;
  const Points n1 =
      filter_normals(s.points, s.table, c1, s.fp, s.scales, NormalFilter::Noisy, one).value;
  const Points n2 =
      filter_normals(s.points, s.table, c2, s.fp, s.scales, NormalFilter::Noisy, two).value;
  const JetSet u = update_jets(c1, n1);
  const Points p1 =
      filter_points(s.points, s.table, u, s.fp, s.scales, PointFilter::Drifting, one).value;
  const Points p2 =
      filter_points(s.points, s.table, u, s.fp, s.scales, PointFilter::Drifting, two).value;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    ASSERT_EQ(c1.jets[i].k1, c2.jets[i].k1) << i;
    ASSERT_EQ(n1[i], n2[i]) << i;
    ASSERT_EQ(p1[i], p2[i]) << i;
  }
}

TEST(Filters, CurvatureFilterTightensSphereCurvatures) {
  // Unit sphere: k1 = k2 = 1 (sign by orientation). The filtered tensor scatters less.
  SpherePass s;
  const JetSet f = filter_curvature(s.points, s.table, s.jets, s.fp, s.scales).value;
  std::vector<double> before, after;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const double sgn =
        s.jets.jets[i].normal().dot(s.points[i]) > 0 ? -1.0 : 1.0;  // outward normal: k = -1
    before.push_back(std::abs(sgn * 0.5 * (s.jets.jets[i].k1 + s.jets.jets[i].k2) - 1.0));
    after.push_back(std::abs(sgn * 0.5 * (f.jets[i].k1 + f.jets[i].k2) - 1.0));
    ASSERT_LT((f.jets[i].normal() - s.jets.jets[i].normal()).norm(), 1e-15);  // normal untouched
  }
  const double mb = pjtest::median(before), ma = pjtest::median(after);
  pjtest::report("sphere |H - 1| median, jets", mb);
  pjtest::report("sphere |H - 1| median, curvature-filtered", ma);
  EXPECT_LT(ma, 0.7 * mb);
}

TEST(Filters, UnderflowKeepsTheInput) {
  // Every jet of quality 0: every weight is 0, every point keeps its input and is counted.
  SpherePass s(4000);
  for (Jet& j : s.jets.jets) j.set_quality(0);
  const Filtered<Points> normals =
      filter_normals(s.points, s.table, s.jets, s.fp, s.scales, NormalFilter::Noisy);
  EXPECT_EQ(normals.counts.underflowed, s.points.size());
  for (std::size_t i = 0; i < normals.value.size(); ++i)
    ASSERT_EQ(normals.value[i], s.jets.jets[i].normal());
  s.fp.quality_in_point_filters = true;  // robust point filters leave q_j out by default
  const Filtered<Points> moved =
      filter_points(s.points, s.table, s.jets, s.fp, s.scales, PointFilter::Drifting);
  EXPECT_EQ(moved.counts.underflowed, s.points.size());
  const Points& pts = moved.value;
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(pts[i], s.points[i]);
}

TEST(Filters, RejectsMismatchedInputsAndScales) {
  SpherePass s(2000);
  Points fewer(s.points.begin(), s.points.end() - 1);
  EXPECT_THROW(filter_points(fewer, s.table, s.jets, s.fp, s.scales, PointFilter::Drifting),
               InputError);
  PassScales bad = s.scales;
  bad.sigma_n = 0;
  EXPECT_THROW(filter_points(s.points, s.table, s.jets, s.fp, bad, PointFilter::Drifting),
               InputError);
  bad = s.scales;
  bad.sd = -1;
  EXPECT_THROW(filter_curvature(s.points, s.table, s.jets, s.fp, bad), InputError);
}
