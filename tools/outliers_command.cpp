// `outliers`: flags or removes the outliers of a cloud (outliers.hpp), positions kept.
#include "cleanup_options.hpp"
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

namespace pointjet::cli {

namespace {
struct OutliersCommandOptions {
  std::string input, output;
  OutlierOptions outliers;
  int threads = 0;
  OutputOptions write;
};

int run_outliers(const OutliersCommandOptions& o, const GlobalOptions& global) {
  refuse_overwrite(o.input, o.output);
  check_output_path(o.output);
  ProgressLine progress(global.quiet);
  progress.step("reading " + o.input);
  const auto start = std::chrono::steady_clock::now();
  Cloud cloud = load_cloud(o.input);
  throw_if_interrupted();
  RunOptions run;
  run.threads = o.threads;
  run.progress = progress.callback();
  std::string summary;
  try {
    summary = apply_outliers(cloud, o.outliers, run);
  } catch (const InputError& e) {
    throw InputError(o.input + ": " + e.what());
  }
  throw_if_interrupted();
  progress.step("writing " + o.output);
  save_cloud(cloud, o.output, o.write, {o.input});
  progress.finish();
  std::printf("outliers: %zu points -> %s\n", cloud.size(), o.output.c_str());
  std::printf("  outliers       %s\n", summary.c_str());
  std::printf("  time           %.3g s\n", seconds_since(start));
  return kExitOk;
}
}  // namespace

void register_outliers_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto o = std::make_shared<OutliersCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "outliers",
      "Find the outliers of a cloud: points far from their neighbours' jets (in noise levels) "
      "or far from their nearest neighbours (in s_d); flag or remove them");
  sub->add_option("input", o->input, "Input point cloud")->required();
  sub->add_option("-o,--output", o->output, "Output point cloud")->required();
  add_outlier_options(sub, o->outliers, "--mode", "flag");
  sub->add_option("--threads", o->threads, "Threads (0 = all cores)")->check(non_negative());
  add_output_options(sub, o->write);
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_outliers(*o, global); });
}

}  // namespace pointjet::cli
