// `sample`: test data with a known truth. N points uniform by area from a mesh or a
// built-in shape, optional Gaussian noise of alpha x s_d (s_d of the clean sample, SPEC 9),
// or the vertex protocol: a mesh's own vertices with noise of alpha x mean edge length.
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"
#include "surface_source.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/params.hpp>
#include <pointjet/shapes.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>

namespace pointjet::cli {

namespace {
struct SampleOptions {
  std::string source, output;
  std::size_t points = 100000;
  double noise = 0.0;
  std::uint64_t seed = 1;
  bool vertices = false;
  bool normals = false;
  OutputOptions write;
};

// SPEC 0's s_d of the clean sample, with the library's default neighbourhood.
double clean_sampling_distance(const Points& points, const ProgressCallback& progress) {
  const int k = NeighborParams{}.k;
  if (points.size() < std::size_t(k))
    throw InputError("sample: need at least " + std::to_string(k) +
                     " points to measure s_d for the noise");
  return sampling_distance(build_neighbors(points, k, 0, progress));
}

int run_sample(const SampleOptions& o, const GlobalOptions& global) {
  file_format_from_path(o.output);  // an unknown output extension fails before the work
  ProgressLine progress(global.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  progress.step("reading " + o.source);
  SurfaceSource surface = open_surface(o.source);
  if (o.vertices && !surface.mesh)
    throw UsageError("--vertices needs a mesh file, not a built-in shape");
  if (surface.mesh) refuse_overwrite(o.source, o.output);

  Cloud cloud;
  Points normals;
  const char* unit = "s_d";
  double scale = 0;  // the unit of --noise, in world units
  if (surface.shape) {
    progress.step("sampling " + surface.label);
    SurfaceSample s = surface.shape->sample(o.points, o.seed);
    cloud.positions = std::move(s.points);
    normals = std::move(s.normals);
  } else {
    throw InputError(o.source + ": sampling meshes needs the evaluation library (not yet built)");
  }
  if (o.noise > 0) {
    scale = clean_sampling_distance(cloud.positions, progress.callback());
    add_gaussian_noise(cloud.positions, o.noise * scale, o.seed ^ 0x9E3779B97F4A7C15ull);
  }
  if (o.normals) cloud.normals = std::move(normals);
  throw_if_interrupted();

  progress.step("writing " + o.output);
  save_cloud(cloud, o.output, o.write, surface.mesh ? std::vector<std::string>{o.source}
                                                    : std::vector<std::string>{});
  progress.finish();
  std::printf("sample: %zu points from %s -> %s\n", cloud.size(), surface.label.c_str(),
              o.output.c_str());
  if (o.noise > 0)
    std::printf("  noise          sigma = %.6g = %g x %s (%s = %.6g, of the clean sample)\n",
                o.noise * scale, o.noise, unit, unit, scale);
  else
    std::printf("  noise          none\n");
  std::printf("  seed           %llu\n", static_cast<unsigned long long>(o.seed));
  std::printf("  time           %.3g s\n", seconds_since(t0));
  return kExitOk;
}
}  // namespace

void register_sample_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto o = std::make_shared<SampleOptions>();
  CLI::App* sub = app.add_subcommand(
      "sample",
      "Sample N points uniformly by area from a mesh or a built-in shape, with optional "
      "Gaussian noise (SPEC 9); or take a mesh's vertices (--vertices)");
  sub->add_option("source", o->source, surface_source_help())->required();
  sub->add_option("-o,--output", o->output, "Output point cloud")->required();
  sub->add_option("-n,--points", o->points, "Number of points (ignored with --vertices)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--noise", o->noise,
                  "Gaussian noise sigma = alpha x s_d of the clean sample "
                  "(with --vertices: x mean edge length; SPEC 9 uses 0.2)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", o->seed, "Random seed: the same seed gives the same points");
  sub->add_flag("--vertices", o->vertices,
                "Vertex protocol (SPEC 9, the paper's Figure 1): the mesh's own vertices");
  sub->add_flag("--normals", o->normals,
                "Also write the exact surface normal of each sample (before noise)");
  add_output_options(sub, o->write);
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_sample(*o, global); });
}

}  // namespace pointjet::cli
