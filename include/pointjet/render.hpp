// Pictures of a cloud without a display or a GPU: points splatted in software as
// depth-buffered discs, Lambert-shaded, coloured by a per-point figure, with a colour bar;
// written as PNG (libpng). Implemented in src/render/. Deterministic: the same cloud and
// parameters give the same pixels on any machine and thread count.
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/shapes.hpp>
#include <pointjet/types.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pointjet {

// What the colour shows.
enum class ColorMode {
  Quality,        // jet quality q (cloud.quality), viridis
  MeanCurvature,  // (k1 + k2) / 2, diverging, symmetric about 0
  K1,             // cloud.k1, diverging
  K2,             // cloud.k2, diverging
  Error,          // distance to a reference surface, in s_d, viridis from 0
  Normal          // RGB = (n + 1) / 2 of the normal turned toward the viewer; no colour bar
};
// "quality", "mean-curvature", "k1", "k2", "error", "normal"; InputError (listing them) else.
ColorMode color_mode_from_string(std::string_view s);
const char* to_string(ColorMode mode);

enum class Projection { Orthographic, Perspective };

// The fixed viewpoints, for clouds whose up is +y (the Stanford scans): the eye looks at
// the centre of the cloud's framed box (below) from +z (front), -z (back), -x (left), +x (right),
// +y (top, up = -z), -y (bottom, up = +z), or along (1, 1, 1) (iso, up = +y).
enum class View { Front, Back, Left, Right, Top, Bottom, Iso };
// "front", "back", "left", "right", "top", "bottom", "iso"; InputError (listing them) else.
View view_from_string(std::string_view s);
const char* to_string(View view);

using Rgb = std::array<std::uint8_t, 3>;

// The colour maps, t in [0, 1] (clamped), interpolated linearly in sRGB between 9 stops:
// viridis (perceptually uniform, for unsigned figures) and a blue-grey-red diverging map
// (Moreland's "cool to warm", for signed ones; 0.5 is the neutral grey).
Rgb viridis(double t);
Rgb diverging(double t);

struct RenderParams {
  int width = 640, height = 480;  // pixels, the colour bar included; each 16..8192
  ColorMode color = ColorMode::Quality;
  View view = View::Front;
  // An eye and the point it looks at replace `view` when both are set; `up` is the
  // picture's up direction (any vector not parallel to at - eye).
  std::optional<Vec3> eye, at;
  Vec3 up = Vec3(0, 1, 0);
  // Orthographic (default): the picture is framed to the cloud across the viewing
  // direction, so only the direction from eye to at matters, and one pixel is the same
  // length everywhere (areas and silhouettes can be measured). Perspective: a pinhole at
  // `eye` (or, for a fixed view, far enough that the cloud's bounding sphere fits).
  // Framing spans each coordinate's 0.1% to 99.9% percentiles widened by 5% (never past
  // its extremes): a scan's few far outliers fall off the picture, the object fills it.
  Projection projection = Projection::Orthographic;
  double fov_deg = 40;  // perspective: field of view across the smaller side, (0, 170)

  // Disc radius = radius_scale x s_d, with s_d the §2 tangent-plane sampling distance of
  // the cloud (its k = `neighbors` nearest points). On a uniformly sampled sphere
  // (480 x 360) 0.8 leaves 2.3% of the pixels inside its outline uncovered and 1.5 two in
  // 10^5, while the silhouette grows by 0.4 px at a radius of 160 px (tests/render,
  // "SphereHasNoHoles", "OrthographicSilhouetteIsPiRSquared").
  // `radius` > 0 gives it in world units instead.
  double radius_scale = 1.5;
  double radius = 0;
  int neighbors = 16;  // for s_d, and the PCA normals of a cloud that has none (3..100)

  // Colour range. NaN = robust: the `percentile` and 100 - `percentile` percentiles of
  // the figure (for signed figures symmetric, +-the upper percentile of |figure|; for the
  // error from 0). A constant figure v gets [v - |v|, v + |v|] ([-1, 1] for 0).
  double range_min = NAN, range_max = NAN;
  double percentile = 2;  // [0, 50)
  // The s_d that the error is divided by; 0 = the cloud's own, as for the discs.
  double error_sd = 0;

  bool color_bar = true;  // a horizontal bar below the cloud, ticks labelled, with units
  Rgb background = {255, 255, 255};
  int threads = 0;  // k-NN and the distances to the reference; 0 = all cores
};

// 8-bit RGB, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3
  Rgb pixel(int x, int y) const {
    const std::size_t at = (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3;
    return {rgb[at], rgb[at + 1], rgb[at + 2]};
  }
};

struct Render {
  Image image;
  // The cloud occupies rows [0, plot_height) (the bar, if any, lies below).
  int plot_height = 0;
  double spacing = 0;      // s_d of the cloud (world units)
  double disc_radius = 0;  // world units
  // Orthographic: pixels per world unit. Perspective: the same at the distance of `at`.
  double pixels_per_unit = 0;
  double range_min = 0, range_max = 0;  // what the colours span (in the bar's units)
  std::string bar_title;                // e.g. "ERROR (S_D, 1 S_D = 0.0123 UNIT)"; empty: no bar
  std::size_t covered_pixels = 0;       // pixels of the plot that show a point
};

// Throws InputError for an empty cloud, a non-finite coordinate, bad parameters, a
// colour mode whose property the cloud lacks (quality and curvatures come from the jets:
// `pointjet jets`), or Error without a reference. Normals: the cloud's, else a PCA
// estimate; either way unoriented (each disc faces the viewer for the shading).
// Signed curvatures are shown with each jet turned so that its normal points away from
// the viewer (method.md §5's flip), so a surface bulging toward the viewer is positive.
Render render_cloud(const Cloud& cloud, const RenderParams& params,
                    const Shape* reference = nullptr);

// PNG (8-bit RGB, libpng), written atomically (io.hpp's write_file_atomically);
// `protected_paths` are never overwritten. Throws InputError on failure.
void write_png(const Image& image, const std::string& path,
               const std::vector<std::string>& protected_paths = {});

}  // namespace pointjet
