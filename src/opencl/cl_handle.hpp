// Owning RAII wrappers for OpenCL objects (reference-counted by the runtime).
#pragma once
#include "opencl/cl_call.hpp"

#include <utility>

namespace pointjet::detail {

template <class T, cl_int (*Retain)(T), cl_int (*Release)(T)>
class ClHandle {
 public:
  ClHandle() = default;
  explicit ClHandle(T h) : h_(h) {}  // takes ownership
  ClHandle(const ClHandle& o) : h_(o.h_) {
    if (h_) Retain(h_);
  }
  ClHandle(ClHandle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  ClHandle& operator=(ClHandle o) noexcept {
    std::swap(h_, o.h_);
    return *this;
  }
  ~ClHandle() {
    if (h_) Release(h_);
  }
  T get() const { return h_; }
  explicit operator bool() const { return h_ != nullptr; }

 private:
  T h_ = nullptr;
};

using ContextHandle = ClHandle<cl_context, clRetainContext, clReleaseContext>;
using QueueHandle = ClHandle<cl_command_queue, clRetainCommandQueue, clReleaseCommandQueue>;
using ProgramHandle = ClHandle<cl_program, clRetainProgram, clReleaseProgram>;
using KernelHandle = ClHandle<cl_kernel, clRetainKernel, clReleaseKernel>;
using MemHandle = ClHandle<cl_mem, clRetainMemObject, clReleaseMemObject>;
using EventHandle = ClHandle<cl_event, clRetainEvent, clReleaseEvent>;

}  // namespace pointjet::detail
