// The commands of the `pointjet` CLI: each file registers its subcommands here.
#pragma once
#include <CLI/CLI.hpp>

#include <functional>
#include <utility>
#include <vector>

namespace pointjet::cli {

// A command's work, run after the whole command line parsed; returns the exit code.
using CommandRun = std::function<int()>;

// The subcommands and what each runs; main() runs the one that was given.
struct CommandRegistry {
  std::vector<std::pair<CLI::App*, CommandRun>> commands;
  void add(CLI::App* sub, CommandRun run) { commands.emplace_back(sub, std::move(run)); }
};

// Options every command shares.
struct GlobalOptions {
  bool quiet = false;
  bool verbose = false;
};
// Adds -q/--quiet and -v/--verbose to a subcommand, so that `pointjet CMD --help` lists them.
inline void add_quiet_flag(CLI::App* sub, GlobalOptions& global) {
  sub->add_flag("-q,--quiet", global.quiet, "No progress line on stderr");
  sub->add_flag("-v,--verbose", global.verbose,
                "Say on stderr where the OpenCL programs came from (kernel cache or a build)");
}

void register_filter_commands(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);
void register_merge_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);
void register_sample_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);
void register_eval_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);
void register_info_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);
void register_render_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);
void register_kernels_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);
void register_outliers_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global);

}  // namespace pointjet::cli
