// The colour maps against their published values, the bar's ticks and labels, and the
// bar in a rendered picture.
#include "render/color_bar.hpp"
#include "render/font.hpp"
#include "render/sphere_scene.hpp"

#include <pointjet/render.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

using pjtest::near;
using pointjet::Rgb;

// CIELAB lightness L* of an sRGB colour (D65).
double lightness(const Rgb& c) {
  const auto linear = [](double v) {
    v /= 255;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  const double y = 0.2126 * linear(c[0]) + 0.7152 * linear(c[1]) + 0.0722 * linear(c[2]);
  const double f = y > 216.0 / 24389 ? std::cbrt(y) : (24389.0 / 27 * y + 16) / 116;
  return 116 * f - 16;
}

// matplotlib's viridis at 0, 1/4, 1/2, 3/4, 1 (#440154 #3b528b #21918c #5ec962 #fde725);
// nine stops interpolated stay within 3 levels of the full map.
TEST(ColorMaps, ViridisMatchesThePublishedMapAndBrightensMonotonically) {
  EXPECT_TRUE(near(pointjet::viridis(0.0), Rgb{68, 1, 84}, 0));
  EXPECT_TRUE(near(pointjet::viridis(0.25), Rgb{59, 82, 139}, 3));
  EXPECT_TRUE(near(pointjet::viridis(0.5), Rgb{33, 145, 140}, 3));
  EXPECT_TRUE(near(pointjet::viridis(0.75), Rgb{94, 201, 98}, 3));
  EXPECT_TRUE(near(pointjet::viridis(1.0), Rgb{253, 231, 37}, 0));
  for (int i = 1; i <= 100; ++i)
    EXPECT_GT(lightness(pointjet::viridis(i / 100.0)),
              lightness(pointjet::viridis((i - 1) / 100.0)));
  EXPECT_EQ(pointjet::viridis(-1), pointjet::viridis(0));
  EXPECT_EQ(pointjet::viridis(NAN), pointjet::viridis(0));
  EXPECT_EQ(pointjet::viridis(2), pointjet::viridis(1));
}

// Moreland's cool-warm: blue, grey, red. By design its two halves have equal lightness
// L*: the stops mirror within 0.2 L*, and L* rises from either end to the grey centre.
TEST(ColorMaps, DivergingIsBlueGreyRedAndBalanced) {
  EXPECT_TRUE(near(pointjet::diverging(0), Rgb{59, 76, 192}, 0));
  EXPECT_TRUE(near(pointjet::diverging(0.5), Rgb{221, 221, 221}, 0));
  EXPECT_TRUE(near(pointjet::diverging(1), Rgb{180, 4, 38}, 0));
  for (int k = 0; k <= 4; ++k)
    EXPECT_NEAR(lightness(pointjet::diverging(k / 8.0)),
                lightness(pointjet::diverging(1 - k / 8.0)), 0.2)
        << k;
  for (int i = 1; i <= 50; ++i) {
    EXPECT_GT(lightness(pointjet::diverging(i / 100.0)),
              lightness(pointjet::diverging((i - 1) / 100.0)));
    EXPECT_GT(lightness(pointjet::diverging(1 - i / 100.0)),
              lightness(pointjet::diverging(1 - (i - 1) / 100.0)));
  }
}

TEST(ColorBar, TicksAreNiceAndLabelsHaveTheDigitsTheyNeed) {
  using pointjet::detail::bar_ticks;
  using pointjet::detail::tick_label;
  EXPECT_EQ(bar_ticks(0, 1), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  EXPECT_EQ(bar_ticks(-3.83, 3.83), (std::vector<double>{-2, 0, 2}));
  EXPECT_EQ(bar_ticks(-1, 1).size(), 5u);  // -1, -0.5, 0, 0.5, 1
  EXPECT_EQ(bar_ticks(-1, 1)[2], 0.0);
  EXPECT_EQ(tick_label(0.2, 0.2), "0.2");
  EXPECT_EQ(tick_label(-0.5, 0.5), "-0.5");
  EXPECT_EQ(tick_label(0.15, 0.05), "0.15");
  EXPECT_EQ(tick_label(200, 100), "200");
  EXPECT_EQ(tick_label(3e-7, 1e-7), "3e-07");
  EXPECT_EQ(pointjet::detail::text_width("0.5", 1), 17);
  EXPECT_EQ(pointjet::detail::text_width("0.5", 2), 34);
}

// The bar lies below the plot: rows whose gradient runs from map(0) at its left end to
// map(1) at its right end, as many as the bar is high, with ink (the title, ticks and
// labels) above and below it.
TEST(ColorBar, RenderedPictureHasTheBarWithLabels) {
  for (pointjet::ColorMode mode : {pointjet::ColorMode::Quality, pointjet::ColorMode::K1}) {
    pointjet::RenderParams p;
    p.color = mode;
    p.width = 480;  // the smallest picture with the doubled font
    p.height = 360;
    const pointjet::Render r = pointjet::render_cloud(pjtest::sphere_cloud(4000), p);
    const bool signed_map = mode == pointjet::ColorMode::K1;
    const Rgb first = signed_map ? pointjet::diverging(0) : pointjet::viridis(0);
    const Rgb last = signed_map ? pointjet::diverging(1) : pointjet::viridis(1);
    const auto span = pointjet::detail::color_bar_span(p.width);
    const int scale = pointjet::detail::bar_font_scale(p.width, p.height);
    int bar_rows = 0, first_row = -1, last_row = -1;
    for (int y = r.plot_height; y < p.height; ++y)
      if (r.image.pixel(span.left, y) == first && r.image.pixel(span.right, y) == last &&
          near(r.image.pixel((span.left + span.right) / 2, y),
               signed_map ? pointjet::diverging(0.5) : pointjet::viridis(0.5), 3)) {
        ++bar_rows;
        if (first_row < 0) first_row = y;
        last_row = y;
      }
    EXPECT_EQ(bar_rows, 10 * scale);
    const auto ink = [&](int y0, int y1) {
      int n = 0;
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < p.width; ++x) n += r.image.pixel(x, y) == Rgb{0, 0, 0};
      return n;
    };
    EXPECT_GT(ink(r.plot_height, first_row), 50 * scale * scale);  // the title
    EXPECT_GT(ink(last_row + 1, p.height), 30 * scale * scale);    // ticks and labels
    EXPECT_NE(r.bar_title.find(signed_map ? "1/UNIT" : "QUALITY"), std::string::npos);
  }
  pointjet::RenderParams p;
  p.width = 200;
  p.height = 150;
  p.color_bar = false;
  EXPECT_EQ(pointjet::render_cloud(pjtest::sphere_cloud(4000), p).plot_height, p.height);
}

}  // namespace
