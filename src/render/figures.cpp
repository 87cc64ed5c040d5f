#include "render/figures.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pointjet::detail {
namespace {

[[noreturn]] void missing(ColorMode mode, const char* what, bool plural) {
  const std::string it = plural ? "them" : "it";
  throw InputError(std::string("render: --color ") + to_string(mode) + " needs " + what +
                   ", which this cloud does not have: `pointjet jets` estimates " + it +
                   " (and `pointjet denoise`, `smooth` and `enhance` write " + it + " too)");
}

// Nearest-rank percentile of the finite values; NaN when there are none.
double percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  const double rank = std::ceil(p / 100.0 * double(v.size()));
  const std::size_t i = std::size_t(std::clamp(rank, 1.0, double(v.size()))) - 1;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(i), v.end());
  return v[i];
}

}  // namespace

void check_figure_inputs(const Cloud& cloud, ColorMode mode, const Shape* reference) {
  const std::size_t n = cloud.size();
  if (mode == ColorMode::Quality && cloud.quality.size() != n)
    missing(mode, "per-point jet quality", false);
  if ((mode == ColorMode::MeanCurvature || mode == ColorMode::K1 || mode == ColorMode::K2) &&
      (cloud.k1.size() != n || cloud.k2.size() != n))
    missing(mode, "the principal curvatures k1, k2", true);
  if (mode == ColorMode::Error && !reference)
    throw InputError("render: --color error needs a reference surface (--reference MESH)");
}

Figure point_figure(const Cloud& cloud, ColorMode mode, const std::vector<char>& faces_viewer,
                    const Shape* reference, double sd, int threads) {
  check_figure_inputs(cloud, mode, reference);
  const std::size_t n = cloud.size();
  Figure f;
  switch (mode) {
    case ColorMode::Quality:
      f.values = cloud.quality;
      f.title = "JET QUALITY (0 TO 1)";
      return f;
    case ColorMode::MeanCurvature:
    case ColorMode::K1:
    case ColorMode::K2: {
      f.is_signed = true;
      f.values.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        // Turning a jet whose normal faces the viewer: k1' = -k2, k2' = -k1 (§5).
        const bool flip = faces_viewer[i] != 0;
        const double k1 = flip ? -cloud.k2[i] : cloud.k1[i];
        const double k2 = flip ? -cloud.k1[i] : cloud.k2[i];
        f.values[i] = mode == ColorMode::K1 ? k1 : mode == ColorMode::K2 ? k2 : 0.5 * (k1 + k2);
      }
      f.title = mode == ColorMode::K1   ? "K1 (1/UNIT)"
                : mode == ColorMode::K2 ? "K2 (1/UNIT)"
                                        : "MEAN CURVATURE (1/UNIT)";
      return f;
    }
    case ColorMode::Error: {
      f.values = point_distances(cloud.positions, *reference, threads);
      for (double& v : f.values) v /= sd;
      char title[96];
      std::snprintf(title, sizeof title, "ERROR (S_D, 1 S_D = %.3g UNIT)", sd);
      f.title = title;
      return f;
    }
    case ColorMode::Normal:
      return f;
  }
  return f;
}

Range figure_range(const Figure& figure, ColorMode mode, const RenderParams& params) {
  if (std::isfinite(params.range_min)) return {params.range_min, params.range_max};
  const double p = params.percentile;
  Range r;
  if (figure.is_signed) {
    std::vector<double> magnitude(figure.values.size());
    for (std::size_t i = 0; i < magnitude.size(); ++i) magnitude[i] = std::abs(figure.values[i]);
    const double m = percentile(magnitude, 100 - p);
    r = {-m, m};
  } else {
    r.lo = mode == ColorMode::Error ? 0.0 : percentile(figure.values, p);
    r.hi = percentile(figure.values, 100 - p);
  }
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi))
    throw InputError(std::string("render: no finite value to colour by ") + to_string(mode));
  if (!(r.hi > r.lo)) {
    const double v = r.hi, d = v != 0 ? std::abs(v) : 1.0;
    r = {v - d, v + d};
    if (mode == ColorMode::Error) r.lo = std::max(r.lo, 0.0);
  }
  return r;
}

}  // namespace pointjet::detail
