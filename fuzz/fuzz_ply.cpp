// libFuzzer target: the PLY reader. Malformed input may only raise InputError; what reads
// must round-trip (fuzz_support.hpp).
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pjfuzz::fuzz_mesh_and_cloud(pjfuzz::as_text(data, size), pointjet::FileFormat::Ply,
                                     "fuzz.ply");
}
