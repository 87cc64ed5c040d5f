// `denoise`, `smooth`, `enhance` and `jets`: one command shape over the presets of
// pipeline.hpp. Every option is bound to a field of a default-constructed parameter
// struct of its preset (DenoiseParams, SmoothParams, ...) / BackendOptions, so --help
// shows the library's own defaults and no number is repeated.
#include "cleanup_options.hpp"
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/tiles.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace pointjet::cli {

namespace {

template <class Params>
using Preset = Report (*)(Cloud&, const Params&, const BackendOptions&);

// Everything one filter command reads from its command line.
template <class Params>
struct FilterOptions {
  std::string input, output;
  std::string profile;
  std::string backend;
  Params params;
  BackendOptions backend_options = backend_from_environment();
  OutputOptions write;
  OutlierOptions outliers;
  OrientOptions orient;
  std::string tiles;   // "", "auto" or an edge length (tiles.hpp)
  std::string memory;  // bytes, with an optional K/M/G suffix
};

// A true/false option (not a flag: its default can be true); --help shows true/false.
CLI::Option* add_bool(CLI::App* sub, const std::string& name, bool& value,
                      const std::string& description) {
  return sub->add_option(name, value, description)->default_str(value ? "true" : "false");
}

template <class Params>
void add_common_options(CLI::App* sub, FilterOptions<Params>& o) {
  sub->add_option("input", o.input, "Input point cloud (.ply, .xyz, .off, .pcd, .las)")->required();
  sub->add_option("-o,--output", o.output, "Output point cloud; the format follows the extension")
      ->required();

  o.profile = to_string(o.params.jets.profile);
  sub->add_option("--profile", o.profile,
                  "paper: the 2004 paper's method read literally; robust: with side selection, "
                  "robust weights and noise-adaptive widths (docs/method.md)")
      ->check(CLI::IsMember({"paper", "robust"}));

  o.backend = to_string(o.backend_options.kind);
  sub->add_option("--backend", o.backend,
                  "auto: OpenCL when a device exists, else the CPU reference path")
      ->check(CLI::IsMember({"auto", "opencl", "cpu"}))
      ->group("Backend");
  sub->add_option("--threads", o.backend_options.run.threads,
                  "Threads of the CPU reference path and the k-NN (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->group("Backend");
  sub->add_option("--opencl-device", o.backend_options.opencl.device,
                  "OpenCL device: \"\" = first GPU else first CPU, gpu, cpu, or PLATFORM:DEVICE "
                  "indices (default: environment POINTJET_OPENCL_DEVICE)")
      ->group("Backend");
  sub->add_option("--opencl-lanes", o.backend_options.opencl.lanes,
                  "Points per OpenCL work-item: 2, 4, 8 or 16; 0 = the device's choice "
                  "(default: environment POINTJET_OPENCL_LANES)")
      ->check(CLI::IsMember({0, 2, 4, 8, 16}))
      ->group("Backend");

  sub->add_option("-k,--neighbors", o.params.neighbors.k,
                  "Neighbourhood size, the point itself included")
      ->check(CLI::Range(3, 1000))
      ->group("Jets");
  sub->add_option("--sheet-separation", o.params.neighbors.sheet_separation,
                  "Keep each neighbourhood on its point's own sheet where the candidates split "
                  "into two groups this many standard deviations apart (robust; 0: off)")
      ->check(CLI::NonNegativeNumber)
      ->group("Jets");
  sub->add_option("--jet-scale", o.params.neighbors.jet_scale,
                  "Per-point scale: each jet fits up to this many times k neighbours where a "
                  "quadric explains them within the noise, else k (robust; 1: off)")
      ->check(CLI::Range(1.0, 4.0))
      ->group("Jets");
  add_bool(sub, "--adapt-to-detail", o.params.neighbors.adapt_to_detail,
           "Smaller neighbourhoods (down to k / 2) where the curvature changes between "
           "neighbours faster than the noise explains: fine detail, sparse scans (robust, "
           "adaptive)")
      ->group("Jets");
  sub->add_option("--frame-iterations", o.params.jets.frame_iterations,
                  "Jet fit + frame refinement rounds")
      ->check(CLI::Range(1, 100))
      ->group("Jets");
  sub->add_option("--robust-c", o.params.jets.robust_c,
                  "Welsch constant of the robust jet weights, in sigma_n")
      ->check(CLI::PositiveNumber)
      ->group("Jets");
}

// In the order a reader tunes them: widths, the normal rounds, the paper's widths, then
// the switches.
void add_filter_options(CLI::App* sub, FilterParams& f, const char* group) {
  const auto positive = [&](const std::string& name, double& v, const std::string& what) {
    sub->add_option(name, v, what)->check(CLI::PositiveNumber)->group(group);
  };
  const auto any = [&](const std::string& name, double& v, const std::string& what) {
    sub->add_option(name, v, what)->group(group);
  };
  positive("--sigma-f", f.sigma_f, "Spatial width (paper: k sigma_f s_d^2; robust: sigma_f r_i)");
  positive("--sigma-theta", f.robust.theta_deg, "Normal range width in degrees (robust)");
  positive("--sigma-position", f.robust.position, "Position range width in sigma_n (robust)");
  any("--sigma-position-normal", f.robust.position_normal,
      "Position range width of the noisy normal filter, in sigma_n (robust; <= 0: angle only)");
  any("--sigma-theta-point", f.robust.theta_point_deg,
      "Angle range width of the point filters, degrees (robust; <= 0: off)");
  positive("--sigma-curvature", f.robust.curvature,
           "Curvature range width in median ||dGamma|| (robust)");

  sub->add_option("--normal-iterations", f.rounds.iterations,
                  "Rounds of the normal filter per pass (robust; paper: one)")
      ->check(CLI::Range(1, 1000))
      ->group(group);
  sub->add_option("--base-rounds", f.rounds.base,
                  "Normal rounds every point runs; the further ones only near creases "
                  "(see --crease-spread)")
      ->check(CLI::Range(1, 1000))
      ->group(group);
  any("--crease-spread", f.rounds.crease_spread,
      "Further normal rounds only where the jets' predicted normals spread more than this x "
      "their median spread (<= 0: every point runs every round)");
  add_bool(sub, "--curved-further-rounds", f.rounds.curved_further,
           "In the further normal rounds blend the neighbours' normals with the same normals "
           "bent by their jets' curvature, by how well each agrees (false: as they are)")
      ->group(group);
  add_bool(sub, "--adaptive", f.adaptive,
           "Derive the noise-dependent widths, normal rounds and k from the measured "
           "noise (sigma_n / s_d); false: use them as given")
      ->group(group);

  positive("--sigma-g-curvature", f.paper.curvature, "Curvature influence width (paper)");
  positive("--sigma-g-normal", f.paper.normal, "Normal influence width (paper)");
  positive("--sigma-g-point", f.paper.point, "Point influence width (paper)");

  add_bool(sub, "--use-quality", f.use_quality, "Weight neighbours by their jet quality q_j")
      ->group(group);
  add_bool(sub, "--quality-in-point-filters", f.quality_in_point_filters,
           "Also weight the point filters by q_j (robust; paper: with --use-quality)")
      ->group(group);
  add_bool(sub, "--filter-curvature", f.filter_curvature, "Run the curvature filter")->group(group);
}

// Read, each stage of the preset (summed over passes), write; total is the wall time.
std::string stage_times(const Report& report, double read_s, double write_s, double total_s) {
  std::string s = format("read %.3g s", read_s);
  for (const StageTime& t : report.timings) {
    if (t.seconds <= 0) continue;  // a stage this preset did not run
    s += format(", %s %.3g s", t.stage.c_str(), t.seconds);
  }
  s += format(", write %.3g s; total %.3g s", write_s, total_s);
  return s;
}

template <class Params>
void print_summary(const char* command, const FilterOptions<Params>& o, const Cloud& cloud,
                   const Report& r, double read_s, double write_s, double total_s,
                   const std::string& outliers, const std::string& orientation) {
  std::printf("%s: %zu points -> %s\n", command, cloud.size(), o.output.c_str());
  if (!outliers.empty()) std::printf("  outliers       %s\n", outliers.c_str());
  std::printf("  backend        %s\n", r.backend.c_str());
  // §12: the k the passes used, where the noise grew it or fine detail shrank it, and
  // where denoise's residuals then shrank it further.
  const int preset_k = o.params.neighbors.k;
  const int chosen = r.k_before_residuals > 0 ? r.k_before_residuals : r.k;
  std::string k = std::to_string(preset_k);
  if (chosen > 0 && chosen != preset_k)
    k += " -> " + std::to_string(chosen) + (chosen > preset_k ? " (noise)" : " (fine detail)");
  if (r.k > 0 && r.k != chosen) k += " -> " + std::to_string(r.k) + " (residuals)";
  std::printf("  profile        %s, k = %s, passes %d\n", o.profile.c_str(), k.c_str(), r.passes);
  std::printf("  s_d            %.6g (sampling distance of the input%s)\n", r.sd,
              o.params.jets.profile == Profile::Robust ? ", in the tangent plane" : "");
  if (r.sd > 0 && r.sigma_n > 0)
    std::printf("  sigma_n / s_d  %.3g (noise level of the input)\n", r.sigma_n / r.sd);
  if (r.residual_coherence > 0)
    std::printf("  residuals      %.3g (coherence of the residuals: 1 or less is white)\n",
                r.residual_coherence);
  if (r.fewer_rounds)
    std::printf("  normal rounds  %d for every point, not %d, and none further (fine detail)\n",
                r.base_rounds, o.params.filters.rounds.base);
  // Each count is of distinct points (docs/method.md §13), with its share of the cloud.
  const double all = double(std::max<std::size_t>(1, r.points));
  auto line = [&](const char* label, std::size_t count, const std::string& what) {
    std::printf("  %-14s %zu points (%.2f%%) %s\n", label, count, 100.0 * double(count) / all,
                what.c_str());
  };
  if (r.separated > 0) line("sheets", r.separated, "kept their neighbourhood on their own sheet");
  if (r.jet_k > 0)
    line("scales", r.wide_jets,
         "fitted their jet on up to " + std::to_string(r.jet_k) + " neighbours, not " +
             std::to_string(r.k));
  line("degenerate", r.degenerate, "whose neighbourhood fell back to a plane (q = 0)");
  line("kept input", r.underflowed, "that no neighbour's jet had a say on (input value kept)");
  line("missed rays", r.missed_rays, "with a non-drifting ray that missed a jet");
  if (!orientation.empty()) std::printf("  orientation    %s\n", orientation.c_str());
  std::printf("  time           %s\n", stage_times(r, read_s, write_s, total_s).c_str());
}

// --memory: a byte count with an optional K, M or G suffix (powers of 1024).
std::size_t parse_memory(const std::string& s) {
  if (s.empty()) return 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  const std::string unit = end ? std::string(end) : "";
  const double scale = unit == ""                   ? 1.0
                       : unit == "K" || unit == "k" ? 1024.0
                       : unit == "M" || unit == "m" ? 1048576.0
                       : unit == "G" || unit == "g" ? 1073741824.0
                                                    : -1.0;
  if (!(v > 0) || scale < 0)
    throw InputError("--memory must be a size such as 4G, not '" + s + "'");
  return std::size_t(v * scale);
}

TiledParams tiled_params(const DenoiseParams& p) { return {TiledPreset::Denoise, p, 1, false}; }
TiledParams tiled_params(const SmoothParams& p) {
  return {TiledPreset::Smooth, p, p.passes, false};
}
TiledParams tiled_params(const JetsParams& p) { return {TiledPreset::Jets, p, 1, p.filter}; }
TiledParams tiled_params(const EnhanceParams&) {
  throw InputError("--tiles: enhance is not tiled (its passes make the halo the whole tile)");
}

// --tiles (docs/tiles.md): streams the input, filters tile by tile into a binary PLY.
// Returns false when `auto` finds that the cloud fits the memory (the in-core run follows).
template <class Params>
bool run_tiled(const char* command, FilterOptions<Params>& o, const GlobalOptions& global) {
  TileParams tp;
  tp.memory = parse_memory(o.memory);
  if (o.tiles != "auto") {
    char* end = nullptr;
    tp.size = std::strtod(o.tiles.c_str(), &end);
    if (!end || *end || !(tp.size > 0))
      throw InputError("--tiles must be auto or a tile edge length > 0, not '" + o.tiles + "'");
  }
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<PointReader> reader = open_point_reader(o.input);
  const std::size_t memory = tp.memory > 0 ? tp.memory : default_memory_budget();
  if (tp.size <= 0 && double(reader->size()) * tp.bytes_per_point <= double(memory)) return false;
  if (file_format_from_path(o.output) != FileFormat::Ply)
    throw InputError("--tiles writes binary PLY: name the output .ply");
  ProgressLine progress(global.quiet);
  progress.step("planning tiles of " + o.input);
  std::unique_ptr<PointWriter> writer = ply_point_writer(o.output, reader->size());
  TileReport r;
  try {
    r = filter_tiled(*reader, *writer, tiled_params(o.params), tp, o.backend_options);
  } catch (const InputError& e) {
    throw InputError(o.input + ": " + e.what());
  }
  progress.finish();
  std::printf("%s: %zu points -> %s, %zu tiles of %.6g (halo %.6g = %d hops x %.6g)\n", command,
              r.points, o.output.c_str(), r.tiles, r.tile_size, r.halo, r.hops, r.radius);
  std::printf("  scales         from %zu sample points: s_d %.6g, sigma_n / s_d %.3g, k = %d\n",
              r.sample_points, r.scales.sd, r.scales.noise_ratio, r.scales.k);
  std::printf("  largest tile   %zu points with its halo\n", r.largest_tile);
  std::printf("  degenerate     %zu, underflowed %zu, missed rays %zu\n", r.degenerate,
              r.underflowed, r.missed_rays);
  std::printf("  time           %.3g s\n", seconds_since(start));
  return true;
}

template <class Params>
int run_filter(const char* command, Preset<Params> preset, FilterOptions<Params>& o,
               const GlobalOptions& global) {
  refuse_overwrite(o.input, o.output);
  check_output_path(o.output);
  check_orient_options(o.orient);
  const Profile profile = profile_from_string(o.profile.c_str());
  o.params.jets.profile = profile;
  o.params.filters.profile = profile;
  o.backend_options.kind = backend_from_string(o.backend.c_str());

  if (!o.tiles.empty() && run_tiled(command, o, global)) return kExitOk;

  ProgressLine progress(global.quiet);
  progress.step("reading " + o.input);
  const auto start = std::chrono::steady_clock::now();
  auto t0 = start;
  Cloud cloud = load_cloud(o.input);
  const double read_s = seconds_since(t0);
  throw_if_interrupted();

  o.backend_options.run.progress = progress.callback();
  Report report;
  std::string outliers, orientation;
  try {
    // The outliers of the input go (or are flagged) before the filter sees them; the
    // orientation is chosen on the filter's normals.
    outliers = apply_outliers(cloud, o.outliers, o.backend_options.run);
    report = preset(cloud, o.params, o.backend_options);
    orientation = apply_orientation(cloud, o.orient, o.backend_options.run);
  } catch (const InputError& e) {
    throw InputError(o.input + ": " + e.what());  // the library does not know the file's name
  }
  throw_if_interrupted();  // a Ctrl-C during the last stage: still write nothing

  progress.step("writing " + o.output);
  t0 = std::chrono::steady_clock::now();
  save_cloud(cloud, o.output, o.write, {o.input});
  const double write_s = seconds_since(t0);
  progress.finish();
  print_summary(command, o, cloud, report, read_s, write_s, seconds_since(start), outliers,
                orientation);
  return kExitOk;
}

// One subcommand; `extra` adds the preset's own options.
template <class Params, class AddExtra>
void register_one(CLI::App& app, CommandRegistry& registry, GlobalOptions& global, const char* name,
                  const char* description, Preset<Params> preset, const char* filter_group,
                  AddExtra add_extra) {
  auto options = std::make_shared<FilterOptions<Params>>();
  CLI::App* sub = app.add_subcommand(name, description);
  add_common_options(sub, *options);
  add_filter_options(sub, options->params.filters, filter_group);
  add_extra(sub, options->params);
  add_outlier_options(sub, options->outliers, "--outliers", "keep");
  add_orient_options(sub, options->orient);
  add_output_options(sub, options->write);
  sub->add_option("--tiles", options->tiles,
                  "Out of core: auto (tile when the cloud exceeds --memory) or a tile edge "
                  "length; streams binary PLY / XYZ / LAS in, writes binary PLY (docs/tiles.md)")
      ->group("Tiles");
  sub->add_option("--memory", options->memory,
                  "Memory budget of --tiles, e.g. 4G (default: half the machine's memory)")
      ->group("Tiles");
  add_quiet_flag(sub, global);
  registry.add(
      sub, [name, preset, options, &global] { return run_filter(name, preset, *options, global); });
}

// docs/method.md §10 step 7, "Plain normals where the surface is smooth" (denoise, smooth).
void add_output_normal_options(CLI::App* sub, OutputNormalParams& p) {
  const char* group = "Output normals";
  add_bool(sub, "--plain-normals", p.plain_where_smooth,
           "Return the plain output jet's normal where the surface is smooth and the robust "
           "(side-selecting) one's at creases (robust)")
      ->group(group);
  sub->add_option("--smooth-energy", p.smooth_energy,
                  "Plain normal where the plain jet's residual energy E is at most this "
                  "(E in units of its median over the output points)")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  sub->add_option("--crease-energy-from", p.energy_from,
                  "Above smooth-energy, the plain normal's share falls from 1 at this E ...")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  sub->add_option("--crease-energy-to", p.energy_to, "... to 0 at this E")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  sub->add_option("--line-neighbors", p.line_neighbors,
                  "Nearest points whose misfitting ones (E above smooth-energy) are tested for "
                  "a line (a crease)")
      ->check(CLI::Range(3, 10000))
      ->group(group);
  sub->add_option("--crease-linearity-from", p.linearity_from,
                  "The plain normal's share also falls from 1 at this linearity of the misfit "
                  "set ...")
      ->check(CLI::Range(0.0, 1.0))
      ->group(group);
  sub->add_option("--crease-linearity-to", p.linearity_to, "... to 0 at this one")
      ->check(CLI::Range(0.0, 1.0))
      ->group(group);
}

}  // namespace

void register_filter_commands(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  register_one<DenoiseParams>(
      app, registry, global, "denoise",
      "Denoise a raw, noisy scan: a drifting pass, then a non-drifting pass", &denoise, "Filters",
      [](CLI::App* sub, DenoiseParams& p) {
        add_bool(sub, "--adapt-to-residuals", p.neighbors.adapt_to_residuals,
                 "Run again with smaller neighbourhoods (down to k / 2) while the residuals "
                 "are more coherent than white noise (a shape finer than its neighbourhoods), "
                 "or with larger ones (1.4 k, at most twice) while they stay white "
                 "(robust, adaptive)")
            ->group("Jets");
        add_output_normal_options(sub, p.output_normals);
      });
  register_one<SmoothParams>(
      app, registry, global, "smooth",
      "Smooth less noisy data: non-drifting passes (points move along their normal)", &smooth,
      "Filters", [](CLI::App* sub, SmoothParams& p) {
        sub->add_option("--passes", p.passes, "Number of non-drifting passes")
            ->check(CLI::Range(1, 1000));
        add_output_normal_options(sub, p.output_normals);
      });
  register_one<EnhanceParams>(
      app, registry, global, "enhance",
      "Sharpen rounded edges into creases: passes with shock formation control", &enhance,
      "Filters", [](CLI::App* sub, EnhanceParams& p) {
        sub->add_option("--iterations", p.iterations, "Passes; s0 ramps from 0 to --s0-max")
            ->check(CLI::Range(1, 1000));
        sub->add_option("--s0-max", p.s0_max, "Shock formation control at the last pass")
            ->check(CLI::NonNegativeNumber);
        add_bool(sub, "--paper-kernels", p.paper_kernels,
                 "Robust profile: filter with the paper's kernels (widths in s_d), which let "
                 "rounded edges move to their crease");
      });
  register_one<JetsParams>(
      app, registry, global, "jets",
      "Estimate per-point normals, principal curvatures and directions, and quality; "
      "positions are kept",
      &compute_jets, "Filters (used with --filter-jets true)", [](CLI::App* sub, JetsParams& p) {
        add_bool(sub, "--filter-jets", p.filter,
                 "Also run the curvature and normal filters (normals and curvatures filtered, "
                 "positions kept)");
      });
}

}  // namespace pointjet::cli
