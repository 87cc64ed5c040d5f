// `eval`: a cloud against a reference surface (docs/peers.md, "Protocol"): RMS / mean / max
// point-to-surface distance in world units, in s_d and in bounding-box diagonals, and the normal
// error when the cloud has normals. The measuring is eval.hpp's; this file only reports it.
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"
#include "json_writer.hpp"
#include "surface_source.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>

#include <cmath>
#include <cstdio>
#include <memory>

namespace pointjet::cli {

namespace {
struct EvalOptions {
  std::string input, reference;
  EvaluateOptions evaluate;
  bool json = false;
  std::string per_point;  // optional output: the cloud with its per-point figures
  OutputOptions write;
};

// The cloud with a `distance` property (and `normal_error_deg` when it has normals), to
// see where the error lies in a viewer.
void write_per_point(const EvalOptions& o, Cloud cloud, const Shape& surface) {
  ExtraProperty distance{"distance", "double",
                         point_distances(cloud.positions, surface, o.evaluate.threads)};
  cloud.extras.push_back(std::move(distance));
  if (cloud.has_normals())
    cloud.extras.push_back(ExtraProperty{
        "normal_error_deg", "double",
        normal_errors_deg(cloud.positions, cloud.normals, surface, o.evaluate.threads)});
  save_cloud(cloud, o.per_point, o.write, {o.input});
}

void require_finite(const Cloud& cloud, const std::string& path) {
  if (cloud.empty()) throw InputError(path + ": no points to evaluate");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.positions[i].allFinite())
      throw InputError(path + ": point " + std::to_string(i) + " has a non-finite coordinate");
}

void print_json(const EvalOptions& o, const SurfaceSource& surface, const Metrics& m,
                bool sd_given) {
  JsonObject j;
  j.add("input", o.input);
  j.add("reference", surface.label);
  j.add("points", m.points);
  j.add("rms", m.rms);
  j.add("mean", m.mean);
  j.add("max", m.max);
  j.add("sd", m.sd);
  j.add("sd_source",
        sd_given ? "given" : "clean samples of the reference (docs/method.md section 2)");
  j.add("diagonal", m.diagonal);
  j.add("rms_sd", m.rms_sd);
  j.add("mean_sd", m.mean_sd);
  j.add("max_sd", m.max_sd);
  j.add("rms_diagonal", m.rms_diagonal);
  j.add("mean_diagonal", m.mean_diagonal);
  j.add("max_diagonal", m.max_diagonal);
  j.add("has_normals", m.has_normals);
  j.add("normal_mean_deg", m.normal_mean_deg);
  j.add("normal_p95_deg", m.normal_p95_deg);
  std::fputs(j.str().c_str(), stdout);
}

void print_text(const EvalOptions& o, const SurfaceSource& surface, const Metrics& m,
                bool sd_given) {
  std::printf("eval: %s (%zu points) vs %s\n", o.input.c_str(), m.points, surface.label.c_str());
  std::printf("  distance       %-14s %-12s %s\n", "world", "in s_d", "in bbox diagonals");
  const auto row = [](const char* name, double world, double sd, double diag) {
    std::printf("  %-14s %-14.6g %-12.4g %.4g\n", name, world, sd, diag);
  };
  row("rms", m.rms, m.rms_sd, m.rms_diagonal);
  row("mean", m.mean, m.mean_sd, m.mean_diagonal);
  row("max", m.max, m.max_sd, m.max_diagonal);
  std::printf("  s_d            %.6g (%s)\n", m.sd,
              sd_given ? "given with --sd" : "3D s_d of as many clean samples of the reference");
  std::printf("  bbox diagonal  %.6g (of the reference surface)\n", m.diagonal);
  if (m.has_normals)
    std::printf("  normal error   mean %.4g deg, p95 %.4g deg (unoriented, vs the closest point)\n",
                m.normal_mean_deg, m.normal_p95_deg);
  else
    std::printf("  normal error   n/a (the cloud has no normals)\n");
}

int run_eval(const EvalOptions& o, const GlobalOptions& global) {
  if (!o.per_point.empty()) {
    refuse_overwrite(o.input, o.per_point);
    check_output_path(o.per_point);
  }
  ProgressLine progress(global.quiet);
  progress.step("reading " + o.input);
  const Cloud cloud = load_cloud(o.input);
  require_finite(cloud, o.input);
  progress.step("reading " + o.reference);
  const SurfaceSource surface = open_surface(o.reference);
  throw_if_interrupted();
  progress.step("measuring");
  const Metrics m = evaluate(cloud.positions, cloud.normals, *surface.shape, o.evaluate);
  throw_if_interrupted();
  if (!o.per_point.empty()) {
    progress.step("writing " + o.per_point);
    write_per_point(o, cloud, *surface.shape);
  }
  progress.finish();
  const bool sd_given = o.evaluate.sd > 0;
  if (o.json)
    print_json(o, surface, m, sd_given);
  else
    print_text(o, surface, m, sd_given);
  return kExitOk;
}
}  // namespace

void register_eval_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Measure a cloud against a reference surface: RMS, mean and max point-to-surface "
      "distance (exact), normal error when the cloud has normals (docs/peers.md, \"Protocol\")");
  sub->add_option("input", o->input, "Point cloud to measure")->required();
  sub->add_option("reference", o->reference, surface_source_help())->required();
  sub->add_option("--sd", o->evaluate.sd,
                  "The s_d that distances are divided by; 0 = the 3D s_d (docs/method.md section "
                  "2) of as many clean "
                  "samples of the reference as the cloud has points")
      ->check(non_negative());
  sub->add_option("--threads", o->evaluate.threads, "Threads (0 = all cores)")
      ->check(non_negative());
  sub->add_flag("--json", o->json, "Print the figures as one JSON object, one key per line");
  sub->add_option("--per-point", o->per_point,
                  "Also write the cloud with per-point `distance` (and `normal_error_deg`) "
                  "properties to this file, for a viewer");
  add_output_options(sub, o->write);
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_eval(*o, global); });
}

}  // namespace pointjet::cli
