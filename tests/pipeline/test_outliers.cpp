// Outlier detection (outliers.hpp) on analytic shapes with noise 0.5 s_d and 1% of the
// points moved uniformly into the bounding box: the truth is known per point.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/outliers.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <random>

namespace pointjet {
namespace {

struct Injected {
  Points points;
  std::vector<std::uint8_t> moved;
  double sd = 0;
};

Injected with_outliers(const Shape& shape, std::size_t n, double fraction) {
  const NoisyCase c = make_sampled_case(shape, n, 0.5, 3);
  Injected out{c.noisy, std::vector<std::uint8_t>(n, 0), c.sd};
  const Eigen::AlignedBox3d box = shape.bounding_box();
  std::mt19937_64 rng(99);
  const auto uniform = [&] { return double(rng() >> 11) * (1.0 / 9007199254740992.0); };
  const std::size_t step = std::size_t(1.0 / fraction);
  for (std::size_t i = step / 2; i < n; i += step) {
    const Vec3 u(uniform(), uniform(), uniform());
    out.points[i] = box.min() + u.cwiseProduct(box.max() - box.min());
    out.moved[i] = 1;
  }
  return out;
}

// Every moved point farther than `far` s_d from the surface is caught (nearer ones cannot
// be told from noise), and at most `lost` of the points that were not moved are flagged.
void check(const Shape& shape, const char* name, double far, double lost) {
  const Injected c = with_outliers(shape, 20000, 0.01);
  const OutlierResult r = detect_outliers(c.points);
  std::size_t far_moved = 0, far_caught = 0, good = 0, good_flagged = 0, caught = 0, moved = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    if (c.moved[i]) {
      ++moved;
      caught += r.mask[i];
      if (shape.distance(c.points[i]) > far * c.sd) ++far_moved, far_caught += r.mask[i];
    } else {
      ++good;
      good_flagged += r.mask[i];
    }
  }
  std::printf(
      "[ MEASURED ] %s: caught %zu of %zu moved (%zu of %zu beyond %.0f s_d), %zu of "
      "%zu good flagged\n",
      name, caught, moved, far_caught, far_moved, far, good_flagged, good);
  EXPECT_EQ(far_caught, far_moved);
  EXPECT_LE(double(good_flagged), lost * double(good));
  // Precision: the flags are mostly moved points.
  EXPECT_GE(double(caught), 0.9 * double(caught + good_flagged));
}

// On a smooth surface a point 6 noise levels (3 s_d) out is beyond the distance threshold.
TEST(Outliers, SphereCatchesEveryFarOutlier) { check(*make_sphere(), "sphere", 4.0, 0.001); }

// A box's sharp edges and corners: the jets fit one side, so the far side's points are
// farther from them; they must not be flagged in bulk either.
TEST(Outliers, BoxCatchesEveryFarOutlier) { check(*make_box(Vec3(1, 1, 1)), "box", 4.0, 0.002); }

TEST(Outliers, RemoveMaskedKeepsEveryField) {
  Cloud c;
  c.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  c.quality = {0.1, 0.2, 0.3};
  c.extras.push_back({"intensity", "float", {7, 8, 9}});
  EXPECT_EQ(remove_masked(c, {0, 1, 0}), 1u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.positions[1], Vec3(2, 0, 0));
  EXPECT_EQ(c.quality[1], 0.3);
  EXPECT_EQ(c.extras[0].values[1], 9.0);
  EXPECT_THROW(remove_masked(c, {0}), InputError);
}

TEST(Outliers, BadParametersAreInputErrors) {
  const Points p = make_sphere()->sample(200, 1).points;
  OutlierParams bad;
  bad.k = 5;
  EXPECT_THROW(detect_outliers(p, bad), InputError);
  bad = OutlierParams{};
  bad.distance_threshold = 0;
  EXPECT_THROW(detect_outliers(p, bad), InputError);
  EXPECT_THROW(detect_outliers(Points(10, Vec3::Zero())), InputError);
}

}  // namespace
}  // namespace pointjet
