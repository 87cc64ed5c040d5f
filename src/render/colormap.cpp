// The two colour maps, as 9 stops each, interpolated linearly in sRGB. Nine stops keep
// the interpolation within a few levels of the full maps while the tables stay readable.
#include <pointjet/render.hpp>

#include <algorithm>
#include <cmath>

namespace pointjet {
namespace {

using Stops = std::array<Rgb, 9>;

// viridis (van der Walt and Smith, matplotlib's default) at t = 0, 1/8, ..., 1.
constexpr Stops kViridis = {{{68, 1, 84},
                             {71, 44, 122},
                             {59, 81, 139},
                             {44, 113, 142},
                             {33, 144, 141},
                             {39, 173, 129},
                             {92, 200, 99},
                             {170, 220, 50},
                             {253, 231, 37}}};

// Moreland's "cool to warm" diverging map (2009): blue, a neutral grey at 0.5, red.
// The grey centre keeps zero visible on a white background.
constexpr Stops kDiverging = {{{59, 76, 192},
                               {98, 130, 234},
                               {141, 176, 254},
                               {184, 208, 249},
                               {221, 221, 221},
                               {245, 196, 173},
                               {244, 154, 123},
                               {222, 96, 77},
                               {180, 4, 38}}};

Rgb interpolate(const Stops& stops, double t) {
  if (!(t > 0)) return stops.front();  // NaN included
  if (t >= 1) return stops.back();
  const double at = t * double(stops.size() - 1);
  const std::size_t i = std::size_t(at);
  const double f = at - double(i);
  Rgb out{};
  for (int c = 0; c < 3; ++c)
    out[c] = std::uint8_t(std::lround((1 - f) * stops[i][c] + f * stops[i + 1][c]));
  return out;
}

}  // namespace

Rgb viridis(double t) { return interpolate(kViridis, t); }
Rgb diverging(double t) { return interpolate(kDiverging, t); }

}  // namespace pointjet
