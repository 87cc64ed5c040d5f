// Normal orientation (orient.hpp) on analytic shapes: exact normals with random signs must
// come back outward, on closed, open (a hole) and disconnected surfaces.
#include <pointjet/errors.hpp>
#include <pointjet/orient.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>

namespace pointjet {
namespace {

// Fibonacci sphere: near-uniform, deterministic.
void add_sphere(Cloud& c, Points& outward, const Vec3& centre, double radius, std::size_t n,
                double max_z = 2.0) {
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
    if (z > max_z) continue;  // a hole around +z
    const double r = std::sqrt(1.0 - z * z), a = golden * double(i);
    const Vec3 u(r * std::cos(a), r * std::sin(a), z);
    c.positions.push_back(centre + radius * u);
    outward.push_back(u);
  }
}

// Torus about z (R = 1, r = 0.35), a grid in both angles.
void add_torus(Cloud& c, Points& outward) {
  for (int i = 0; i < 160; ++i)
    for (int j = 0; j < 60; ++j) {
      const double u = 2 * M_PI * i / 160.0, v = 2 * M_PI * j / 60.0;
      const Vec3 ring(std::cos(u), std::sin(u), 0);
      const Vec3 n = std::cos(v) * ring + std::sin(v) * Vec3::UnitZ();
      c.positions.push_back(ring + 0.35 * n);
      outward.push_back(n);
    }
}

// The true normals with a deterministic pseudo-random sign, as an unoriented fit gives them.
void scramble(Cloud& c, const Points& outward) {
  std::uint64_t s = 88172645463325252ull;
  c.normals.clear();
  for (const Vec3& n : outward) {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    c.normals.push_back((s & 1) ? n : Vec3(-n));
  }
}

std::size_t inward(const Cloud& c, const Points& outward) {
  std::size_t bad = 0;
  for (std::size_t i = 0; i < c.size(); ++i) bad += c.normals[i].dot(outward[i]) <= 0;
  return bad;
}

TEST(OrientMst, SphereComesBackOutward) {
  Cloud c;
  Points out;
  add_sphere(c, out, Vec3::Zero(), 1.0, 4000);
  scramble(c, out);
  const OrientReport r = orient_normals_mst(c);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(inward(c, out), 0u);
  EXPECT_GT(r.flipped, 1000u);  // about half had the wrong sign
}

TEST(OrientMst, TwoDisjointSpheresEachOutward) {
  Cloud c;
  Points out;
  add_sphere(c, out, Vec3::Zero(), 1.0, 3000);
  add_sphere(c, out, Vec3(5, 1, 0), 0.5, 1500);
  scramble(c, out);
  const OrientReport r = orient_normals_mst(c);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(inward(c, out), 0u);
}

TEST(OrientMst, SphereWithAHoleOutward) {
  Cloud c;
  Points out;
  add_sphere(c, out, Vec3::Zero(), 1.0, 4000, 0.6);  // the cap z > 0.6 is missing
  scramble(c, out);
  const OrientReport r = orient_normals_mst(c);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(inward(c, out), 0u);
}

TEST(OrientMst, TorusOutward) {
  Cloud c;
  Points out;
  add_torus(c, out);
  scramble(c, out);
  orient_normals_mst(c);
  EXPECT_EQ(inward(c, out), 0u);
}

TEST(OrientMst, DeterministicAndCurvatureFlipsWithTheNormal) {
  Cloud a;
  Points out;
  add_sphere(a, out, Vec3::Zero(), 1.0, 2000);
  scramble(a, out);
  // An ellipsoid-like jet: (1, 0.5) towards an inward normal, (-0.5, -1) outward (§5).
  a.k1.assign(a.size(), 0.0);
  a.k2.assign(a.size(), 0.0);
  a.d1.resize(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double s = a.normals[i].dot(out[i]) > 0 ? -1.0 : 1.0;
    a.k1[i] = s > 0 ? 1.0 : -0.5;  // unequal, to see the swap
    a.k2[i] = s > 0 ? 0.5 : -1.0;
    a.d1[i] = a.normals[i].unitOrthogonal();
  }
  Cloud b = a;
  orient_normals_mst(a);
  orient_normals_mst(b);
  EXPECT_EQ(a.normals, b.normals);
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Outward on a sphere of radius 1: the surface bends away from +n, curvature < 0.
    EXPECT_DOUBLE_EQ(a.k1[i], -0.5) << i;
    EXPECT_DOUBLE_EQ(a.k2[i], -1.0) << i;
    EXPECT_NEAR(a.d1[i].dot(a.normals[i]), 0.0, 1e-12);
  }
}

TEST(OrientViewpoint, TowardsTheViewpoint) {
  Cloud c;
  Points out;
  add_sphere(c, out, Vec3::Zero(), 1.0, 1000);
  scramble(c, out);
  orient_normals_towards(c, Vec3(0, 0, 0));  // from inside: every normal inward
  EXPECT_EQ(inward(c, out), c.size());
  // One scanner per point, each outside along its point's normal.
  Points eyes;
  for (std::size_t i = 0; i < c.size(); ++i) eyes.push_back(c.positions[i] * 3.0);
  const OrientReport r = orient_normals_towards(c, eyes);
  EXPECT_EQ(r.flipped, c.size());
  EXPECT_EQ(inward(c, out), 0u);
}

TEST(OrientErrors, BadInputIsAnInputError) {
  Cloud c;
  Points out;
  add_sphere(c, out, Vec3::Zero(), 1.0, 100);
  EXPECT_THROW(orient_normals_mst(c), InputError);  // no normals
  scramble(c, out);
  OrientParams p;
  p.k = 1;
  EXPECT_THROW(orient_normals_mst(c, p), InputError);
  p = OrientParams{};
  p.curvature_weight = -1;
  EXPECT_THROW(orient_normals_mst(c, p), InputError);
  p = OrientParams{};
  p.offset_weight = NAN;
  EXPECT_THROW(orient_normals_mst(c, p), InputError);
  EXPECT_THROW(orient_normals_towards(c, Points(3)), InputError);
  c.positions[5].x() = NAN;
  EXPECT_THROW(orient_normals_mst(c), InputError);
}

TEST(ScannerPositions, ReadFromTheMergeProperties) {
  Cloud c;
  c.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_TRUE(scanner_positions(c).empty());
  c.extras.push_back({"scanner_x", "float", {1, 2}});
  c.extras.push_back({"scanner_y", "float", {3, 4}});
  c.extras.push_back({"scanner_z", "float", {5, 6}});
  const Points s = scanner_positions(c);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1], Vec3(2, 4, 6));
}

}  // namespace
}  // namespace pointjet
