// The `pointjet` command line: parses, runs one command, maps errors to exit codes.
#include "cli_support.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/kernel_cache.hpp>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {

int run_command(pointjet::cli::CommandRegistry& registry) {
  using namespace pointjet::cli;
  try {
    for (auto& [sub, run] : registry.commands)
      if (sub->parsed()) return run();
    return kExitUsage;  // unreachable: require_subcommand(1)
  } catch (const UsageError& e) {
    std::fprintf(stderr, "pointjet: %s\nRun with --help for more information.\n", e.what());
    return kExitUsage;
  } catch (const pointjet::Cancelled&) {
    const int sig = interrupt_signal();
    const char* name = sig == SIGTERM ? "SIGTERM" : sig == SIGHUP ? "SIGHUP" : "Ctrl-C";
    std::fprintf(stderr, "pointjet: cancelled (%s); no output was written\n", name);
    return sig > 0 && sig != SIGINT ? 128 + sig : kExitCancelled;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "pointjet: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const pointjet::OpenCLError& e) {
    std::fprintf(stderr, "pointjet: error: %s\n", e.what());
    // A program that does not build where the kernels are known to compile: PoCL writes
    // them into its cache (POCL_CACHE_DIR, else ~/.cache/pocl) first.
    if (e.call.rfind("clBuild", 0) == 0 || e.call.rfind("clCompile", 0) == 0)
      std::fprintf(stderr,
                   "hint: PoCL compiles the kernels into POCL_CACHE_DIR (default "
                   "~/.cache/pocl): check that it is writable and its disk has space, or run "
                   "with --backend cpu\n");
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

}  // namespace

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
  register_outliers_command(app, registry, global);
  register_sample_command(app, registry, global);
  register_eval_command(app, registry, global);
  register_info_command(app, registry, global);
  register_render_command(app, registry, global);
  register_kernels_command(app, registry, global);

  require_finite_floats(app);

  // A first word that is no option and no command: say so (CLI11 says a command is missing).
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (auto& [sub, run] : registry.commands) {
      found = found || sub->check_name(argv[1]);
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found) {
      std::fprintf(stderr,
                   "pointjet: unknown command '%s' (commands: %s)\nRun with --help for more "
                   "information.\n",
                   argv[1], known.c_str());
      return kExitUsage;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every real parse error is a usage error.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }

  if (global.verbose)
    pointjet::set_kernel_cache_log(
        [](const std::string& message) { std::fprintf(stderr, "%s\n", message.c_str()); });
  install_interrupt_handler();
  const int code = run_command(registry);
  // The summary goes to stdout: a full disk there is an error. A reader that went away
  // (`pointjet ... | head`) is not: the command's output file is complete.
  errno = 0;
  if ((std::fflush(stdout) != 0 || std::ferror(stdout)) && errno != EPIPE && code == kExitOk) {
    std::fprintf(stderr, "pointjet: error: cannot write to standard output: %s\n",
                 std::strerror(errno ? errno : EIO));
    return kExitBadInput;
  }
  return code;
}
