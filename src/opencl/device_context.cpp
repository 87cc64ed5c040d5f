#include "opencl/device_context.hpp"

#include "opencl/kernel_sources.hpp"
#include "opencl/program_cache.hpp"

#include "core/method_constants.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/kernel_cache.hpp>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>

namespace pointjet::detail {
namespace {

std::string platform_string(cl_platform_id p, cl_platform_info what) {
  std::size_t n = 0;
  cl_check(clGetPlatformInfo(p, what, 0, nullptr, &n), "clGetPlatformInfo");
  std::string s(n, '\0');
  cl_check(clGetPlatformInfo(p, what, n, s.data(), nullptr), "clGetPlatformInfo");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

template <class T>
T device_value(cl_device_id d, cl_device_info what) {
  T v{};
  cl_check(clGetDeviceInfo(d, what, sizeof(T), &v, nullptr), "clGetDeviceInfo");
  return v;
}

std::string device_string(cl_device_id d, cl_device_info what) {
  std::size_t n = 0;
  cl_check(clGetDeviceInfo(d, what, 0, nullptr, &n), "clGetDeviceInfo");
  std::string s(n, '\0');
  cl_check(clGetDeviceInfo(d, what, n, s.data(), nullptr), "clGetDeviceInfo");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

}  // namespace

std::vector<DeviceInfo> list_devices() {
  cl_uint np = 0;
  cl_int err = clGetPlatformIDs(0, nullptr, &np);
  if (err == -1001 || (err == CL_SUCCESS && np == 0))
    throw OpenCLError("clGetPlatformIDs", err == CL_SUCCESS ? -1001 : int(err),
                      "no OpenCL platform found (is an ICD vendors file installed?)");
  cl_check(err, "clGetPlatformIDs");
  std::vector<cl_platform_id> platforms(np);
  cl_check(clGetPlatformIDs(np, platforms.data(), nullptr), "clGetPlatformIDs");

  std::vector<DeviceInfo> out;
  for (cl_uint pi = 0; pi < np; ++pi) {
    cl_uint nd = 0;
    err = clGetDeviceIDs(platforms[pi], CL_DEVICE_TYPE_ALL, 0, nullptr, &nd);
    if (err == CL_DEVICE_NOT_FOUND || nd == 0) continue;
    cl_check(err, "clGetDeviceIDs");
    std::vector<cl_device_id> devices(nd);
    cl_check(clGetDeviceIDs(platforms[pi], CL_DEVICE_TYPE_ALL, nd, devices.data(), nullptr),
             "clGetDeviceIDs");
    const std::string pname = platform_string(platforms[pi], CL_PLATFORM_NAME);
    for (cl_uint di = 0; di < nd; ++di) {
      DeviceInfo info;
      info.platform = platforms[pi];
      info.device = devices[di];
      info.platform_index = int(pi);
      info.device_index = int(di);
      info.platform_name = pname;
      info.device_name = device_string(devices[di], CL_DEVICE_NAME);
      info.device_version = device_string(devices[di], CL_DEVICE_VERSION);
      info.driver_version = device_string(devices[di], CL_DRIVER_VERSION);
      info.platform_version = platform_string(platforms[pi], CL_PLATFORM_VERSION);
      info.type = device_value<cl_device_type>(devices[di], CL_DEVICE_TYPE);
      info.global_mem = std::size_t(device_value<cl_ulong>(devices[di], CL_DEVICE_GLOBAL_MEM_SIZE));
      info.max_alloc =
          std::size_t(device_value<cl_ulong>(devices[di], CL_DEVICE_MAX_MEM_ALLOC_SIZE));
      info.float_width =
          int(device_value<cl_uint>(devices[di], CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT));
      out.push_back(std::move(info));
    }
  }
  if (out.empty())
    throw OpenCLError("clGetDeviceIDs", CL_DEVICE_NOT_FOUND, "no OpenCL device on any platform");
  return out;
}

DeviceInfo select_device(const std::string& selector_in) {
  const std::string& selector = selector_in;
  const std::vector<DeviceInfo> devices = list_devices();
  auto first_of = [&](cl_device_type t) -> const DeviceInfo* {
    for (const auto& d : devices)
      if (d.type & t) return &d;
    return nullptr;
  };
  if (selector.empty()) {
    // Select by type, never by name: PoCL's CPU device name changes between versions.
    if (auto* d = first_of(CL_DEVICE_TYPE_GPU)) return *d;
    if (auto* d = first_of(CL_DEVICE_TYPE_CPU)) return *d;
    return devices.front();
  }
  if (selector == "gpu" || selector == "cpu") {
    if (auto* d = first_of(selector == "gpu" ? CL_DEVICE_TYPE_GPU : CL_DEVICE_TYPE_CPU)) return *d;
    throw OpenCLError("clGetDeviceIDs", CL_DEVICE_NOT_FOUND, "no OpenCL " + selector + " device");
  }
  int p = -1, d = -1;
  char rest = 0;
  if (std::sscanf(selector.c_str(), "%d:%d%c", &p, &d, &rest) != 2 || p < 0 || d < 0)
    throw InputError("bad OpenCL device selector '" + selector +
                     "' (expected gpu, cpu or PLATFORM:DEVICE indices such as 0:0)");
  for (const auto& info : devices)
    if (info.platform_index == p && info.device_index == d) return info;
  throw InputError("no OpenCL device " + selector + " (" + std::to_string(devices.size()) +
                   " device(s) found)");
}

std::string embedded_source(const std::string& name) {
  std::size_t n = 0;
  const KernelSource* s = kernel_sources(&n);
  for (std::size_t i = 0; i < n; ++i)
    if (s[i].name && name == s[i].name) return s[i].text;
  throw OpenCLError("kernel_sources", CL_INVALID_VALUE, "no embedded kernel source " + name);
}

int jet_lanes(const DeviceInfo& device, int requested) {
  if (requested != 0) {
    if (requested == 2 || requested == 4 || requested == 8 || requested == 16) return requested;
    throw InputError("OpenCL lanes = " + std::to_string(requested) +
                     " (expected 2, 4, 8 or 16, or 0 for the device's choice)");
  }
  // A CPU runs each work-item's floatW operations as SIMD instructions: as many lanes as
  // its registers hold (PoCL: 8 with AVX2, 16 with AVX-512, where 16 halves the CPU time
  // of the jets against 8). A GPU already runs work-items in SIMD groups: narrow vectors
  // leave registers for occupancy.
  if (!(device.type & CL_DEVICE_TYPE_CPU)) return 2;
  int lanes = 2;
  while (lanes < 16 && lanes < device.float_width) lanes *= 2;
  return lanes;
}

namespace {
// A float as an exact OpenCL C literal (hexadecimal, with the f suffix).
std::string float_literal(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%af", double(float(v)));
  return buf;
}
}  // namespace

int kernel_k_max(int k, bool cpu) {
  // One bucket for the usual sizes: a run whose noise grows k (§12) would otherwise build
  // a second program. Larger k: powers of two, so that private arrays stay within 2x of k.
  int k_max = cpu ? 128 : 64;
  while (k_max < k && k_max < (1 << 30)) k_max *= 2;
  return k_max;
}

std::string kernel_options(int k_max, int lanes) {
  // The method's constants come from the one host definition (core/method_constants.hpp).
  return "-DPJ_KMAX=" + std::to_string(k_max) + " -DPJ_W=" + std::to_string(lanes) +
         " -DPJ_SPLIT_DIRECTIONS=" + std::to_string(kSplitDirections) +
         " -DPJ_PLANE_ITERATIONS=" + std::to_string(kPlaneIterations) +
         " -DPJ_MIN_PLANE_SUPPORT=" + float_literal(kMinPlaneSupport) +
         " -DPJ_QUALITY_TAU=" + float_literal(kQualityTau) +
         " -DPJ_NOISE_SELECTION=" + float_literal(kSelection) +
         " -DPJ_NOISE_MAX_UNSEEN=" + float_literal(kMaxUnseen) +
         " -DPJ_SCALE_FIT_LOW=" + float_literal(kScaleFitLow) +
         " -DPJ_SCALE_FIT_HIGH=" + float_literal(kScaleFitHigh) + " -cl-denorms-are-zero";
}

namespace {
std::string build_log(cl_program program, cl_device_id device) {
  std::string log;
  std::size_t n = 0;
  if (clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n) == CL_SUCCESS &&
      n > 0) {
    log.resize(n);
    clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  }
  return log;
}

}  // namespace

ProgramHandle build_program(cl_context context, cl_device_id device,
                            const std::vector<std::string>& sources, const std::string& options) {
  std::vector<const char*> texts;
  std::vector<std::size_t> lengths;
  for (const auto& s : sources) {
    texts.push_back(s.c_str());
    lengths.push_back(s.size());
  }
  cl_int err = CL_SUCCESS;
  ProgramHandle program(clCreateProgramWithSource(context, cl_uint(texts.size()), texts.data(),
                                                  lengths.data(), &err));
  cl_check(err, "clCreateProgramWithSource");
  err = clBuildProgram(program.get(), 1, &device, options.c_str(), nullptr, nullptr);
  if (err != CL_SUCCESS)
    throw OpenCLError("clBuildProgram", int(err),
                      std::string(cl_error_name(err)) + " (options: " + options + ")",
                      build_log(program.get(), device));
  return program;
}

DeviceContext::DeviceContext(const DeviceInfo& info) : info_(info) {
  cl_int err = CL_SUCCESS;
  const cl_context_properties props[] = {CL_CONTEXT_PLATFORM, cl_context_properties(info.platform),
                                         0};
  context_ = ContextHandle(clCreateContext(props, 1, &info.device, nullptr, nullptr, &err));
  cl_check(err, "clCreateContext", info.device_name);
  queue_ = QueueHandle(clCreateCommandQueue(context_.get(), info.device, 0, &err));
  cl_check(err, "clCreateCommandQueue", info.device_name);
}

namespace {
// The process's device contexts, one per device, created on first use.
struct ContextRegistry {
  std::mutex mutex;
  std::map<cl_device_id, std::shared_ptr<DeviceContext>> contexts;
};
ContextRegistry& registry() {
  static ContextRegistry r;
  return r;
}
}  // namespace

std::shared_ptr<DeviceContext> DeviceContext::get(const DeviceInfo& info) {
  ContextRegistry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto& slot = r.contexts[info.device];
  if (!slot) slot.reset(new DeviceContext(info));
  return slot;
}

void DeviceContext::release_caches() {
  std::lock_guard<std::mutex> lock(mutex_);
  pool_.clear();
  programs_.clear();
}

std::size_t DeviceContext::pooled_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t bytes = 0;
  for (const auto& [role, buffer] : pool_) bytes += buffer.bytes;
  return bytes;
}

std::size_t DeviceContext::cached_programs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return programs_.size();
}

std::size_t DeviceContext::release_all() {
  ContextRegistry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::size_t dropped = 0;
  for (auto it = r.contexts.begin(); it != r.contexts.end();) {
    it->second->release_caches();
    // A context no backend holds any more goes too (its queue and the device's memory).
    if (it->second.use_count() == 1) {
      it = r.contexts.erase(it);
      ++dropped;
    } else {
      ++it;
    }
  }
  return dropped;
}

std::size_t DeviceContext::live_contexts() {
  ContextRegistry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.contexts.size();
}

namespace {

// The names after "__kernel void" in a source: a program from a binary must hold them all.
std::set<std::string> kernel_names_in(const std::string& source) {
  std::set<std::string> names;
  const std::string tag = "__kernel void ";
  for (std::size_t at = source.find(tag); at != std::string::npos;
       at = source.find(tag, at + tag.size())) {
    std::size_t b = at + tag.size(), e = b;
    while (e < source.size() &&
           (std::isalnum(static_cast<unsigned char>(source[e])) || source[e] == '_'))
      ++e;
    if (e > b) names.insert(source.substr(b, e - b));
  }
  return names;
}

std::set<std::string> kernel_names_of(cl_program program) {
  std::size_t n = 0;
  std::set<std::string> names;
  if (clGetProgramInfo(program, CL_PROGRAM_KERNEL_NAMES, 0, nullptr, &n) != CL_SUCCESS || n == 0)
    return names;
  std::string all(n, '\0');
  if (clGetProgramInfo(program, CL_PROGRAM_KERNEL_NAMES, n, all.data(), nullptr) != CL_SUCCESS)
    return names;
  std::size_t b = 0;
  while (b < all.size()) {
    std::size_t e = all.find_first_of(";", b);
    if (e == std::string::npos) e = all.size();
    std::string name = all.substr(b, e - b);
    while (!name.empty() && (name.back() == '\0' || name.back() == ' ')) name.pop_back();
    if (!name.empty()) names.insert(name);
    b = e + 1;
  }
  return names;
}

}  // namespace

ProgramHandle program_from_binary(cl_context context, cl_device_id device,
                                  const std::string& binary, const std::string& options,
                                  std::string* why) {
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(binary.data());
  const std::size_t size = binary.size();
  cl_int status = CL_SUCCESS, err = CL_SUCCESS;
  ProgramHandle program(
      clCreateProgramWithBinary(context, 1, &device, &size, &bytes, &status, &err));
  if (err != CL_SUCCESS || status != CL_SUCCESS || !program) {
    *why = std::string("the runtime refused it: clCreateProgramWithBinary ") +
           cl_error_name(err != CL_SUCCESS ? err : status);
    return {};
  }
  err = clBuildProgram(program.get(), 1, &device, options.c_str(), nullptr, nullptr);
  if (err != CL_SUCCESS) {
    *why = std::string("the runtime refused it: clBuildProgram ") + cl_error_name(err);
    const std::string log = build_log(program.get(), device);
    if (!log.empty()) *why += " (" + log.substr(0, 200) + ")";
    return {};
  }
  return program;
}

std::string program_binary(cl_program program) {
  cl_uint devices = 0;
  cl_check(clGetProgramInfo(program, CL_PROGRAM_NUM_DEVICES, sizeof devices, &devices, nullptr),
           "clGetProgramInfo", "CL_PROGRAM_NUM_DEVICES");
  if (devices != 1)
    throw OpenCLError("clGetProgramInfo", CL_INVALID_PROGRAM, "a program of one device expected");
  std::size_t size = 0;
  cl_check(clGetProgramInfo(program, CL_PROGRAM_BINARY_SIZES, sizeof size, &size, nullptr),
           "clGetProgramInfo", "CL_PROGRAM_BINARY_SIZES");
  std::string binary(size, '\0');
  unsigned char* out = reinterpret_cast<unsigned char*>(binary.data());
  cl_check(clGetProgramInfo(program, CL_PROGRAM_BINARIES, sizeof out, &out, nullptr),
           "clGetProgramInfo", "CL_PROGRAM_BINARIES");
  return binary;
}

ProgramHandle DeviceContext::load_cached_binary(const std::string& family,
                                                const std::string& identity,
                                                const std::string& options) {
  const std::string name = program_file_name(family, identity);
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::string& dir : program_cache_read_dirs()) {
    std::string why;
    const std::string contents = read_cache_file(dir, name, &why);
    std::string binary;
    if (!contents.empty()) binary = decode_program_file(contents, identity, &why);
    ProgramHandle p;
    if (!binary.empty())
      p = program_from_binary(context_.get(), info_.device, binary, options, &why);
    if (p) {
      // A binary that lacks a kernel of the source is not the program it claims to be.
      const std::set<std::string> want = kernel_names_in(embedded_source(family));
      const std::set<std::string> have = kernel_names_of(p.get());
      bool complete = true;
      for (const auto& k : want) complete = complete && have.count(k) > 0;
      if (complete) {
        char took[32];
        std::snprintf(took, sizeof took, " (%.3f s)",
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        kernel_cache_note("pointjet: kernel cache: " + family + " loaded from " + dir + "/" + name +
                          took);
        return p;
      }
      why = "it lacks kernels of " + family;
    }
    if (!why.empty())
      kernel_cache_note("pointjet: kernel cache: " + dir + "/" + name + " not used (" + why +
                        "); building " + family + " from source");
    else if (contents.empty() && other_program_files(dir, family, name) > 0)
      kernel_cache_note("pointjet: kernel cache: " + dir + " holds no " + family +
                        " binary for this device, driver, source and options (only stale or "
                        "foreign ones); building it from source");
  }
  return {};
}

ProgramHandle DeviceContext::program(const std::string& family, const std::string& options) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string key = family + "|" + options;
  auto it = programs_.find(key);
  if (it != programs_.end()) return it->second.program;
  // The shared device math is prepended, so that each family reads as one unit.
  const std::vector<std::string> sources = {embedded_source("common.cl"), embedded_source(family)};
  const std::string identity =
      program_identity(info_.device_name, info_.device_version, info_.driver_version,
                       info_.platform_version, sources, options);
  const auto t0 = std::chrono::steady_clock::now();
  ProgramHandle p;
  if (program_cache_reading()) p = load_cached_binary(family, identity, options);
  if (p) {
    ++binary_loads_;
  } else {
    p = build_program(context_.get(), info_.device, sources, options);
    ++builds_;
  }
  build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  programs_.emplace(key, Built{p, family, options, identity});
  return p;
}

std::vector<DeviceContext::ProgramFile> DeviceContext::program_files() const {
  std::vector<std::pair<std::string, Built>> programs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    programs.assign(programs_.begin(), programs_.end());
  }
  std::vector<ProgramFile> files;
  for (const auto& [key, b] : programs)
    files.push_back({b.family, b.options, program_file_name(b.family, b.identity),
                     encode_program_file(b.identity, program_binary(b.program.get()))});
  return files;
}

int DeviceContext::binary_loads() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return binary_loads_;
}

double DeviceContext::build_seconds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return build_seconds_;
}

int DeviceContext::builds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return builds_;
}

DeviceContext::Taken DeviceContext::take_buffer(const std::string& role, std::size_t min_bytes) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto range = pool_.equal_range(role);
    for (auto it = range.first; it != range.second; ++it) {
      if (it->second.bytes >= min_bytes) {
        Taken t{std::move(it->second.mem), it->second.bytes};
        pool_.erase(it);
        return t;
      }
    }
    // Too small: drop them, a bigger one replaces them.
    pool_.erase(range.first, range.second);
  }
  cl_int err = CL_SUCCESS;
  const std::size_t n = min_bytes == 0 ? 16 : min_bytes;
  MemHandle m(clCreateBuffer(context_.get(), CL_MEM_READ_WRITE, n, nullptr, &err));
  cl_check(err, "clCreateBuffer", role + ", " + std::to_string(n) + " bytes");
  return {std::move(m), n};
}

void DeviceContext::return_buffer(const std::string& role, MemHandle buffer, std::size_t bytes) {
  if (!buffer) return;
  std::lock_guard<std::mutex> lock(mutex_);
  pool_.emplace(role, Pooled{std::move(buffer), bytes});
}

}  // namespace pointjet::detail

namespace pointjet {

void release_opencl_caches() { detail::DeviceContext::release_all(); }

std::vector<KernelBinaryFile> opencl_program_binaries(const OpenCLOptions& options) {
  auto context = detail::DeviceContext::get(detail::select_device(options.device));
  std::vector<KernelBinaryFile> out;
  for (auto& f : context->program_files())
    out.push_back(
        {std::move(f.name), std::move(f.contents), std::move(f.family), std::move(f.options)});
  return out;
}

KernelBuildCounts opencl_build_counts(const OpenCLOptions& options) {
  auto context = detail::DeviceContext::get(detail::select_device(options.device));
  return {context->builds(), context->binary_loads(), context->build_seconds()};
}

}  // namespace pointjet
