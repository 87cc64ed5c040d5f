// One OpenCL device in use: its context, in-order queue and built programs, created
// once per device per process and shared by every backend on that device.
#pragma once
#include "opencl/cl_handle.hpp"

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace pointjet::detail {

struct DeviceInfo {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  int platform_index = 0, device_index = 0;
  std::string platform_name, device_name;
  // CL_DEVICE_VERSION, CL_DRIVER_VERSION, CL_PLATFORM_VERSION: part of a program binary's
  // identity (program_cache.hpp), with the name.
  std::string device_version, driver_version, platform_version;
  cl_device_type type = 0;
  std::size_t global_mem = 0, max_alloc = 0;
  int float_width = 1;  // CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT (a CPU: its SIMD lanes)
};

// Points per work-item of the kernels (PJ_W) on a device: `requested` (2, 4, 8 or 16;
// anything else but 0 is an InputError), or the device's choice for 0.
int jet_lanes(const DeviceInfo& device, int requested);
// The largest neighbourhood size of the program that runs size k on a device: 128 on a
// CPU (64 on a GPU, whose private arrays are scratch memory for every resident thread),
// or the next power of two at or above k. k is a kernel argument and k_max only sizes the
// kernels' private arrays, so every k of a bucket shares one program: a new k builds
// nothing. 128 holds k = 85 grown by the noise rule (§12: 1.5x at 1.0 s_d), and costs no
// time against 64 (bench_backends, jets and normals at 100k and 1M points, docs/benchmarks.md).
int kernel_k_max(int k, bool cpu = true);
// The build options of every kernel family: the largest neighbourhood size (PJ_KMAX, from
// kernel_k_max), lanes (PJ_W) and the method's constants (core/method_constants.hpp).
std::string kernel_options(int k_max, int lanes);

// Every device of every platform. Throws OpenCLError when there is no platform
// (clGetPlatformIDs -1001 with an empty vendors directory) or no device at all.
std::vector<DeviceInfo> list_devices();

// The device a selector names: "" = first GPU, else first CPU, else first device;
// "gpu" / "cpu" = first of that type; "P:D" = device D of platform P.
// Throws OpenCLError (no platform/device) or InputError (a malformed or unknown selector).
DeviceInfo select_device(const std::string& selector);

class DeviceContext {
 public:
  // The process-wide context of a device (created on first use).
  static std::shared_ptr<DeviceContext> get(const DeviceInfo& info);
  // release_opencl_caches (backend.hpp): every context's pooled buffers and programs go,
  // and the contexts no backend holds. Returns how many contexts went.
  static std::size_t release_all();
  static std::size_t live_contexts();

  // Drops this context's pooled buffers and built programs.
  void release_caches();
  std::size_t pooled_bytes() const;
  std::size_t cached_programs() const;

  const DeviceInfo& info() const { return info_; }
  cl_context context() const { return context_.get(); }
  cl_command_queue queue() const { return queue_.get(); }

  // The program of one kernel family (e.g. "jets.cl", with common.cl prepended) built
  // with `options`; made once per (family, options) and then reused. Thread-safe. It comes
  // from the binary cache (include/pointjet/kernel_cache.hpp) when a file there matches and
  // the runtime takes it, else from source.
  ProgramHandle program(const std::string& family, const std::string& options);

  // Seconds spent in clBuildProgram by this context so far (for the benchmark, both kinds),
  // how many programs it built from source (a test checks that a new k builds none) and
  // how many it loaded from the binary cache.
  double build_seconds() const;
  int builds() const;
  int binary_loads() const;

  // Every program of this context as a file of the binary cache (clGetProgramInfo
  // CL_PROGRAM_BINARIES). Each call asks the runtime again.
  struct ProgramFile {
    std::string family, options, name, contents;
  };
  std::vector<ProgramFile> program_files() const;

  // Buffers outlive a backend: a backend returns its buffers here and the next backend
  // on this device takes them back (presets create one backend each).
  struct Taken {
    MemHandle mem;
    std::size_t bytes = 0;  // at least the bytes asked for
  };
  Taken take_buffer(const std::string& role, std::size_t min_bytes);
  void return_buffer(const std::string& role, MemHandle buffer, std::size_t bytes);

 private:
  explicit DeviceContext(const DeviceInfo& info);
  DeviceInfo info_;
  ContextHandle context_;
  QueueHandle queue_;
  mutable std::mutex mutex_;
  struct Built {
    ProgramHandle program;
    std::string family, options, identity;
  };
  std::map<std::string, Built> programs_;
  ProgramHandle load_cached_binary(const std::string& family, const std::string& identity,
                                   const std::string& options);
  struct Pooled {
    MemHandle mem;
    std::size_t bytes;
  };
  std::multimap<std::string, Pooled> pool_;
  double build_seconds_ = 0;
  int builds_ = 0, binary_loads_ = 0;
};

// Builds `sources` (concatenated in order) into a program for the context's device.
// A failing build throws OpenCLError("clBuildProgram", code, ..., build log).
ProgramHandle build_program(cl_context context, cl_device_id device,
                            const std::vector<std::string>& sources, const std::string& options);

// A program from a binary (clCreateProgramWithBinary, then clBuildProgram with `options`);
// an empty handle with *why set when the runtime refuses it.
ProgramHandle program_from_binary(cl_context context, cl_device_id device,
                                  const std::string& binary, const std::string& options,
                                  std::string* why);
// The binary of a built program for its one device (clGetProgramInfo).
std::string program_binary(cl_program program);

// The embedded source of kernels/<name>; throws OpenCLError(CL_INVALID_VALUE) if absent.
std::string embedded_source(const std::string& name);

}  // namespace pointjet::detail
