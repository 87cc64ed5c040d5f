// Real scans far from the origin (skipped when ../shared is absent): an airborne LiDAR tile
// at UTM coordinates near (596,700, 243,700) and a building scan. The float path agrees
// with the reference path there, and the filters leave at most 1% of the points
// unfiltered (docs/method.md §7, "Evaluation without underflow"; §13 counts).
#include "opencl_test_support.hpp"

#include <pointjet/io.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

using namespace pointjet;
using namespace pjtest;

namespace {

// What the issue of real scans asks: at most this share of the points keeps an input
// value because no neighbour's jet had a say.
constexpr double kMaxKeptInputShare = 0.01;

void expect_filtered(const std::string& what, const Report& r) {
  const double n = double(r.points);
  report(what + ": kept input (share)", double(r.underflowed) / n);
  report(what + ": with a missed ray (share)", double(r.missed_rays) / n);
  report(what + ": degenerate (share)", double(r.degenerate) / n);
  EXPECT_LE(double(r.underflowed), kMaxKeptInputShare * n) << what;
  // Distinct points: no count can exceed the cloud.
  EXPECT_LE(r.missed_rays, r.points) << what;
  EXPECT_LE(r.degenerate, r.points) << what;
}

}  // namespace

TEST(OpenCLRealScans, LidarTileFarFromTheOrigin) {
  if (shared_data_dir().empty()) GTEST_SKIP() << "../shared/data is absent";
  const Cloud tile = read_cloud(shared_data_dir() + "/lidar/b9_training.ply");
  ASSERT_GT(tile.positions[0].x(), 5e5);  // the coordinates are the survey's own
  Cloud ref, got, self;
  ref.positions = got.positions = self.positions = tile.positions;
  const Report rr = denoise(ref, {}, backend_of(BackendKind::Reference));
  const Report rg = denoise(got, {}, backend_of(BackendKind::OpenCL));
  expect_filtered("b9_training reference", rr);
  expect_filtered("b9_training opencl", rg);
  // A real tile's roofs, walls and trees make the method itself discontinuous at float's
  // rounding (side selection, Welsch weights, k-NN ties): the bar is how well the
  // reference agrees with itself when its input moves by what the float path rounds away,
  // 2^-24 of the tile's extent about its centre (the working frame, §16): 5.5e-6 s_d. Two
  // draws of it moved the reference by 0.04 and 0.13 s_d at the 99.9th percentile (k 21,
  // §12 "fine detail"); 1e-5 s_d moves it by 0.26 s_d at k 25 as well.
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : tile.positions) centre += p / double(tile.positions.size());
  double extent = 0;
  for (const Vec3& p : tile.positions) extent = std::max(extent, (p - centre).norm());
  const double rounding = std::ldexp(extent, -24);
  report("b9_training: float's rounding of the working frame / s_d", rounding / rr.sd);
  // Two draws of that perturbation: the 99.9th percentile is a handful of points.
  CloudAgreement s;
  s.positions_ok = 1;
  for (const std::uint64_t seed : {12345u, 777u}) {
    self.positions = tile.positions;
    add_gaussian_noise(self.positions, rounding, seed);
    denoise(self, {}, backend_of(BackendKind::Reference));
    const CloudAgreement d = compare_clouds(ref, self, rr.sd);
    s.positions_ok = std::min(s.positions_ok, d.positions_ok);
    s.p999_position = std::max(s.p999_position, d.p999_position);
  }
  const CloudAgreement a = compare_clouds(ref, got, rr.sd);
  report("b9_training: opencl vs reference, positions within 1e-3 s_d", a.positions_ok);
  report("b9_training: reference vs itself moved by float's rounding, the same", s.positions_ok);
  report("b9_training: opencl vs reference, 99.9th percentile / s_d", a.p999_position);
  report("b9_training: reference vs itself, 99.9th percentile / s_d", s.p999_position);
  EXPECT_GE(a.positions_ok, s.positions_ok - 1e-3);
  EXPECT_LE(a.p999_position, std::max(1e-3, 2.0 * s.p999_position));
  EXPECT_NEAR(rg.sd / rr.sd, 1.0, 1e-6);
}

TEST(OpenCLRealScans, BuildingScan) {
  if (shared_data_dir().empty()) GTEST_SKIP() << "../shared/data is absent";
  Cloud c;
  c.positions = read_cloud(shared_data_dir() + "/lidar/building.ply").positions;
  expect_filtered("building opencl", denoise(c, {}, backend_of(BackendKind::OpenCL)));
}

// The same noisy torus at the origin and at UTM-like coordinates (metres, 10 m across,
// centred near (596,700, 243,700, 80)): the float path keeps its precision there
// (docs/method.md §16) and agrees with the reference path as well as at the origin.
TEST(OpenCLRealScans, FarFromTheOriginAgreesLikeAtTheOrigin) {
  Points pts = make_torus(5.0, 1.75)->sample(8000, 7).points;
  add_gaussian_noise(pts, 0.5 * sampling_distance(build_neighbors(pts, 25)), 8);
  const Vec3 far(596700.25, 243700.5, 80.125);
  Points moved = pts;
  for (Vec3& p : moved) p += far;
  expect_denoise_agrees("torus near (596700, 243700, 80)", moved, Profile::Robust);
  Cloud here, there;
  here.positions = pts;
  there.positions = moved;
  const Report r = denoise(here, {}, backend_of(BackendKind::OpenCL));
  denoise(there, {}, backend_of(BackendKind::OpenCL));
  for (Vec3& p : there.positions) p -= far;
  const CloudAgreement a = compare_clouds(here, there, r.sd);
  report("opencl at the origin vs far: positions within 1e-3 s_d (fraction)", a.positions_ok);
  EXPECT_GE(a.positions_ok, 0.999);
}
