// `sample`: test data with a known truth. N points uniform by area from a mesh or a
// built-in shape, optional Gaussian noise of alpha x s_d (s_d of the clean sample, docs/peers.md
// "Protocol"), or the vertex protocol: a mesh's own vertices with noise of alpha x mean edge
// length.
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"
#include "surface_source.hpp"

#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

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

int run_sample(const SampleOptions& o, const GlobalOptions& global) {
  check_output_path(o.output);
  ProgressLine progress(global.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  progress.step("reading " + o.source);
  const SurfaceSource surface = open_surface(o.source);
  if (o.vertices && !surface.mesh)
    throw UsageError("--vertices needs a mesh file, not a built-in shape");
  std::vector<std::string> inputs;
  if (surface.mesh) {
    refuse_overwrite(o.source, o.output);
    inputs.push_back(o.source);
  }

  progress.step(o.vertices ? "noise on the vertices" : "sampling " + surface.label);
  NoisyCase c = o.vertices ? make_vertex_case(*surface.mesh, o.noise, o.seed)
                           : make_sampled_case(*surface.shape, o.points, o.noise, o.seed);
  Cloud cloud;
  cloud.positions = std::move(c.noisy);
  if (o.normals) cloud.normals = std::move(c.clean_normals);
  throw_if_interrupted();

  progress.step("writing " + o.output);
  save_cloud(cloud, o.output, o.write, inputs);
  progress.finish();
  std::printf("sample: %zu points from %s%s -> %s\n", cloud.size(), surface.label.c_str(),
              o.vertices ? " (its vertices)" : "", o.output.c_str());
  if (o.noise == 0) {
    std::printf("  noise          none\n");
  } else if (o.vertices) {
    const double edge = mean_edge_length(*surface.mesh);
    std::printf("  noise          sigma = %.6g = %g x mean edge length (%.6g)\n", c.sigma, o.noise,
                edge);
  } else {
    std::printf("  noise          sigma = %.6g = %g x s_d (s_d = %.6g, 3D, of the clean sample)\n",
                c.sigma, o.noise, c.sd);
  }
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
      "Gaussian noise (docs/peers.md, \"Protocol\"); or take a mesh's vertices (--vertices)");
  sub->add_option("source", o->source, surface_source_help())->required();
  sub->add_option("-o,--output", o->output, "Output point cloud")->required();
  // At most 2^31 - 1: what the neighbour table indexes (and the sample's memory fits).
  sub->add_option("-n,--points", o->points, "Number of points (ignored with --vertices)")
      ->check(CLI::Range(std::size_t(1), std::size_t(2147483647)));
  sub->add_option("--noise", o->noise,
                  "Gaussian noise sigma = alpha x s_d of the clean sample "
                  "(with --vertices: x mean edge length; the protocol uses 0.2)")
      ->check(non_negative());
  sub->add_option("--seed", o->seed, "Random seed: the same seed gives the same points")
      ->check(non_negative());
  sub->add_flag("--vertices", o->vertices,
                "Vertex protocol (docs/peers.md, the paper's Figure 1): the mesh's own vertices");
  sub->add_flag("--normals", o->normals,
                "Also write the exact surface normal of each sample (before noise)");
  add_output_options(sub, o->write);
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_sample(*o, global); });
}

}  // namespace pointjet::cli
