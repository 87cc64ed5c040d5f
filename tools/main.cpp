// The `pointjet` command line: parses, runs one command, maps errors to exit codes.
#include "cli_support.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

int main(int argc, char** argv) {
  using namespace pointjet::cli;
#if defined(__GLIBC__)
  // Every array of 1 MiB or more gets its own mapping, returned to the system when freed.
  // glibc's default raises this threshold to the size of each large block freed (up to
  // 32 MiB), after which per-point arrays (16-24 MiB at 1M points) come from the heap and
  // its holes stay resident: 117 MB of a 1M-point denoise's peak (docs/benchmarks.md 3).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
  CLI::App app{
      "pointjet: robust higher-order (jet) filtering of 3D point clouds.\n"
      "Denoise, smooth or sharpen a scan, estimate normals and curvatures, and measure\n"
      "the result against a reference surface. `pointjet CMD --help` lists CMD's options."};
  app.name("pointjet");
  app.require_subcommand(1);
  // Every option shows its default in --help, taken from the variable it is bound to.
  app.option_defaults()->always_capture_default();

  GlobalOptions global;
  CommandRegistry registry;
  register_filter_commands(app, registry, global);
  register_merge_command(app, registry, global);
  register_sample_command(app, registry, global);
  register_eval_command(app, registry, global);
  register_info_command(app, registry, global);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every real parse error is a usage error.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }

  install_interrupt_handler();
  try {
    for (auto& [sub, run] : registry.commands)
      if (sub->parsed()) return run();
    return kExitUsage;  // unreachable: require_subcommand(1)
  } catch (const UsageError& e) {
    std::fprintf(stderr, "pointjet: %s\nRun with --help for more information.\n", e.what());
    return kExitUsage;
  } catch (const pointjet::Cancelled&) {
    std::fprintf(stderr, "pointjet: cancelled (Ctrl-C); no output was written\n");
    return kExitCancelled;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "pointjet: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "pointjet: error: out of memory\n");
    return kExitBadInput;
  } catch (const std::exception& e) {
    // pointjet::InputError (its message names the file), OpenCLError, I/O failures.
    std::fprintf(stderr, "pointjet: error: %s\n", e.what());
    return kExitBadInput;
  }
}
