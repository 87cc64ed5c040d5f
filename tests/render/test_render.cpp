// Pictures of the unit sphere against what the geometry predicts: the silhouette's area
// (orthographic and perspective), no holes, headlight shading from centre to limb, and
// the colours of a known quality, curvature and error.
#include "render/sphere_scene.hpp"
#include "support/test_support.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/render.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

using pjtest::near;
using pjtest::sphere_cloud;
using pointjet::ColorMode;
using pointjet::Rgb;
using pointjet::Vec3;

bool is_background(const pointjet::Image& im, int x, int y) {
  return im.pixel(x, y) == Rgb{255, 255, 255};
}

// Pixels of the plot that show a point, and their centroid.
struct Blob {
  std::size_t area = 0;
  double cx = 0, cy = 0;
};
Blob blob(const pointjet::Render& r) {
  Blob b;
  for (int y = 0; y < r.plot_height; ++y)
    for (int x = 0; x < r.image.width; ++x)
      if (!is_background(r.image, x, y)) {
        ++b.area;
        b.cx += x + 0.5;
        b.cy += y + 0.5;
      }
  b.cx /= double(b.area);
  b.cy /= double(b.area);
  return b;
}

const pointjet::Cloud& sphere() {
  static const pointjet::Cloud c = sphere_cloud();
  return c;
}

// Orthographic: one unit is pixels_per_unit pixels everywhere, so the unit sphere's
// silhouette is a disc of radius R = pixels_per_unit. A disc tangent near the limb
// reaches past it by at most r^2 / 2R (0.1 px here: r = 1.5 s_d ~ 6 px, R ~ 160 px), and
// the boundary pixels round either way. So the silhouette's equivalent radius
// sqrt(area / pi) must be R within one pixel.
TEST(RenderSphere, OrthographicSilhouetteIsPiRSquared) {
  for (pointjet::View view : {pointjet::View::Front, pointjet::View::Top, pointjet::View::Iso}) {
    pointjet::RenderParams p;
    p.width = 480;
    p.height = 360;
    p.view = view;
    const pointjet::Render r = pointjet::render_cloud(sphere(), p);
    const Blob b = blob(r);
    const double R = r.pixels_per_unit;
    const double equivalent = std::sqrt(double(b.area) / M_PI);
    pjtest::report(std::string("silhouette radius - R, pixels, ") + pointjet::to_string(view),
                   equivalent - R);
    EXPECT_NEAR(equivalent, R, 1.0) << pointjet::to_string(view);
    EXPECT_EQ(b.area, r.covered_pixels);
    // Centred in the plot (the framing fits the cloud's extent; samples reach within a
    // few s_d of the true extremes).
    EXPECT_NEAR(b.cx, 0.5 * r.image.width, 1.0);
    EXPECT_NEAR(b.cy, 0.5 * r.plot_height, 1.0);
  }
}

// Perspective from (0, 0, 5): the silhouette is the cone tangent to the sphere, of
// half-angle asin(1 / 5), so its radius in pixels is focal * tan(asin(1 / 5)) with
// focal = pixels_per_unit * 5 (the scale at the distance of `at`).
TEST(RenderSphere, PerspectiveSilhouetteIsTheTangentCone) {
  pointjet::RenderParams p;
  p.projection = pointjet::Projection::Perspective;
  p.eye = Vec3(0, 0, 5);
  p.at = Vec3(0, 0, 0);
  p.fov_deg = 30;
  const pointjet::Render r = pointjet::render_cloud(sphere(), p);
  const double focal = r.pixels_per_unit * 5;
  const double R = focal * std::tan(std::asin(1.0 / 5));
  const double equivalent = std::sqrt(double(blob(r).area) / M_PI);
  pjtest::report("perspective silhouette radius - predicted, pixels", equivalent - R);
  EXPECT_NEAR(equivalent, R, 1.0);
}

// Inside 0.97 R at most one pixel in 10^4 is a hole at the default disc size (a hole
// that small reads as none); at 0.8 s_d a few percent are.
TEST(RenderSphere, SphereHasNoHoles) {
  const auto holes = [](double scale) {
    pointjet::RenderParams p;
    p.width = 480;
    p.height = 360;
    p.radius_scale = scale;
    const pointjet::Render r = pointjet::render_cloud(sphere(), p);
    const double R = r.pixels_per_unit, cx = 0.5 * r.image.width, cy = 0.5 * r.plot_height;
    std::size_t inside = 0, empty = 0;
    for (int y = 0; y < r.plot_height; ++y)
      for (int x = 0; x < r.image.width; ++x)
        if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) < 0.97 * R) {
          ++inside;
          empty += is_background(r.image, x, y);
        }
    return double(empty) / double(inside);
  };
  const double at_default = holes(pointjet::RenderParams{}.radius_scale);
  const double at_08 = holes(0.8);
  pjtest::report("hole fraction at the default disc radius", at_default);
  pjtest::report("hole fraction at 0.8 s_d", at_08);
  EXPECT_LT(at_default, 1e-4);
  EXPECT_GT(at_08, 0.01);
}

// Headlight: the shade is 0.25 + 0.75 |n . v|. At the centre n . v = 1: the colour map's
// colour itself. At x = 0.9 R the visible disc is one whose centre lies within r of the
// pixel, so n . v lies between its values at 0.9 R -+ r.
TEST(RenderSphere, ShadingFollowsTheNormalFromCentreToLimb) {
  pointjet::RenderParams p;  // quality 0.5 everywhere: the range is [0, 1], t = 0.5
  const pointjet::Render r = pointjet::render_cloud(sphere(), p);
  const int cx = r.image.width / 2, cy = r.plot_height / 2;
  const Rgb base = pointjet::viridis(0.5);
  EXPECT_TRUE(near(r.image.pixel(cx, cy), base, 2));

  const double R = r.pixels_per_unit, rho = r.disc_radius;
  const int x = cx + int(std::lround(0.9 * R));
  const double u = (x + 0.5 - 0.5 * r.image.width) / R;  // x of the pixel, world units
  const auto shade = [](double xx) { return 0.25 + 0.75 * std::sqrt(1 - xx * xx); };
  const double hi = shade(u - rho), lo = shade(std::min(u + rho, 1.0));
  const Rgb limb = r.image.pixel(x, cy);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GE(limb[c], std::floor(base[c] * lo) - 1) << c;
    EXPECT_LE(limb[c], std::ceil(base[c] * hi) + 1) << c;
  }
  // The brightness falls monotonically along the radius (sampled every 10% of R).
  double previous = 1e9;
  for (int k = 0; k <= 9; ++k) {
    const Rgb c = r.image.pixel(cx + int(std::lround(0.1 * k * R)), cy);
    const double luminance = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
    EXPECT_LE(luminance, previous + 1) << k;
    previous = luminance;
  }
}

// k1 = k2 = 1/r seen from outside, whichever way each jet's normal points: the
// robust range is symmetric, [-1, 1], so the centre shows the top of the diverging map;
// with the range [-2, 2] it shows t = 0.75. The same from behind the sphere.
TEST(RenderSphere, CurvatureOfASphereMapsToThePredictedColour) {
  const pointjet::Cloud small = sphere_cloud(6000);
  for (ColorMode mode : {ColorMode::MeanCurvature, ColorMode::K1, ColorMode::K2})
    for (pointjet::View view : {pointjet::View::Front, pointjet::View::Back}) {
      pointjet::RenderParams p;
      p.width = 200;
      p.height = 150;
      p.color = mode;
      p.view = view;
      pointjet::Render r = pointjet::render_cloud(small, p);
      EXPECT_DOUBLE_EQ(r.range_min, -1.0);
      EXPECT_DOUBLE_EQ(r.range_max, 1.0);
      const int cx = r.image.width / 2, cy = r.plot_height / 2;
      EXPECT_TRUE(near(r.image.pixel(cx, cy), pointjet::diverging(1.0), 2))
          << pointjet::to_string(mode);
      p.range_min = -2;
      p.range_max = 2;
      r = pointjet::render_cloud(small, p);
      EXPECT_TRUE(near(r.image.pixel(cx, cy), pointjet::diverging(0.75), 2))
          << pointjet::to_string(mode);
    }
}

// Every point 0.02 off the unit sphere, error in units of s_d = 0.01: a constant 2. The
// robust error range runs from 0 to its 98th percentile, [0, 2], so the colour is the top
// of viridis; with the range [0, 4] it is viridis(0.5).
TEST(RenderSphere, ErrorAgainstTheReferenceMapsToThePredictedColour) {
  pointjet::Cloud c = sphere();
  for (Vec3& q : c.positions) q *= 1.02;
  const auto reference = pointjet::make_sphere(1.0);
  pointjet::RenderParams p;
  p.width = 200;
  p.height = 150;
  p.color = ColorMode::Error;
  p.error_sd = 0.01;
  pointjet::Render r = pointjet::render_cloud(c, p, reference.get());
  EXPECT_EQ(r.range_min, 0.0);
  EXPECT_NEAR(r.range_max, 2.0, 1e-9);
  EXPECT_NE(r.bar_title.find("S_D"), std::string::npos);
  const int cx = r.image.width / 2, cy = r.plot_height / 2;
  EXPECT_TRUE(near(r.image.pixel(cx, cy), pointjet::viridis(1.0), 2));
  p.range_min = 0;
  p.range_max = 4;
  r = pointjet::render_cloud(c, p, reference.get());
  EXPECT_TRUE(near(r.image.pixel(cx, cy), pointjet::viridis(0.5), 2));
}

// Normal colours: at the centre of the front view the normal toward the viewer is +z,
// (0.5, 0.5, 1) x 255; from the back it is -z. The disc seen there may be any whose
// centre lies within r of the view axis, whose normal is off +z by up to r (unit
// sphere): up to 127.5 r levels in x and y. Estimated normals (PCA of 16 neighbours)
// must stay within the same bound.
TEST(RenderSphere, NormalColoursFromStoredAndEstimatedNormals) {
  pointjet::Cloud plain;
  plain.positions = sphere().positions;
  for (const pointjet::Cloud* c :
       std::initializer_list<const pointjet::Cloud*>{&sphere(), &plain}) {
    pointjet::RenderParams p;
    p.width = 200;
    p.height = 150;
    p.color = ColorMode::Normal;
    const pointjet::Render front = pointjet::render_cloud(*c, p);
    const int levels = int(std::ceil(127.5 * front.disc_radius)) + 1;
    EXPECT_EQ(front.plot_height, p.height);  // no bar
    EXPECT_TRUE(near(front.image.pixel(p.width / 2, p.height / 2), Rgb{128, 128, 255}, levels));
    p.view = pointjet::View::Back;
    const pointjet::Render back = pointjet::render_cloud(*c, p);
    EXPECT_TRUE(near(back.image.pixel(p.width / 2, p.height / 2), Rgb{128, 128, 0}, levels));
  }
}

TEST(RenderSphere, DeterministicForAnyThreadCount) {
  pointjet::Cloud plain;
  plain.positions = sphere().positions;
  plain.quality = sphere().quality;
  pointjet::RenderParams p;
  p.width = 200;
  p.height = 150;
  p.threads = 1;
  const pointjet::Render a = pointjet::render_cloud(plain, p);
  p.threads = 0;
  const pointjet::Render b = pointjet::render_cloud(plain, p);
  EXPECT_EQ(a.image.rgb, b.image.rgb);
}

TEST(RenderErrors, BadInputIsAnInputErrorThatSaysWhatToDo) {
  const auto message = [](const pointjet::Cloud& c, const pointjet::RenderParams& p,
                          const pointjet::Shape* ref = nullptr) {
    try {
      pointjet::render_cloud(c, p, ref);
    } catch (const pointjet::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  pointjet::Cloud plain;
  plain.positions = sphere().positions;
  pointjet::RenderParams p;
  EXPECT_NE(message(plain, p).find("`pointjet jets`"), std::string::npos);
  p.color = ColorMode::K1;
  EXPECT_NE(message(plain, p).find("k1"), std::string::npos);
  p.color = ColorMode::Error;
  EXPECT_NE(message(plain, p).find("reference"), std::string::npos);
  p = {};
  EXPECT_NE(message(pointjet::Cloud{}, p).find("no points"), std::string::npos);
  pointjet::Cloud bad = sphere();
  bad.positions[7].x() = NAN;
  EXPECT_NE(message(bad, p).find("point 7"), std::string::npos);
  p.width = 8;
  EXPECT_NE(message(sphere(), p).find("16..8192"), std::string::npos);
  p = {};
  p.range_min = 1;
  p.range_max = 0;
  EXPECT_NE(message(sphere(), p).find("min < max"), std::string::npos);
  p = {};
  p.eye = Vec3(0, 0, 1);
  EXPECT_NE(message(sphere(), p).find("both"), std::string::npos);
  p.at = Vec3(0, 0, 1);
  EXPECT_NE(message(sphere(), p).find("same point"), std::string::npos);
  p.at = Vec3(0, 1, 1);
  EXPECT_NE(message(sphere(), p).find("parallel"), std::string::npos);
  EXPECT_THROW(pointjet::color_mode_from_string("curvature"), pointjet::InputError);
  EXPECT_THROW(pointjet::view_from_string("side"), pointjet::InputError);
}

}  // namespace
