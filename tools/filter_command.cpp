// `denoise`, `smooth`, `enhance` and `jets`: one command shape over the presets of
// pipeline.hpp. Every option is bound to a field of a default-constructed PresetParams /
// BackendOptions, so --help shows the library's own defaults and no number is repeated.
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

namespace pointjet::cli {

namespace {

using Preset = Report (*)(Cloud&, const PresetParams&, const BackendOptions&);

// Everything one filter command reads from its command line.
struct FilterOptions {
  std::string input, output;
  std::string profile;
  std::string backend;
  PresetParams params;
  BackendOptions backend_options;
  OutputOptions write;
};

// A true/false option (not a flag: its default can be true); --help shows true/false.
CLI::Option* add_bool(CLI::App* sub, const std::string& name, bool& value,
                      const std::string& description) {
  return sub->add_option(name, value, description)->default_str(value ? "true" : "false");
}

void add_common_options(CLI::App* sub, FilterOptions& o) {
  sub->add_option("input", o.input, "Input point cloud (.ply, .xyz, .off, .pcd)")->required();
  sub->add_option("-o,--output", o.output, "Output point cloud; the format follows the extension")
      ->required();

  o.profile = to_string(o.params.jets.profile);
  sub->add_option("--profile", o.profile,
                  "paper: the paper read literally (SPEC 0-7); robust: SPEC 10")
      ->check(CLI::IsMember({"paper", "robust"}));

  o.backend = to_string(o.backend_options.kind);
  sub->add_option("--backend", o.backend,
                  "auto: OpenCL when a device exists, else the CPU reference path")
      ->check(CLI::IsMember({"auto", "opencl", "cpu"}))
      ->group("Backend");
  sub->add_option("--threads", o.backend_options.threads,
                  "Threads of the CPU reference path and the k-NN (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->group("Backend");
  sub->add_option("--opencl-device", o.backend_options.opencl_device,
                  "OpenCL device: \"\" = first GPU else first CPU, or PLATFORM:DEVICE "
                  "indices (environment POINTJET_OPENCL_DEVICE when empty)")
      ->group("Backend");

  sub->add_option("-k,--neighbors", o.params.neighbors.k,
                  "Neighbourhood size, the point itself included")
      ->check(CLI::Range(3, 1000))
      ->group("Jets");
  sub->add_option("--frame-iterations", o.params.jets.frame_iterations,
                  "Jet fit + frame refinement rounds (SPEC 1 steps 3-4)")
      ->check(CLI::Range(1, 100))
      ->group("Jets");
  sub->add_option("--robust-c", o.params.jets.robust_c,
                  "Welsch constant of the robust jet weights, in sigma_n (R3)")
      ->check(CLI::PositiveNumber)
      ->group("Jets");
}

// In the order a reader tunes them: widths, the normal rounds (R7, R9), the paper's
// widths, then the switches.
void add_filter_options(CLI::App* sub, FilterParams& f, const char* group) {
  const auto positive = [&](const std::string& name, double& v, const std::string& what) {
    sub->add_option(name, v, what)->check(CLI::PositiveNumber)->group(group);
  };
  const auto any = [&](const std::string& name, double& v, const std::string& what) {
    sub->add_option(name, v, what)->group(group);
  };
  positive("--sigma-f", f.sigma_f, "Spatial width (paper: k sigma_f s_d^2; robust: sigma_f r_i)");
  positive("--sigma-theta", f.sigma_theta_deg, "Normal range width in degrees (robust)");
  positive("--sigma-position", f.sigma_position, "Position range width in sigma_n (robust)");
  any("--sigma-position-normal", f.sigma_position_normal,
      "Position range width of the noisy normal filter, in sigma_n (robust; <= 0: angle only)");
  any("--sigma-theta-point", f.sigma_theta_point_deg,
      "Angle range width of the point filters, degrees (robust; <= 0: off)");
  positive("--sigma-curvature", f.sigma_curvature,
           "Curvature range width in median ||dGamma|| (robust)");

  sub->add_option("--normal-iterations", f.normal_iterations,
                  "Rounds of the normal filter per pass (R7; paper: one)")
      ->check(CLI::Range(1, 1000))
      ->group(group);
  sub->add_option("--base-rounds", f.base_rounds,
                  "Normal rounds every point runs; the further ones only where the crease "
                  "rules below say so (R9)")
      ->check(CLI::Range(1, 1000))
      ->group(group);
  any("--crease-angle", f.crease_angle_deg,
      "Crease rule: neighbour normals spread beyond this angle, degrees (R9; <= 0: off)");
  any("--crease-quality", f.crease_quality,
      "Crease rule: a neighbour jet's quality below this (R9; <= 0: off)");
  any("--crease-spread", f.crease_spread,
      "Crease rule: predictor spread above this x its median (R9; <= 0: off)");
  any("--flat-turn", f.flat_turn_deg,
      "With --crease-spread: points whose jet turns its normal by less than this across "
      "the neighbourhood (degrees) are flat and run every round too (<= 0: off)");
  any("--anchor-width", f.anchor_width,
      "First normal round: anchor at the best-supported neighbour jet within this width, "
      "in sigma_n (robust; <= 0: the point's own jet)");
  add_bool(sub, "--adaptive", f.adaptive,
           "Derive the noise-dependent widths, normal rounds and k from the measured "
           "sigma_n / s_d (R9); false: use them as given")
      ->group(group);

  positive("--sigma-g-curvature", f.sigma_g_curvature, "Curvature influence width (paper)");
  positive("--sigma-g-normal", f.sigma_g_normal, "Normal influence width (paper)");
  positive("--sigma-g-point", f.sigma_g_point, "Point influence width (paper)");

  add_bool(sub, "--use-quality", f.use_quality, "Weight neighbours by their jet quality q_j")
      ->group(group);
  add_bool(sub, "--quality-in-point-filters", f.quality_in_point_filters,
           "Also weight the point filters by q_j (robust; paper: with --use-quality)")
      ->group(group);
  add_bool(sub, "--filter-curvature", f.filter_curvature,
           "Run the curvature filter (SPEC 5 stage 3)")
      ->group(group);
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

void print_summary(const char* command, const FilterOptions& o, const Cloud& cloud, const Report& r,
                   double read_s, double write_s, double total_s) {
  std::printf("%s: %zu points -> %s\n", command, cloud.size(), o.output.c_str());
  std::printf("  backend        %s\n", r.backend.c_str());
  std::printf("  profile        %s, k = %d, passes %d\n", o.profile.c_str(), o.params.neighbors.k,
              r.passes);
  std::printf("  s_d            %.6g (sampling distance of the input%s)\n", r.sd,
              o.params.jets.profile == Profile::Robust ? ", in the tangent plane (R1)" : "");
  if (r.sd > 0 && r.sigma_n > 0)
    std::printf("  sigma_n / s_d  %.3g (noise level of the input)\n", r.sigma_n / r.sd);
  std::printf("  degenerate     %zu neighbourhoods (fell back to a plane, q = 0)\n", r.degenerate);
  std::printf("  underflowed    %zu points (weights underflowed: kept their input)\n",
              r.underflowed);
  std::printf("  missed rays    %zu (non-drifting rays that missed a jet)\n", r.missed_rays);
  std::printf("  time           %s\n", stage_times(r, read_s, write_s, total_s).c_str());
}

int run_filter(const char* command, Preset preset, FilterOptions& o, const GlobalOptions& global) {
  refuse_overwrite(o.input, o.output);
  check_output_path(o.output);
  const Profile profile = profile_from_string(o.profile.c_str());
  o.params.jets.profile = profile;
  o.params.filters.profile = profile;
  o.backend_options.kind = backend_from_string(o.backend.c_str());

  ProgressLine progress(global.quiet);
  progress.step("reading " + o.input);
  const auto start = std::chrono::steady_clock::now();
  auto t0 = start;
  Cloud cloud = load_cloud(o.input);
  const double read_s = seconds_since(t0);
  throw_if_interrupted();

  o.backend_options.progress = progress.callback();
  Report report;
  try {
    report = preset(cloud, o.params, o.backend_options);
  } catch (const InputError& e) {
    throw InputError(o.input + ": " + e.what());  // the library does not know the file's name
  }
  throw_if_interrupted();  // a Ctrl-C during the last stage: still write nothing

  progress.step("writing " + o.output);
  t0 = std::chrono::steady_clock::now();
  save_cloud(cloud, o.output, o.write, {o.input});
  const double write_s = seconds_since(t0);
  progress.finish();
  print_summary(command, o, cloud, report, read_s, write_s, seconds_since(start));
  return kExitOk;
}

// One subcommand; `extra` adds the preset's own options.
template <class AddExtra>
void register_one(CLI::App& app, CommandRegistry& registry, GlobalOptions& global, const char* name,
                  const char* description, Preset preset, const char* filter_group,
                  AddExtra add_extra) {
  auto options = std::make_shared<FilterOptions>();
  CLI::App* sub = app.add_subcommand(name, description);
  add_common_options(sub, *options);
  add_filter_options(sub, options->params.filters, filter_group);
  add_extra(sub, options->params);
  add_output_options(sub, options->write);
  add_quiet_flag(sub, global);
  registry.add(
      sub, [name, preset, options, &global] { return run_filter(name, preset, *options, global); });
}

}  // namespace

void register_filter_commands(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  register_one(app, registry, global, "denoise",
               "Denoise a raw, noisy scan: a drifting pass, then a non-drifting pass (SPEC 5)",
               &denoise, "Filters", [](CLI::App*, PresetParams&) {});
  register_one(app, registry, global, "smooth",
               "Smooth less noisy data: non-drifting passes (points move along their normal)",
               &smooth, "Filters", [](CLI::App* sub, PresetParams& p) {
                 sub->add_option("--passes", p.passes, "Number of non-drifting passes")
                     ->check(CLI::Range(1, 1000));
               });
  register_one(app, registry, global, "enhance",
               "Sharpen rounded edges into creases: passes with shock formation control (SPEC 6)",
               &enhance, "Filters", [](CLI::App* sub, PresetParams& p) {
                 sub->add_option("--iterations", p.iterations,
                                 "Passes; s0 ramps from 0 to --s0-max")
                     ->check(CLI::Range(1, 1000));
                 sub->add_option("--s0-max", p.s0_max, "Shock formation control at the last pass")
                     ->check(CLI::NonNegativeNumber);
                 add_bool(sub, "--enhance-paper-kernels", p.enhance_paper_kernels,
                          "Robust profile: filter with the paper's kernels (widths in s_d), "
                          "which let rounded edges move to their crease");
                 sub->add_option("--enhance-robust-c", p.enhance_robust_c,
                                 "Welsch constant of enhance's jets (R3), in place of --robust-c; "
                                 "<= 0: use --robust-c");
               });
  register_one(app, registry, global, "jets",
               "Estimate per-point normals, principal curvatures and directions, and quality; "
               "positions are kept",
               &compute_jets, "Filters (used with --filter-jets true)",
               [](CLI::App* sub, PresetParams& p) {
                 add_bool(sub, "--filter-jets", p.filter_jets,
                          "Also run the curvature and normal filters (SPEC 5 steps 3-5)");
               });
}

}  // namespace pointjet::cli
