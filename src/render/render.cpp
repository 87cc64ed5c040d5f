// render_cloud: validation, the disc size and normals, then the camera, the figure, the
// discs, the shading and the bar.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/render.hpp>

#include "core/local_pca.hpp"
#include "core/parallel.hpp"
#include "render/camera.hpp"
#include "render/color_bar.hpp"
#include "render/figures.hpp"
#include "render/splat.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pointjet {
namespace {

// Headlight shading: ambient + diffuse |n . l|, l toward the eye.
constexpr double kAmbient = 0.25, kDiffuse = 0.75;

void validate(const Cloud& cloud, const RenderParams& p) {
  const auto fail = [](const std::string& what) { throw InputError("render: " + what); };
  if (cloud.empty()) fail("the cloud has no points");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.positions[i].allFinite())
      fail("point " + std::to_string(i) + " has a non-finite coordinate");
  if (cloud.has_normals() && cloud.normals.size() != cloud.size())
    fail("the cloud has " + std::to_string(cloud.normals.size()) + " normals for " +
         std::to_string(cloud.size()) + " points");
  if (p.width < 16 || p.height < 16 || p.width > 8192 || p.height > 8192)
    fail("the picture size must be 16..8192 pixels each way, got " + std::to_string(p.width) + "x" +
         std::to_string(p.height));
  if (p.color_bar && p.color != ColorMode::Normal &&
      p.height - detail::color_bar_height(p.width, p.height) < 16)
    fail("the picture is too low for the colour bar (" + std::to_string(p.height) + " rows)");
  if (p.eye.has_value() != p.at.has_value()) fail("give both an eye and a point to look at");
  if ((p.eye && !p.eye->allFinite()) || (p.at && !p.at->allFinite()) || !p.up.allFinite() ||
      !(p.up.norm() > 0))
    fail("the eye, the point looked at and up must be finite, up not zero");
  if (!(p.fov_deg > 0 && p.fov_deg < 170)) fail("the field of view must be in (0, 170) degrees");
  if (!(p.radius_scale > 0 && std::isfinite(p.radius_scale)))
    fail("the disc radius scale must be positive");
  if (!(p.radius >= 0 && std::isfinite(p.radius))) fail("the disc radius must be 0 or more");
  if (p.neighbors < 3 || p.neighbors > 100) fail("neighbors must be 3..100");
  if (!(p.percentile >= 0 && p.percentile < 50)) fail("the percentile must be in [0, 50)");
  const bool lo = std::isfinite(p.range_min), hi = std::isfinite(p.range_max);
  if (lo != hi || (std::isinf(p.range_min) || std::isinf(p.range_max)))
    fail("give both ends of the colour range, finite");
  if (lo && !(p.range_max > p.range_min)) fail("the colour range must have min < max");
  if (!(p.error_sd >= 0 && std::isfinite(p.error_sd))) fail("the error's s_d must be 0 or more");
}

// PCA normals of the k-neighbourhoods (unit weights): the plane the discs lie in.
Points estimate_normals(const Points& points, const NeighborTable& table, int threads) {
  Points normals(points.size());
  detail::parallel_for(points.size(), threads, [&](std::size_t begin, std::size_t end) {
    std::vector<Vec3> u(std::size_t(table.k));
    std::vector<double> w(std::size_t(table.k), 1.0);
    for (std::size_t i = begin; i < end; ++i) {
      const Index* row = table.row(i);
      for (int m = 0; m < table.k; ++m) u[std::size_t(m)] = points[std::size_t(row[m])] - points[i];
      normals[i] = detail::weighted_pca(u.data(), w.data(), table.k, false).frame.col(2);
    }
  });
  return normals;
}

Rgb scale(const Rgb& c, double f) {
  return {std::uint8_t(std::lround(c[0] * f)), std::uint8_t(std::lround(c[1] * f)),
          std::uint8_t(std::lround(c[2] * f))};
}

}  // namespace

Render render_cloud(const Cloud& cloud, const RenderParams& params, const Shape* reference) {
  validate(cloud, params);
  detail::check_figure_inputs(cloud, params.color, reference);
  const Points& points = cloud.positions;
  const std::size_t n = points.size();
  Render out;

  // The §2 tangent spacing sizes the discs (and the error's unit); the same table gives
  // normals to a cloud without them.
  const bool need_spacing =
      params.radius == 0 || (params.color == ColorMode::Error && params.error_sd == 0);
  NeighborTable table;
  if (need_spacing || !cloud.has_normals()) {
    if (n < 3) throw InputError("render: a cloud of fewer than 3 points has no spacing or normals");
    table = build_neighbors(points, std::min<int>(params.neighbors, int(n)), params.threads);
    out.spacing = tangent_sampling_distance(points, table, params.threads);
    if (!(out.spacing > 0)) out.spacing = table.spacing;
    if (!(out.spacing > 0))
      throw InputError("render: every point lies at one position: no spacing to size the discs");
  }
  out.disc_radius = params.radius > 0 ? params.radius : params.radius_scale * out.spacing;

  Points normals =
      cloud.has_normals() ? cloud.normals : estimate_normals(points, table, params.threads);
  const bool bar = params.color_bar && params.color != ColorMode::Normal;
  const int width = params.width, height = params.height;
  out.plot_height = bar ? height - detail::color_bar_height(width, height) : height;
  const detail::Camera camera(points, params, out.disc_radius, width, out.plot_height);
  out.pixels_per_unit = camera.pixels_per_unit();

  // Each normal unit and turned toward the eye; remember which ones were stored so.
  std::vector<char> faces_viewer(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = camera.toward_eye(points[i]);
    Vec3& m = normals[i];
    const double length = m.norm();
    m = length > 0 && std::isfinite(length) ? Vec3(m / length) : v;
    faces_viewer[i] = m.dot(v) > 0;
    if (!faces_viewer[i]) m = -m;
  }

  // Each point's colour, shaded.
  std::vector<Rgb> colours(n);
  if (params.color == ColorMode::Normal) {
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c)
        colours[i][c] = std::uint8_t(std::lround(127.5 * (normals[i][c] + 1)));
  } else {
    const double sd = params.error_sd > 0 ? params.error_sd : out.spacing;
    const detail::Figure figure =
        detail::point_figure(cloud, params.color, faces_viewer, reference, sd, params.threads);
    const detail::Range range = detail::figure_range(figure, params.color, params);
    out.range_min = range.lo;
    out.range_max = range.hi;
    out.bar_title = bar ? figure.title : std::string();
    for (std::size_t i = 0; i < n; ++i) {
      const double t = (figure.values[i] - range.lo) / (range.hi - range.lo);
      const Rgb base = figure.is_signed ? diverging(t) : viridis(t);
      const double lambert = std::abs(normals[i].dot(camera.toward_eye(points[i])));
      colours[i] = scale(base, kAmbient + kDiffuse * lambert);
    }
  }

  const std::vector<Index> front =
      detail::splat_discs(camera, points, normals, out.disc_radius, width, out.plot_height);
  Image& image = out.image;
  image.width = width;
  image.height = height;
  image.rgb.resize(std::size_t(width) * std::size_t(height) * 3);
  for (std::size_t p = 0; p < image.rgb.size() / 3; ++p)
    for (int c = 0; c < 3; ++c) image.rgb[p * 3 + std::size_t(c)] = params.background[c];
  for (std::size_t p = 0; p < front.size(); ++p) {
    if (front[p] < 0) continue;
    ++out.covered_pixels;
    const Rgb& c = colours[std::size_t(front[p])];
    for (int k = 0; k < 3; ++k) image.rgb[p * 3 + std::size_t(k)] = c[k];
  }
  if (bar) {
    const auto& b = params.background;
    const bool dark = 0.299 * b[0] + 0.587 * b[1] + 0.114 * b[2] < 128;
    const Rgb ink = dark ? Rgb{255, 255, 255} : Rgb{0, 0, 0};
    detail::draw_color_bar(image, out.plot_height,
                           params.color == ColorMode::MeanCurvature ||
                               params.color == ColorMode::K1 || params.color == ColorMode::K2,
                           out.range_min, out.range_max, out.bar_title, ink);
  }
  return out;
}

}  // namespace pointjet
