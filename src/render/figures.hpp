// Internal: the per-point figure a colour mode shows, its range and its bar title.
#pragma once
#include <pointjet/render.hpp>

#include <string>
#include <vector>

namespace pointjet::detail {

struct Figure {
  std::vector<double> values;  // one per point, in the bar's units
  bool is_signed = false;      // diverging map, range symmetric about 0
  std::string title;           // the bar's title, units included
};

// `faces_viewer[i]`: point i's normal, as stored, points toward the eye (then its jet
// is flipped for the signed curvatures, method.md §5). `sd` divides the error.
// Throws InputError when the cloud lacks what the mode needs.
Figure point_figure(const Cloud& cloud, ColorMode mode, const std::vector<char>& faces_viewer,
                    const Shape* reference, double sd, int threads);

// Throws InputError when the cloud lacks what `mode` needs (before any work is done).
void check_figure_inputs(const Cloud& cloud, ColorMode mode, const Shape* reference);

struct Range {
  double lo = 0, hi = 1;
};
// The given range, or the robust one (RenderParams, "Colour range").
Range figure_range(const Figure& figure, ColorMode mode, const RenderParams& params);

}  // namespace pointjet::detail
