// Internal: the horizontal colour bar below the cloud, with labelled ticks and a title.
#pragma once
#include <pointjet/render.hpp>

#include <string>
#include <vector>

namespace pointjet::detail {

// The font scale for a picture of this size (2 from 480 x 360, else 1).
int bar_font_scale(int width, int height);
// Rows the bar takes at the bottom of the picture.
int color_bar_height(int width, int height);

// The left and right pixel columns of the bar's gradient (t = 0 at the first, 1 at the last).
struct BarSpan {
  int left = 0, right = 0;
};
BarSpan color_bar_span(int width);

// "Nice" tick values (1, 2 or 5 x 10^k apart) within [lo, hi], and their labels.
std::vector<double> bar_ticks(double lo, double hi);
std::string tick_label(double value, double step);

// Draws the bar into rows [top, image.height). `diverging` picks the map.
void draw_color_bar(Image& image, int top, bool diverging, double lo, double hi,
                    const std::string& title, Rgb ink);

}  // namespace pointjet::detail
