// The OpenCL C sources of kernels/*.cl, embedded at build time by
// cmake/EmbedKernelsScript.cmake (generated/pointjet_kernels.cpp defines the function).
#pragma once
#include <cstddef>

namespace pointjet::detail {

// Must match the struct written by the generator.
struct KernelSource {
  const char* name;  // file name, e.g. "jets.cl"
  const char* text;
};

// All embedded sources, sorted by name; *count receives how many.
const KernelSource* kernel_sources(std::size_t* count);

}  // namespace pointjet::detail
