// `render`: a picture of a cloud (PNG), coloured by quality, curvature, error against a
// reference or normal. The splatting is render.hpp's; this file parses and reports.
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"
#include "surface_source.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/render.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <vector>

namespace pointjet::cli {

namespace {
struct RenderOptions {
  std::string input, output, reference;
  // Shown as --help's defaults: set from a default RenderParams in register_render_command.
  std::string color, view, up, size;
  std::string eye, at, range;
  bool perspective = false, no_bar = false;
  RenderParams params;
  CLI::Option* view_option = nullptr;  // to tell a given --view or --up from the default
  CLI::Option* up_option = nullptr;
};

// "a<sep>b<sep>c" -> numbers, exactly `count` of them, each finite.
std::vector<double> parse_numbers(const std::string& option, const std::string& text, char sep,
                                  std::size_t count) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(sep, start);
    const std::string item = text.substr(start, end == std::string::npos ? end : end - start);
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(v))
      throw UsageError(option + " '" + text + "': '" + item + "' is not a finite number");
    out.push_back(v);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (out.size() != count)
    throw UsageError(option + " '" + text + "': expected " + std::to_string(count) +
                     " numbers separated by '" + std::string(1, sep) + "'");
  return out;
}

Vec3 parse_vec3(const std::string& option, const std::string& text) {
  const std::vector<double> v = parse_numbers(option, text, ',', 3);
  return Vec3(v[0], v[1], v[2]);
}

// Everything the command line decides, checked before any file is read.
void resolve(RenderOptions& o) {
  RenderParams& p = o.params;
  try {
    p.color = color_mode_from_string(o.color);
    p.view = view_from_string(o.view);
  } catch (const InputError& e) {
    throw UsageError(std::string("--color/--view: ") + e.what());
  }
  if (p.color == ColorMode::Error && o.reference.empty())
    throw UsageError("--color error needs --reference: a mesh file or a built-in shape");
  if (p.color != ColorMode::Error && !o.reference.empty())
    throw UsageError("--reference is used only with --color error");
  if (o.eye.empty() != o.at.empty()) throw UsageError("--eye and --at go together");
  if (!o.eye.empty() && o.view_option->count() > 0)
    throw UsageError("--view and --eye/--at are alternatives: give one of them");
  if (o.eye.empty() && o.up_option->count() > 0)
    throw UsageError("--up goes with --eye/--at (each --view has its own up)");
  if (!o.eye.empty()) {
    p.eye = parse_vec3("--eye", o.eye);
    p.at = parse_vec3("--at", o.at);
  }
  p.up = parse_vec3("--up", o.up);
  std::string size = o.size;
  std::replace(size.begin(), size.end(), 'X', 'x');
  const std::vector<double> wh = parse_numbers("--size", size, 'x', 2);
  if (wh[0] != double(int(wh[0])) || wh[1] != double(int(wh[1])) || wh[0] < 16 || wh[1] < 16 ||
      wh[0] > 8192 || wh[1] > 8192)
    throw UsageError("--size '" + o.size + "': width and height must be whole numbers 16..8192");
  p.width = int(wh[0]);
  p.height = int(wh[1]);
  if (!o.range.empty()) {
    const std::vector<double> r = parse_numbers("--range", o.range, ',', 2);
    if (!(r[1] > r[0])) throw UsageError("--range '" + o.range + "': needs min < max");
    p.range_min = r[0];
    p.range_max = r[1];
  }
  p.projection = o.perspective ? Projection::Perspective : Projection::Orthographic;
  p.color_bar = !o.no_bar;

  std::string ext = std::filesystem::path(o.output).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png") throw UsageError("-o '" + o.output + "': the picture is written as .png");
  refuse_overwrite(o.input, o.output);
  const std::filesystem::path folder = std::filesystem::path(o.output).parent_path();
  std::error_code ec;
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
    throw InputError(o.output + ": no such folder '" + folder.string() + "'");
}

int run_render(RenderOptions& o, const GlobalOptions& global) {
  resolve(o);
  const auto start = std::chrono::steady_clock::now();
  ProgressLine progress(global.quiet);
  progress.step("reading " + o.input);
  const Cloud cloud = load_cloud(o.input);
  std::optional<SurfaceSource> surface;
  if (!o.reference.empty()) {
    progress.step("reading " + o.reference);
    surface = open_surface(o.reference);
  }
  throw_if_interrupted();
  progress.step("rendering");
  const Render r = render_cloud(cloud, o.params, surface ? surface->shape.get() : nullptr);
  throw_if_interrupted();
  progress.step("writing " + o.output);
  write_png(r.image, o.output, {o.input});
  progress.finish();

  const RenderParams& p = o.params;
  std::printf("render: %s (%zu points) -> %s (%dx%d)\n", o.input.c_str(), cloud.size(),
              o.output.c_str(), p.width, p.height);
  if (p.color == ColorMode::Normal)
    std::printf("  colour         normal (RGB = (n + 1) / 2, n toward the viewer)\n");
  else
    std::printf("  colour         %s, %s %.6g .. %.6g%s\n", to_string(p.color),
                p.range_min == p.range_min ? "given" : "robust", r.range_min, r.range_max,
                r.bar_title.empty() ? "" : (" [" + r.bar_title + "]").c_str());
  if (surface) std::printf("  reference      %s\n", surface->label.c_str());
  if (p.radius > 0)
    std::printf("  discs          radius %.6g (given)\n", r.disc_radius);
  else
    std::printf("  discs          radius %.6g = %.3g x s_d (s_d = %.6g, tangent plane)\n",
                r.disc_radius, p.radius_scale, r.spacing);
  std::printf(
      "  view           %s, %s, %.6g pixels per unit\n", p.eye ? "--eye/--at" : to_string(p.view),
      p.projection == Projection::Perspective ? "perspective" : "orthographic", r.pixels_per_unit);
  std::printf("  coverage       %zu of %d plot pixels show a point\n", r.covered_pixels,
              p.width * r.plot_height);
  std::printf("  time           %.3g s\n", seconds_since(start));
  return kExitOk;
}
}  // namespace

void register_render_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto o = std::make_shared<RenderOptions>();
  RenderParams& p = o->params;
  o->color = to_string(p.color);
  o->view = to_string(p.view);
  o->up = format("%g,%g,%g", p.up.x(), p.up.y(), p.up.z());
  o->size = format("%dx%d", p.width, p.height);
  CLI::App* sub = app.add_subcommand(
      "render",
      "Draw a cloud to a PNG picture (software splatting, no display or GPU): coloured by "
      "quality, curvature, error against a reference or normal, with a colour bar");
  sub->add_option("input", o->input, "Point cloud (.ply, .xyz, .off, .pcd)")->required();
  sub->add_option("-o,--output", o->output, "Output picture (.png)")->required();
  sub->add_option("--color", o->color,
                  "quality | mean-curvature | k1 | k2 (from `pointjet jets`), error (distance to "
                  "--reference, in s_d), normal (RGB from the normal)");
  sub->add_option("--reference", o->reference,
                  std::string("For --color error: ") + surface_source_help());
  o->view_option =
      sub->add_option("--view", o->view,
                      "front (+z), back (-z), left (-x), right (+x), top (+y), bottom (-y), iso "
                      "(1,1,1): the side the eye looks from, at the cloud's centre");
  sub->add_option("--eye", o->eye, "Eye position x,y,z (with --at; replaces --view)");
  sub->add_option("--at", o->at, "Point looked at x,y,z (with --eye)");
  o->up_option =
      sub->add_option("--up", o->up, "Up direction x,y,z of the picture, with --eye/--at");
  sub->add_option("--size", o->size, "Picture size WxH in pixels, colour bar included");
  sub->add_flag("--perspective", o->perspective,
                "Perspective projection (default: orthographic, framed to the cloud, one pixel "
                "the same length everywhere)");
  sub->add_option("--fov", p.fov_deg, "Perspective field of view across the smaller side, degrees")
      ->check(CLI::Range(1.0, 169.0));
  sub->add_option("--range", o->range,
                  "Colour range min,max in the bar's units (default: robust, from the "
                  "--percentile percentiles; symmetric for curvatures; the error from 0)");
  sub->add_option("--percentile", p.percentile, "Percentile that sets the robust range")
      ->check(CLI::Range(0.0, 49.0));
  sub->add_option("--radius-scale", p.radius_scale, "Disc radius in units of the cloud's s_d")
      ->check(positive());
  sub->add_option("--radius", p.radius, "Disc radius in world units (0 = from --radius-scale)")
      ->check(non_negative());
  sub->add_option("--sd", p.error_sd,
                  "The s_d the error is divided by (0 = the cloud's own, tangent plane)")
      ->check(non_negative());
  sub->add_option("-k,--neighbors", p.neighbors, "Neighbours for s_d and for missing normals")
      ->check(CLI::Range(3, 100));
  sub->add_flag("--no-bar", o->no_bar, "Leave out the colour bar");
  sub->add_option("--threads", p.threads, "Threads (0 = all cores)")->check(non_negative());
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_render(*o, global); });
}

}  // namespace pointjet::cli
