// The names of the colour modes and views, as the CLI spells them.
#include <pointjet/errors.hpp>
#include <pointjet/render.hpp>

#include <string>

namespace pointjet {
namespace {

constexpr ColorMode kModes[] = {ColorMode::Quality, ColorMode::MeanCurvature, ColorMode::K1,
                                ColorMode::K2,      ColorMode::Error,         ColorMode::Normal};
constexpr View kViews[] = {View::Front, View::Back,   View::Left, View::Right,
                           View::Top,   View::Bottom, View::Iso};

template <class T, std::size_t N>
T from_string(std::string_view s, const T (&all)[N], const char* what) {
  std::string known;
  for (T v : all) {
    if (s == to_string(v)) return v;
    known += (known.empty() ? "" : ", ") + std::string(to_string(v));
  }
  throw InputError("unknown " + std::string(what) + " '" + std::string(s) + "' (known: " + known +
                   ")");
}

}  // namespace

const char* to_string(ColorMode mode) {
  switch (mode) {
    case ColorMode::Quality:
      return "quality";
    case ColorMode::MeanCurvature:
      return "mean-curvature";
    case ColorMode::K1:
      return "k1";
    case ColorMode::K2:
      return "k2";
    case ColorMode::Error:
      return "error";
    case ColorMode::Normal:
      return "normal";
  }
  return "?";
}

const char* to_string(View view) {
  switch (view) {
    case View::Front:
      return "front";
    case View::Back:
      return "back";
    case View::Left:
      return "left";
    case View::Right:
      return "right";
    case View::Top:
      return "top";
    case View::Bottom:
      return "bottom";
    case View::Iso:
      return "iso";
  }
  return "?";
}

ColorMode color_mode_from_string(std::string_view s) { return from_string(s, kModes, "colour"); }
View view_from_string(std::string_view s) { return from_string(s, kViews, "view"); }

}  // namespace pointjet
