// Compiled OpenCL programs kept on disk, so that a first run does not compile.
//
// An OpenCL backend first looks for each program it needs as a binary (what
// clGetProgramInfo(CL_PROGRAM_BINARIES) returned for it) in kernel_cache_dirs(), and builds
// it from source when none is there, when the file does not match (another device, driver,
// kernel source or build option) or when the runtime refuses it: a file never decides a
// result, it only skips a compile. `pointjet kernels --build` (run by `cmake --install`)
// writes the files: it builds the programs from source, runs every kernel once on a small
// cloud so that PoCL also generates its work-group functions, and then takes the binaries,
// which on PoCL carry those functions (docs/benchmarks.md §7).
#pragma once
#include <pointjet/backend.hpp>

#include <functional>
#include <string>
#include <vector>

namespace pointjet {

// Where binaries are looked for, in order: the user's folder ($XDG_CACHE_HOME/pointjet/kernels
// or ~/.cache/pointjet/kernels), then the installed one (<prefix>/share/pointjet/kernels).
// POINTJET_KERNEL_CACHE, when set, is the only folder ("off": no binary cache at all).
// Folders that do not exist are listed too.
std::vector<std::string> kernel_cache_dirs();
// The folder `pointjet kernels --build` writes by default: the first of kernel_cache_dirs(),
// "" when the cache is off or there is no home folder.
std::string user_kernel_cache_dir();
// The folder the install writes (<prefix>/share/pointjet/kernels of the configured prefix).
std::string installed_kernel_cache_dir();

// Messages about the binary cache (a file that did not load and why, each program that
// loaded) go to `sink`, each distinct message once per process. Default: none. The CLI
// passes one that prints to stderr with -v.
void set_kernel_cache_log(std::function<void(const std::string&)> sink);

// One program binary as a file of the cache: its file name (a hash of what it was built
// from) and its whole contents (header and binary).
struct KernelBinaryFile {
  std::string name;      // e.g. "jets-3f2a....pjbin"
  std::string contents;  // bytes
  std::string family;    // "jets.cl" or "filters.cl"
  std::string options;   // its build options
};

// The binaries of every program this process built or loaded on the OpenCL device that
// `options` selects. On PoCL this compiles a generic version of each kernel first: take
// them once, after the kernels ran (pointjet kernels --build does).
std::vector<KernelBinaryFile> opencl_program_binaries(const OpenCLOptions& options = {});

// How the programs of a device were obtained by this process so far.
struct KernelBuildCounts {
  int source_builds = 0;     // clBuildProgram from source
  int binary_loads = 0;      // from a file of the binary cache
  double build_seconds = 0;  // in clBuildProgram, both kinds
};
KernelBuildCounts opencl_build_counts(const OpenCLOptions& options = {});

// Reading the binary cache can be switched off for this process (pointjet kernels --build
// builds from source, whatever the folders hold). Default: on.
void set_kernel_cache_reading(bool on);

}  // namespace pointjet
