// Real scans far from the origin (skipped when ../shared is absent): an airborne LiDAR tile
// at UTM coordinates near (596,700, 243,700) and a building scan. The float path agrees
// with the reference path there, and the filters leave at most 1% of the points
// unfiltered (docs/method.md §7, "Evaluation without underflow"; §13 counts).
#include "opencl_test_support.hpp"

#include <pointjet/io.hpp>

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
  // reference agrees with itself when its input moves by 1e-6 s_d (OpenCLPresets).
  add_gaussian_noise(self.positions, 1e-6 * rr.sd, 12345);
  denoise(self, {}, backend_of(BackendKind::Reference));
  const CloudAgreement a = compare_clouds(ref, got, rr.sd);
  const CloudAgreement s = compare_clouds(ref, self, rr.sd);
  report("b9_training: opencl vs reference, positions within 1e-3 s_d", a.positions_ok);
  report("b9_training: reference vs itself moved 1e-6 s_d, the same", s.positions_ok);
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
