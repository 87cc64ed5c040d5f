// Exact point-to-mesh distance: the triangle formula against an independent one, the BVH
// against brute force, mesh sampling, and normals where faces tie.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include "eval/eval_test_support.hpp"
#include "eval/triangle_distance.hpp"
#include "support/test_support.hpp"

#include <random>

using namespace pointjet;
using pjtest::torus_mesh;

namespace {

// Independent closest point: the plane projection when it falls inside (barycentric
// coordinates by solving the 2x2 normal equations), else the nearest of the edges.
Vec3 reference_closest(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - a, w = p - a;
  Eigen::Matrix2d g;
  g << u.dot(u), u.dot(v), u.dot(v), v.dot(v);
  const Eigen::Vector2d st = g.ldlt().solve(Eigen::Vector2d(u.dot(w), v.dot(w)));
  if (std::abs(g.determinant()) > 1e-20 && st.x() >= 0 && st.y() >= 0 && st.x() + st.y() <= 1)
    return a + st.x() * u + st.y() * v;
  Vec3 best = detail::closest_on_segment(p, a, b);
  for (const Vec3& q : {detail::closest_on_segment(p, b, c), detail::closest_on_segment(p, c, a)})
    if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
  return best;
}

// The unit cube [0,1]^3 as 12 triangles, outward.
Mesh cube_mesh() {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({q[0], q[1], q[2]});
    m.faces.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TEST(TriangleDistance, MatchesAnIndependentFormula) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0;
  for (int t = 0; t < 20000; ++t) {
    const Vec3 a(g(rng), g(rng), g(rng));
    Vec3 b(g(rng), g(rng), g(rng)), c(g(rng), g(rng), g(rng));
    if (t % 10 == 0) c = a + (b - a) * 0.3 + Vec3(0, 0, 1e-4);  // slivers
    const Vec3 p = 2.0 * Vec3(g(rng), g(rng), g(rng));
    const double d = (detail::closest_on_triangle(p, a, b, c) - p).norm();
    const double e = (reference_closest(p, a, b, c) - p).norm();
    worst = std::max(worst, std::abs(d - e));
  }
  pjtest::report("max |ericson - reference| over 20000 triangles", worst);
  EXPECT_LT(worst, 1e-12);
}

TEST(TriangleDistance, DegenerateTrianglesAreSegmentsOrPoints) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), p(0.5, 2, 0);
  EXPECT_NEAR((detail::closest_on_triangle(p, a, b, b) - p).norm(), 2.0, 1e-15);  // segment
  EXPECT_NEAR((detail::closest_on_triangle(p, a, b, Vec3(0.5, 0, 0)) - p).norm(), 2.0,
              1e-15);                                                                  // collinear
  EXPECT_NEAR((detail::closest_on_triangle(p, a, a, a) - p).norm(), p.norm(), 1e-15);  // point
}

TEST(MeshDistance, BvhEqualsBruteForce) {
  const Mesh mesh = torus_mesh(60, 30);
  const MeshDistance index(mesh);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int q = 0; q < 3000; ++q) {
    const Vec3 p(u(rng), u(rng), 0.5 * u(rng));
    double brute = INFINITY;
    for (const auto& t : mesh.faces)
      brute =
          std::min(brute, (detail::closest_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                                       mesh.vertices[t[2]]) -
                           p)
                              .squaredNorm());
    const MeshDistance::Closest c = index.closest(p);
    ASSERT_EQ(c.distance, std::sqrt(brute)) << p.transpose();
    ASSERT_NEAR((c.point - p).norm(), c.distance, 1e-14);
  }
}

TEST(MeshDistance, TiesAtEdgesGiveEveryFace) {
  const MeshDistance cube(cube_mesh());
  // Outside the edge x = 1, z = 1: the faces x = 1 and z = 1 (two triangles each
  // touch the edge at this y: one per face here) are all at the same distance.
  const Vec3 p(1.1, 0.5, 1.1);
  EXPECT_NEAR(cube.distance(p), std::sqrt(0.02), 1e-15);
  const auto faces = cube.closest_faces(p, 1e-12);
  ASSERT_GE(faces.size(), 2u);
  bool saw_x = false, saw_z = false;
  for (Index f : faces) {
    saw_x |= std::abs(cube.face_normal(f).x()) > 0.99;
    saw_z |= std::abs(cube.face_normal(f).z()) > 0.99;
  }
  EXPECT_TRUE(saw_x && saw_z);
  // As a Shape, either face's normal is a zero error there; a 45-degree one is 45.
  const auto surface = make_mesh_surface(cube_mesh());
  EXPECT_NEAR(surface->normal_error_deg(p, Vec3::UnitX()), 0.0, 1e-12);
  EXPECT_NEAR(surface->normal_error_deg(p, -Vec3::UnitZ()), 0.0, 1e-12);
  EXPECT_NEAR(surface->normal_error_deg(p, Vec3(1, 0, 1)), 45.0, 1e-9);
  EXPECT_NEAR(surface->normal_error_deg(Vec3(0.5, 0.5, 0.9), Vec3(0, 0, 1)), 0.0, 1e-12);
  EXPECT_NEAR(surface->normal_error_deg(Vec3(0.5, 0.5, 0.9), Vec3(1, 0, 0)), 90.0, 1e-12);
  // The analytic sharp box agrees.
  const auto box = make_box(Vec3(1, 1, 1));
  const Vec3 q = p - Vec3::Constant(0.5);
  EXPECT_NEAR(box->normal_error_deg(q, Vec3::UnitX()), 0.0, 1e-12);
  EXPECT_NEAR(box->normal_error_deg(q, Vec3::UnitZ()), 0.0, 1e-12);
  EXPECT_NEAR(box->normal_error_deg(q, Vec3::UnitY()), 90.0, 1e-12);
}

TEST(MeshSampling, OnTheMeshWithFaceNormals) {
  const Mesh mesh = torus_mesh(40, 20);
  const MeshDistance index(mesh);
  const SurfaceSample s = sample_mesh(mesh, 20000, 3);
  double worst = 0;
  for (const Vec3& p : s.points) worst = std::max(worst, index.distance(p));
  EXPECT_LT(worst, 1e-14);
  // A sample within rounding of an edge may find the neighbouring face closest; all but
  // a handful find their own face.
  std::size_t same = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    same += unoriented_angle_deg(s.normals[i], index.face_normal(index.closest(s.points[i]).face)) <
            1e-9;
  EXPECT_GT(double(same) / s.points.size(), 0.999);
  EXPECT_EQ(sample_mesh(mesh, 100, 3).points, sample_mesh(mesh, 100, 3).points);
  EXPECT_NE(sample_mesh(mesh, 100, 3).points, sample_mesh(mesh, 100, 4).points);
}

TEST(MeshSampling, UniformByArea) {
  // Two triangles of areas 1/2 and 3/2 side by side, and uniformity inside a triangle:
  // the strip of the big triangle near its apex (top quarter of its height) holds 1/16.
  Mesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0),
                Vec3(2, 0, 0), Vec3(5, 0, 0), Vec3(2, 1, 0)};
  m.faces = {{0, 1, 2}, {3, 4, 5}};
  const SurfaceSample s = sample_mesh(m, 40000, 5);
  double big = 0, apex = 0;
  for (const Vec3& p : s.points) {
    if (p.x() >= 2) {
      big += 1;
      apex += p.y() > 0.75;
    }
  }
  const double n = double(s.points.size());
  pjtest::report("fraction on the big triangle (0.75)", big / n);
  EXPECT_NEAR(big / n, 0.75, 4 * std::sqrt(0.75 * 0.25 / n));
  EXPECT_NEAR(apex / big, 1.0 / 16, 4 * std::sqrt(1.0 / 16 * 15 / 16 / big));
}

TEST(MeshSampling, EdgeLengthAndBadMeshes) {
  Mesh square;
  square.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  square.faces = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_NEAR(mean_edge_length(square), (4 + std::sqrt(2.0)) / 5, 1e-15);
  EXPECT_NEAR(MeshDistance(square).area(), 1.0, 1e-15);

  Mesh bad = square;
  bad.faces.push_back({0, 1, 7});
  EXPECT_THROW(sample_mesh(bad, 10, 1), InputError);
  EXPECT_THROW(MeshDistance{bad}, InputError);
  EXPECT_THROW(sample_mesh(Mesh{}, 10, 1), InputError);
  Mesh flat = square;
  flat.vertices[2] = Vec3(0.5, 0, 0);
  flat.vertices[3] = Vec3(0.2, 0, 0);
  EXPECT_THROW(sample_mesh(flat, 10, 1), InputError);  // zero area
  Mesh nan = square;
  nan.vertices[1].x() = NAN;
  EXPECT_THROW(MeshDistance{nan}, InputError);
}

TEST(MeshDistance, FandiskSamplesAreOnIt) {
  const std::string dir = pjtest::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data is absent";
  const Mesh mesh = read_mesh(dir + "/meshes/fandisk.off");
  const MeshDistance index(mesh);
  const double diag = index.bounding_box().diagonal().norm();
  const SurfaceSample s = sample_mesh(mesh, 20000, 9);
  double worst = 0;
  for (const Vec3& p : s.points) worst = std::max(worst, index.distance(p));
  pjtest::report("fandisk: max distance of samples / diagonal", worst / diag);
  EXPECT_LT(worst, 1e-12 * diag);
  // Pushed off along its face normal by t, a sample is t away unless another face is
  // nearer (concave creases): wrong normals or distances would break this for most.
  const double t = 1e-4 * diag;
  std::size_t exact = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const double d = index.distance(s.points[i] + t * s.normals[i]);
    EXPECT_LE(d, t * (1 + 1e-9));
    exact += std::abs(d - t) < 1e-9 * t;
  }
  pjtest::report("fandisk: fraction of offsets measured exactly", double(exact) / s.points.size());
  EXPECT_GT(double(exact) / s.points.size(), 0.95);
}

}  // namespace

namespace {

TEST(Creases, CubeHasTwelveSharpEdgesAndFlatDiagonals) {
  const Mesh cube = cube_mesh();
  const auto edges = crease_edges(cube);
  EXPECT_EQ(edges.size(), 12u);  // the 6 face diagonals are flat
  for (const auto& e : edges)
    EXPECT_NEAR((cube.vertices[std::size_t(e[0])] - cube.vertices[std::size_t(e[1])]).norm(), 1.0,
                1e-15);
  const auto d =
      crease_distances({Vec3(0.5, 0.5, 1.2), Vec3(0.5, 0.5, 0.5), Vec3(1.0, 0.3, 1.0)}, cube);
  EXPECT_NEAR(d[0], std::sqrt(0.25 + 0.04), 1e-15);
  EXPECT_NEAR(d[1], std::sqrt(0.5), 1e-15);
  EXPECT_EQ(d[2], 0.0);
  // A smooth closed torus has none at 30 degrees; at 1 degree every grid edge is one,
  // but not the quads' diagonals (the grid's quads are planar trapezoids).
  const Mesh torus = torus_mesh(40, 20);
  EXPECT_TRUE(crease_edges(torus).empty());
  EXPECT_TRUE(std::isinf(crease_distances({Vec3::Zero()}, torus)[0]));
  EXPECT_EQ(crease_edges(torus, 1.0).size(), torus.faces.size());
  // An open square: its 4 boundary edges.
  Mesh square;
  square.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  square.faces = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(crease_edges(square).size(), 4u);
}

TEST(Creases, FandiskHasItsFeatureLines) {
  const std::string dir = pjtest::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data is absent";
  const Mesh mesh = read_mesh(dir + "/meshes/fandisk.off");
  const auto edges = crease_edges(mesh);
  double length = 0;
  for (const auto& e : edges)
    length += (mesh.vertices[std::size_t(e[0])] - mesh.vertices[std::size_t(e[1])]).norm();
  const double diag = MeshDistance(mesh).bounding_box().diagonal().norm();
  pjtest::report("fandisk crease edges (30 deg)", double(edges.size()));
  pjtest::report("fandisk crease length / diagonal", length / diag);
  EXPECT_GT(edges.size(), 100u);
  EXPECT_LT(edges.size(), mesh.faces.size() / 4);
  EXPECT_GT(length, 3 * diag);
}

}  // namespace
