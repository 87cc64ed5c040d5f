// A device buffer that grows on demand and goes back to its device's pool when the
// backend that held it is destroyed, so that passes and presets reuse allocations.
#pragma once
#include "opencl/device_context.hpp"

#include <memory>
#include <string>
#include <utility>

namespace pointjet::detail {

class DeviceBuffer {
 public:
  DeviceBuffer(std::shared_ptr<DeviceContext> device, std::string role)
      : device_(std::move(device)), role_(std::move(role)) {}
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  ~DeviceBuffer() { device_->return_buffer(role_, std::move(mem_), bytes_); }

  // At least `bytes` of storage; contents are lost when it has to grow.
  void reserve(std::size_t bytes) {
    if (mem_ && bytes_ >= bytes) return;
    device_->return_buffer(role_, std::move(mem_), bytes_);
    DeviceContext::Taken t = device_->take_buffer(role_, bytes);
    mem_ = std::move(t.mem);
    bytes_ = t.bytes;
  }
  // Frees the storage now (not into the pool: on a CPU device it is host memory that
  // the process's peak size counts); the next reserve allocates again.
  void release() {
    mem_ = MemHandle();
    bytes_ = 0;
  }
  // Exchanges the storage (not the roles) of two buffers: a stage can write into storage
  // another buffer no longer needs.
  void swap_storage(DeviceBuffer& other) noexcept {
    std::swap(mem_, other.mem_);
    std::swap(bytes_, other.bytes_);
  }
  cl_mem get() const { return mem_.get(); }
  std::size_t bytes() const { return bytes_; }
  const std::string& role() const { return role_; }

  void write(const void* data, std::size_t bytes, std::size_t offset = 0) {
    if (bytes == 0) return;
    cl_check(clEnqueueWriteBuffer(device_->queue(), mem_.get(), CL_TRUE, offset, bytes, data, 0,
                                  nullptr, nullptr),
             "clEnqueueWriteBuffer", role_);
  }
  void read(void* data, std::size_t bytes, std::size_t offset = 0) const {
    if (bytes == 0) return;
    cl_check(clEnqueueReadBuffer(device_->queue(), mem_.get(), CL_TRUE, offset, bytes, data, 0,
                                 nullptr, nullptr),
             "clEnqueueReadBuffer", role_);
  }
  void fill_zero(std::size_t bytes) {
    if (bytes == 0) return;
    const cl_int zero = 0;
    cl_check(clEnqueueFillBuffer(device_->queue(), mem_.get(), &zero, sizeof(zero), 0, bytes, 0,
                                 nullptr, nullptr),
             "clEnqueueFillBuffer", role_);
  }

 private:
  std::shared_ptr<DeviceContext> device_;
  std::string role_;
  MemHandle mem_;
  std::size_t bytes_ = 0;
};

}  // namespace pointjet::detail
