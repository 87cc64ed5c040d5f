// Tiled runs (tiles.hpp) against the in-core run of the same cloud: every point within
// 1e-6 s_d, with tiles small enough that every point lies within two halos of a border.
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/tiles.hpp>

#include "support/backend_cases.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <unistd.h>

namespace {

using namespace pointjet;

// A rolling terrain sampled on a jittered grid of spacing 1 with Gaussian noise
// (noise x spacing along z), in input order row by row, as a scanner's tiles are.
Points terrain(int nx, int ny, double noise, unsigned seed = 5) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::normal_distribution<double> gauss(0.0, noise);
  Points p;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = i + jitter(rng), y = j + jitter(rng);
      p.emplace_back(1000.0 + x, 2000.0 + y, 3 * std::sin(x / 9) * std::cos(y / 7) + gauss(rng));
    }
  return p;
}

// Collects the tiles' points at their input indices, and checks each comes exactly once.
class MemoryWriter : public PointWriter {
 public:
  explicit MemoryWriter(std::size_t n) : seen(n, 0) {
    out.positions.resize(n);
    out.normals.resize(n);
    out.k1.resize(n);
    out.k2.resize(n);
    out.quality.resize(n);
  }
  void write(const std::vector<std::uint64_t>& index, const Cloud& c) override {
    for (std::size_t m = 0; m < index.size(); ++m) {
      const std::size_t i = std::size_t(index[m]);
      ++seen[i];
      out.positions[i] = c.positions[m];
      out.normals[i] = c.normals[m];
      out.k1[i] = c.k1[m];
      out.quality[i] = c.quality[m];
    }
  }
  void commit() override { committed = true; }
  Cloud out;
  std::vector<int> seen;
  bool committed = false;
};

struct Case {
  TiledPreset preset;
  std::size_t sample_points;  // >= the cloud: the sample is the whole cloud
};

Vec3 bounds_extent(const Points& pts) {
  Vec3 lo = pts.front(), hi = pts.front();
  for (const Vec3& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi - lo;
}

class Tiles : public ::testing::TestWithParam<BackendKind> {
 protected:
  void compare(TiledParams t, const Points& pts, std::size_t sample_points) {
    // Small neighbourhoods keep the halo, and so the test, small.
    t.params.neighbors.k = 12;
    BackendOptions backend;
    backend.kind = GetParam();
    backend.run.threads = 2;
    {
      pjtest::MadeBackend made = pjtest::try_backend(GetParam());
      if (!made.backend) GTEST_SKIP() << "no OpenCL platform or device: " << made.why_not;
    }
    TileParams tp;
    tp.sample_points = sample_points;
    tp.radius_margin = 1.0;  // the sample is the cloud's own density
    auto reader = points_reader(pts);
    TilePlan plan = plan_tiles(*reader, t, tp, backend);
    const double halo = plan.halo;
    ASSERT_GT(halo, 0);
    // Tiles at most one halo wide: every point is within half a halo of a border (and at
    // least 3 x 3 tiles where denoise's residuals grew k, and the halo with it, §12).
    const double span = std::max(bounds_extent(pts).x(), bounds_extent(pts).y());
    tp.size = std::min(halo, span / 3.5);
    plan = plan_tiles(*reader, t, tp, backend);
    ASSERT_GE(plan.nx, 3);
    ASSERT_GE(plan.ny, 3);

    MemoryWriter writer(pts.size());
    const TileReport rep = filter_tiled(*reader, writer, t, tp, backend);
    EXPECT_TRUE(writer.committed);
    EXPECT_EQ(rep.points, pts.size());
    for (int s : writer.seen) ASSERT_EQ(s, 1);
    EXPECT_GE(rep.tiles, 9u);

    // The in-core run with the scales every tile used (when the sample is the whole
    // cloud, these are the in-core run's own: checked too).
    Cloud in_core;
    PresetParams p = t.params;
    if (sample_points < pts.size()) p.fixed = plan.preset.params.fixed;
    Report r;
    if (t.preset == TiledPreset::Denoise) r = denoise(PointsView(pts), in_core, p, backend);
    if (t.preset == TiledPreset::Smooth) {
      SmoothParams s;
      static_cast<PresetParams&>(s) = p;
      s.passes = t.passes;
      r = smooth(PointsView(pts), in_core, s, backend);
    }
    if (t.preset == TiledPreset::Jets) {
      JetsParams j;
      static_cast<PresetParams&>(j) = p;
      j.filter = t.filter_jets;
      r = compute_jets(PointsView(pts), in_core, j, backend);
    }
    if (sample_points >= pts.size()) {
      ASSERT_EQ(r.measures.size(), plan.preset.params.fixed.passes.size());
      EXPECT_EQ(r.measures[0].sd, plan.preset.params.fixed.passes[0].sd);
      EXPECT_EQ(r.k, plan.preset.params.fixed.k);
    }
    const double sd = rep.scales.sd;
    double worst = 0, worst_normal = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      worst = std::max(worst, (writer.out.positions[i] - in_core.positions[i]).norm());
      worst_normal = std::max(worst_normal, (writer.out.normals[i] - in_core.normals[i]).norm());
    }
    EXPECT_LE(worst, 1e-6 * sd) << "halo " << halo << ", " << rep.tiles << " tiles";
    EXPECT_LE(worst_normal, 1e-6);
  }
};

TEST_P(Tiles, DenoiseEqualsInCore) {
  TiledParams t;
  t.preset = TiledPreset::Denoise;
  compare(t, terrain(100, 100, 0.15), 1u << 20);
}

TEST_P(Tiles, SmoothWithSampledScalesEqualsInCoreWithThem) {
  TiledParams t;
  t.preset = TiledPreset::Smooth;
  compare(t, terrain(60, 60, 0.1, 9), 1000);
}

TEST_P(Tiles, FilteredJetsEqualInCore) {
  TiledParams t;
  t.preset = TiledPreset::Jets;
  t.filter_jets = true;
  compare(t, terrain(40, 40, 0.1, 11), 1u << 20);
}

INSTANTIATE_TEST_SUITE_P(Backends, Tiles, pjtest::every_backend(), pjtest::BackendParamName());

TEST(TilesPlan, HaloFollowsThePassesAndRounds) {
  const Points pts = terrain(60, 60, 0.1);
  auto reader = points_reader(pts);
  TiledParams jets;
  jets.preset = TiledPreset::Jets;
  BackendOptions cpu;
  cpu.kind = BackendKind::Reference;
  const TilePlan a = plan_tiles(*reader, jets, {}, cpu);
  EXPECT_EQ(a.report.hops, 1);  // the jets read their row only
  TiledParams denoise;
  const TilePlan b = plan_tiles(*reader, denoise, {}, cpu);
  // Clean scan (§12): one normal round; per pass table+jets, curvature, normals, points;
  // then the output jets of the last pass (§10 step 7).
  EXPECT_EQ(b.report.hops, 9);
  EXPECT_DOUBLE_EQ(b.halo, 9 * b.report.radius);
  EXPECT_EQ(b.nx, 1);  // auto: the cloud fits the memory, one tile
}

// A LAS input streams as the PLY of the same points does (the LAS grid's points, written
// to the PLY as doubles): their tiled denoises agree on every point.
TEST(TilesLas, DenoiseOfLasEqualsDenoiseOfTheSamePointsFromPly) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("pointjet_tiles_las_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string las = (dir / "t.las").string(), ply = (dir / "t.ply").string();
  Cloud c;
  c.positions = terrain(50, 50, 0.15, 13);
  c.las = LasHeader{};
  c.las->scale = Vec3::Constant(0.001);
  c.las->offset = Vec3(1000, 2000, 0);
  write_cloud(c, las);
  Cloud grid;
  grid.positions = read_cloud(las).positions;
  write_cloud(grid, ply);

  TiledParams t;
  t.params.neighbors.k = 12;
  BackendOptions cpu;
  cpu.kind = BackendKind::Reference;
  cpu.run.threads = 2;
  TileParams tp;
  tp.radius_margin = 1.0;
  auto from_las = open_point_reader(las);
  auto from_ply = open_point_reader(ply);
  ASSERT_EQ(from_las->size(), c.size());
  // Tiles at most one halo wide, 2 x 2 at least (a grown k widens the halo, §12).
  const double span = std::max(bounds_extent(c.positions).x(), bounds_extent(c.positions).y());
  tp.size = std::min(plan_tiles(*from_las, t, tp, cpu).halo, span / 2.5);
  tp.chunk_points = 1000;  // several chunks per pass
  MemoryWriter a(c.size()), b(c.size());
  const TileReport ra = filter_tiled(*from_las, a, t, tp, cpu);
  const TileReport rb = filter_tiled(*from_ply, b, t, tp, cpu);
  std::filesystem::remove_all(dir);
  EXPECT_GE(ra.tiles, 4u);  // 2 x 2 at least
  EXPECT_EQ(ra.tiles, rb.tiles);
  for (int s : a.seen) ASSERT_EQ(s, 1);
  double worst = 0, moved = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    worst = std::max(worst, (a.out.positions[i] - b.out.positions[i]).norm());
    moved = std::max(moved, (a.out.positions[i] - grid.positions[i]).norm());
  }
  EXPECT_LE(worst, 1e-6 * ra.scales.sd);
  EXPECT_GT(moved, 1e-3 * ra.scales.sd);  // the denoise did move the points
}

TEST(TilesPlan, RefusesABudgetTooSmallForTheHalo) {
  const Points pts = terrain(60, 60, 0.1);
  auto reader = points_reader(pts);
  TileParams tp;
  tp.memory = 1000 * 400;  // 1000 points
  EXPECT_THROW(plan_tiles(*reader, TiledParams{}, tp, {}), InputError);
}

}  // namespace
