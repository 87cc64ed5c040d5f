#include "render/color_bar.hpp"

#include "render/font.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pointjet::detail {
namespace {

// The bar's layout in font pixels, top to bottom.
constexpr int kPadTop = 3, kTitle = kGlyphHeight, kGap = 3, kBar = 10, kTick = 3, kLabelGap = 2,
              kLabel = kGlyphHeight, kPadBottom = 3;

void fill(Image& image, int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) {
      std::uint8_t* p =
          &image.rgb[(std::size_t(y) * std::size_t(image.width) + std::size_t(x)) * 3];
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
}

double tick_step(double lo, double hi) {
  const double raw = (hi - lo) / 5;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * magnitude;
}

}  // namespace

int bar_font_scale(int width, int height) { return width >= 480 && height >= 360 ? 2 : 1; }

int color_bar_height(int width, int height) {
  return (kPadTop + kTitle + kGap + kBar + kTick + kLabelGap + kLabel + kPadBottom) *
         bar_font_scale(width, height);
}

BarSpan color_bar_span(int width) { return {int(0.1 * width), int(0.9 * width) - 1}; }

std::vector<double> bar_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(hi > lo)) return ticks;
  const double step = tick_step(lo, hi);
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1)
    ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * step);  // no "-0"
  return ticks;
}

std::string tick_label(double value, double step) {
  char s[32];
  const int decimals = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
  if (decimals <= 5 && std::abs(value) < 1e6)
    std::snprintf(s, sizeof s, "%.*f", decimals, value);
  else
    std::snprintf(s, sizeof s, "%.2g", value);
  return s;
}

void draw_color_bar(Image& image, int top, bool diverging, double lo, double hi,
                    const std::string& title, Rgb ink) {
  const int s = bar_font_scale(image.width, image.height);
  const BarSpan span = color_bar_span(image.width);
  const int title_y = top + kPadTop * s;
  const int bar_y = title_y + (kTitle + kGap) * s;
  const int tick_y = bar_y + kBar * s;
  const int label_y = tick_y + (kTick + kLabelGap) * s;

  draw_text(image, (image.width - text_width(title, s)) / 2, title_y, title, s, ink);
  const double columns = double(span.right - span.left);
  for (int x = span.left; x <= span.right; ++x) {
    const double t = (x - span.left) / columns;
    fill(image, x, bar_y, x + 1, bar_y + kBar * s, diverging ? pointjet::diverging(t) : viridis(t));
  }
  const std::vector<double> ticks = bar_ticks(lo, hi);
  if (ticks.empty()) return;
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : tick_step(lo, hi);
  int last_right = -(1 << 30);  // a label that would overlap the previous one is left out
  for (double v : ticks) {
    const int x = span.left + int(std::lround((v - lo) / (hi - lo) * columns));
    fill(image, x - (s - 1) / 2, tick_y, x - (s - 1) / 2 + s, tick_y + kTick * s, ink);
    const std::string label = tick_label(v, step);
    const int w = text_width(label, s);
    const int left = std::clamp(x - w / 2, 0, image.width - w);
    if (left < last_right + 2 * kGlyphAdvance * s) continue;
    draw_text(image, left, label_y, label, s, ink);
    last_right = left + w;
  }
}

}  // namespace pointjet::detail
