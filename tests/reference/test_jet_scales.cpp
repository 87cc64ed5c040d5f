// §3, "Scale": per point, a jet fits its wider row where a plain quadric explains it
// within the noise, its k nearest where the misfit shows, and a share of the wider row
// between. Checked against the exact normals of a box: the
// faces choose the wider row and their normals improve, the edges keep k.
#include <pointjet/errors.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/shapes.hpp>

#include "jet_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace pointjet;
using namespace pjtest;

namespace {

constexpr int kWide = 35;  // round(1.4 x 25), the default row of the pipeline

// A unit box at `noise` s_d, its table of kWide rows with N_25(i) first, sigma_n and s_d.
struct ScaledBox {
  std::unique_ptr<Shape> shape = make_box(Vec3(1, 1, 1));
  Points points;
  NeighborTable table;
  double sd = 0, sigma_n = 0;
  explicit ScaledBox(double noise) {
    points = shape->sample(30000, 5).points;
    const double clean_sd = sampling_distance(build_neighbors(points, kK, kThreads));
    add_gaussian_noise(points, noise * clean_sd, 6);
    table = build_neighbors(points, kWide, kThreads);
    set_base_neighborhood(table, points, kK);
    sd = tangent_sampling_distance(points, table, kThreads);
    RunOptions run;
    run.threads = kThreads;
    sigma_n = std::max(noise_level(jet_noise_samples(points, table, {}, run)), 1e-2 * sd);
  }
  // Distance from p to the nearest edge of the box (the box spans [-0.5, 0.5]^3).
  static double edge_distance(const Vec3& p) {
    Vec3 d = (p.cwiseAbs() - Vec3::Constant(0.5)).cwiseAbs();
    std::sort(d.data(), d.data() + 3);
    return std::hypot(d[0], d[1]);  // the two smallest: distances to two faces
  }
};

}  // namespace

TEST(JetScales, BaseNeighbourhoodIsTheFirstEntriesOfTheRow) {
  const ScaledBox b(0.2);
  EXPECT_EQ(b.table.k, kWide);
  EXPECT_EQ(b.table.base(), kK);
  const NeighborTable plain = build_neighbors(b.points, kK, kThreads);
  std::size_t same = 0;
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    same += std::equal(plain.row(i), plain.row(i) + kK, b.table.row(i));
    // r_i is measured to entry k - 1, as the plain table's own radius.
    ASSERT_NEAR(b.table.radius[i], plain.radius[i], 1e-6 * plain.radius[i]) << i;
  }
  EXPECT_EQ(same, b.points.size());
  NeighborTable t = b.table;
  EXPECT_THROW(set_base_neighborhood(t, b.points, 2), InputError);
  EXPECT_THROW(set_base_neighborhood(t, b.points, kWide + 1), InputError);
}

TEST(JetScales, FacesFitTheWiderRowAndEdgesKeepK) {
  ScaledBox b(0.2);
  RunOptions run;
  run.threads = kThreads;
  b.table.jet_wide = select_jet_scales(b.points, b.table, {}, b.sigma_n, run);
  ASSERT_EQ(b.table.jet_wide.size(), b.points.size());
  // Rows well inside a face (beyond 2 r_i of every edge) fit all 35; rows within 1 s_d of
  // an edge take no share of the wider row.
  std::size_t face = 0, face_wide = 0, edge = 0, edge_wide = 0;
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    const double e = ScaledBox::edge_distance(b.points[i]);
    const float t = b.table.jet_wide[i];
    ASSERT_TRUE(t >= 0 && t <= 1) << i;
    if (e > 2.0 * b.table.radius[i]) {
      ++face;
      face_wide += t == 1.0f;
    } else if (e < b.sd) {
      ++edge;
      edge_wide += t > 0.0f;
    }
  }
  const double face_share = double(face_wide) / double(face);
  const double edge_share = double(edge_wide) / double(edge);
  report("face rows that fit all 35 (share)", face_share);
  report("edge rows with a share of the 35 (share)", edge_share);
  EXPECT_GT(face_share, 0.8);
  EXPECT_LT(edge_share, 0.2);

  // On the faces the wider jets are the better estimate of the exact normal.
  JetParams params;
  const JetSet chosen = estimate_jets(b.points, b.table, params, b.sd, b.sigma_n, run);
  b.table.jet_wide.clear();
  const JetSet base = estimate_jets(b.points, b.table, params, b.sd, b.sigma_n, run);
  std::vector<double> err_chosen, err_base, edge_chosen, edge_base;
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    const double e = ScaledBox::edge_distance(b.points[i]);
    const double a = b.shape->normal_error_deg(b.points[i], chosen.jets[i].normal());
    const double c = b.shape->normal_error_deg(b.points[i], base.jets[i].normal());
    if (e > 2.0 * b.table.radius[i]) {
      err_chosen.push_back(a);
      err_base.push_back(c);
    } else if (e > b.sd) {
      edge_chosen.push_back(a);
      edge_base.push_back(c);
    }
  }
  report("face median normal error, chosen scale (deg)", median(err_chosen));
  report("face median normal error, k = 25 (deg)", median(err_base));
  report("near-edge median normal error, chosen scale (deg)", median(edge_chosen));
  report("near-edge median normal error, k = 25 (deg)", median(edge_base));
  EXPECT_LT(median(err_chosen), 0.9 * median(err_base));
  EXPECT_LT(median(edge_chosen), 1.05 * median(edge_base));
}

TEST(JetScales, RowsNoWiderThanTheBaseHaveNoChoice) {
  const Points pts = make_sphere(1.0)->sample(2000, 3).points;
  const NeighborTable t = build_neighbors(pts, kK, kThreads);
  EXPECT_TRUE(select_jet_scales(pts, t, {}, 0.01).empty());
  NeighborTable wide = build_neighbors(pts, kWide, kThreads);
  set_base_neighborhood(wide, pts, kK);
  EXPECT_THROW(select_jet_scales(pts, wide, {}, 0.0), InputError);
  wide.jet_wide.assign(pts.size(), 1.5f);
  EXPECT_THROW(estimate_jets(pts, wide, {}, 0.01, 0.001), InputError);
}
