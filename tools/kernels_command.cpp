// `kernels`: the compiled OpenCL programs kept on disk (include/pointjet/kernel_cache.hpp).
// `--build` compiles them and runs every kernel once on a small cloud, so that the next
// run of a filter command, in any account, compiles nothing (docs/benchmarks.md §7).
#include "cli_support.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/kernel_cache.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace pointjet::cli {

namespace {
namespace fs = std::filesystem;

struct KernelsOptions {
  bool build = false;
  bool clear = false;
  std::string dir;  // "" = user_kernel_cache_dir()
  // One k per bucket (kernel_k_max): 25 and 150 give 128 and 256 on a CPU, which hold
  // every k a run ends up with up to 256 (the default 25 grown by §12 up to 6.6 s_d).
  std::vector<int> ks{25, 150};
  BackendOptions backend = backend_from_environment();
};

// A box with noise of `noise` s_d. Its sharp edges, at 1 s_d, keep points active past the
// normal filter's base rounds, so that the kernels of the later rounds and of the active
// list run too (a clean cloud runs one round).
Cloud warmup_cloud(double noise) {
  Cloud cloud;
  cloud.positions = make_box(Vec3(1, 1, 1))->sample(3000, 5).points;
  const double sd = sampling_distance(build_neighbors(cloud.positions, 25));
  add_gaussian_noise(cloud.positions, noise * sd, 6);
  return cloud;
}

// Every preset the filter commands run, at neighbourhood size k (held: no §12 growth),
// so that each program is built and each kernel enqueued with the work-group sizes every
// cloud size uses (the kernels' local sizes are fixed).
void run_presets(int k, double noise, const BackendOptions& backend) {
  const Cloud input = warmup_cloud(noise);
  auto with_k = [k](auto params) {
    params.neighbors.k = k;
    params.fixed.k = k;
    return params;
  };
  Cloud c = input;
  denoise(c, with_k(DenoiseParams{}), backend);
  c = input;
  smooth(c, with_k(SmoothParams{}), backend);
  c = input;
  EnhanceParams enhance_params = with_k(EnhanceParams{});
  enhance_params.iterations = 2;
  enhance(c, enhance_params, backend);
  c = input;
  JetsParams jets_params = with_k(JetsParams{});
  compute_jets(c, jets_params, backend);
  c = input;
  jets_params.filter = true;
  compute_jets(c, jets_params, backend);
}

int list_cache() {
  for (const std::string& dir : kernel_cache_dirs()) {
    std::error_code ec;
    std::size_t files = 0;
    std::uintmax_t bytes = 0;
    if (fs::is_directory(dir, ec))
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().extension() == ".pjbin") {
          ++files;
          bytes += e.file_size(ec);
        }
    std::printf("%s: %zu program(s), %.1f MB\n", dir.c_str(), files, double(bytes) / 1e6);
  }
  if (kernel_cache_dirs().empty()) std::printf("binary cache off (POINTJET_KERNEL_CACHE=off)\n");
  return kExitOk;
}

int clear_cache(const std::string& dir) {
  std::error_code ec;
  std::size_t removed = 0;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".pjbin" && fs::remove(e.path(), ec)) ++removed;
  std::printf("removed %zu program(s) from %s\n", removed, dir.c_str());
  return kExitOk;
}

// Fails fast, before any compiling, on a folder that cannot be made or written.
void check_writable(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || ::access(dir.c_str(), W_OK) != 0)
    throw InputError("cannot write the kernel cache in " + dir + " (" +
                     (ec ? ec.message() : std::string(std::strerror(errno))) + ")");
}

int build_cache(const KernelsOptions& o, const GlobalOptions& global, const std::string& dir) {
  check_writable(dir);
  BackendOptions backend = o.backend;
  backend.kind = BackendKind::OpenCL;
  set_kernel_cache_reading(false);  // fresh binaries, whatever the folders hold
  ProgressLine progress(global.quiet);
  backend.run.progress = progress.callback();  // Ctrl-C stops within a stage
  const auto t0 = std::chrono::steady_clock::now();
  for (int k : o.ks) {
    progress.step("building and running the kernels, k = " + std::to_string(k));
    for (double noise : {0.2, 1.0}) run_presets(k, noise, backend);
    throw_if_interrupted();
  }
  const double ran = seconds_since(t0);
  progress.step("taking the program binaries");
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<KernelBinaryFile> files = opencl_program_binaries(backend.opencl);
  const double taken = seconds_since(t1);
  progress.finish();
  const KernelBuildCounts counts = opencl_build_counts(backend.opencl);
  std::printf(
      "built %d program(s) from source and ran every kernel: %.2f s (%.2f s in "
      "clBuildProgram); binaries taken in %.2f s\n",
      counts.source_builds, ran, counts.build_seconds, taken);

  std::size_t written = 0, bytes = 0;
  std::string failure;
  for (const KernelBinaryFile& f : files) {
    try {
      write_file_atomically(dir + "/" + f.name, [&](std::ostream& out) {
        out.write(f.contents.data(), std::streamsize(f.contents.size()));
      });
      ++written;
      bytes += f.contents.size();
      if (global.verbose)
        std::fprintf(stderr, "pointjet: kernel cache: wrote %s/%s (%s, %s)\n", dir.c_str(),
                     f.name.c_str(), f.family.c_str(), f.options.c_str());
    } catch (const InputError& e) {
      failure = e.what();
    }
  }
  if (written < files.size()) {
    // The programs are still built in PoCL's own cache: this account's runs are fast.
    std::fprintf(stderr,
                 "pointjet: cannot write the kernel cache in %s (%s): only this account's "
                 "OpenCL cache was filled\n",
                 dir.c_str(), failure.c_str());
    return kExitBadInput;
  }
  std::printf("wrote %zu program(s), %.1f MB, to %s\n", written, double(bytes) / 1e6, dir.c_str());
  return kExitOk;
}

int run_kernels(const KernelsOptions& o, const GlobalOptions& global) {
  const std::string dir = o.dir.empty() ? user_kernel_cache_dir() : o.dir;
  if ((o.build || o.clear) && dir.empty())
    throw InputError(
        "no kernel cache folder: give --dir (POINTJET_KERNEL_CACHE is off, or "
        "neither XDG_CACHE_HOME nor HOME is set)");
  if (o.clear) clear_cache(dir);
  if (o.build) return build_cache(o, global, dir);
  if (!o.clear) return list_cache();
  return kExitOk;
}

}  // namespace

void register_kernels_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto o = std::make_shared<KernelsOptions>();
  CLI::App* sub = app.add_subcommand(
      "kernels",
      "Compiled OpenCL programs kept on disk: list the folders, or --build them so that no "
      "later run compiles");
  sub->add_flag("--build", o->build,
                "Build the programs from source, run every kernel once on a small cloud and "
                "write their binaries to --dir");
  sub->add_flag("--clear", o->clear, "Remove the program binaries from --dir first");
  sub->add_option("--dir", o->dir,
                  "Folder of the binaries (default: $XDG_CACHE_HOME/pointjet/kernels, or "
                  "POINTJET_KERNEL_CACHE)");
  sub->add_option("-k,--neighbors", o->ks,
                  "Neighbourhood sizes whose programs to build (one program serves every k up "
                  "to 128 on a CPU)")
      ->check(CLI::Range(3, 1000));
  sub->add_option("--opencl-device", o->backend.opencl.device,
                  "OpenCL device: \"\" = first GPU else first CPU, gpu, cpu, or PLATFORM:DEVICE "
                  "indices (default: environment POINTJET_OPENCL_DEVICE)");
  sub->add_option("--opencl-lanes", o->backend.opencl.lanes,
                  "Points per OpenCL work-item: 2, 4, 8 or 16; 0 = the device's choice "
                  "(default: environment POINTJET_OPENCL_LANES)")
      ->check(CLI::IsMember({0, 2, 4, 8, 16}));
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_kernels(*o, global); });
}

}  // namespace pointjet::cli
