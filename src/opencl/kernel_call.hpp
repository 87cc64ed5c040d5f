// Setting a kernel's arguments and enqueuing it over n work-items, padded as PoCL likes.
#pragma once
#include "opencl/cl_handle.hpp"
#include "opencl/device_buffer.hpp"
#include "opencl/device_context.hpp"

#include <algorithm>
#include <string>

namespace pointjet::detail {

// The kernel `name` of a built program (one cl_kernel per backend: setting arguments
// is not thread-safe, the program is shared).
inline KernelHandle make_kernel(const ProgramHandle& program, const char* name) {
  cl_int err = CL_SUCCESS;
  KernelHandle k(clCreateKernel(program.get(), name, &err));
  cl_check(err, "clCreateKernel", name);
  return k;
}

class KernelCall {
 public:
  KernelCall(const KernelHandle& kernel, const char* name) : kernel_(kernel.get()), name_(name) {}

  KernelCall& arg(const DeviceBuffer& b) {
    cl_mem m = b.get();
    return set(sizeof(cl_mem), &m);
  }
  KernelCall& arg(int v) { return set(sizeof(v), &v); }
  KernelCall& arg(float v) { return set(sizeof(v), &v); }

  // Global size padded to a multiple of the work-group size (kernels guard with
  // `if (i >= n) return;`), 64 unless given. Always an explicit one: PoCL compiles a
  // kernel for each work-group size on first use, and left to choose it picks one per
  // global size, so every new cloud size cost a compile (0.1-0.2 s per kernel).
  // Kernels with large private state pass a small size: PoCL may keep every work-item's
  // private arrays of a group on its stack at once.
  void enqueue(cl_command_queue queue, std::size_t n, std::size_t local = 64) {
    if (n == 0) return;
    const std::size_t global = (n + local - 1) / local * local;
    cl_check(
        clEnqueueNDRangeKernel(queue, kernel_, 1, nullptr, &global, &local, 0, nullptr, nullptr),
        "clEnqueueNDRangeKernel", name_);
  }

  // A lane kernel (PJ_W points per work-item, kernels/common.cl) over `rows` points. The
  // work-group is small on a CPU: each work-item holds private arrays of PJ_KMAX x PJ_W values
  // (1888 work-items, PoCL's own choice, overflowed its worker's stack), so a group holds
  // 64 lanes in all: at k = 1000 with 8 lanes, 16 work-items overflowed PoCL's 8 MB stack
  // in pj_noise_samples. A GPU wants full warps.
  void enqueue_lanes(cl_command_queue queue, std::size_t rows, int lanes_per_item,
                     const DeviceInfo& device) {
    const std::size_t lanes = std::size_t(lanes_per_item);
    const std::size_t cpu_group = std::max<std::size_t>(1, 64 / lanes);
    enqueue(queue, (rows + lanes - 1) / lanes, (device.type & CL_DEVICE_TYPE_CPU) ? cpu_group : 64);
  }

 private:
  KernelCall& set(std::size_t size, const void* value) {
    cl_check(clSetKernelArg(kernel_, index_, size, value), "clSetKernelArg",
             std::string(name_) + " argument " + std::to_string(index_));
    ++index_;
    return *this;
  }
  cl_kernel kernel_;
  const char* name_;
  cl_uint index_ = 0;
};

}  // namespace pointjet::detail
