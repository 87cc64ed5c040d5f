// libFuzzer target: the Stanford .conf parser. Malformed input may only raise InputError;
// every pose read has a unit quaternion and finite numbers.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    for (const auto& s :
         pointjet::read_stanford_conf_from_buffer(pjfuzz::as_text(data, size), "fuzz.conf")) {
      if (!(std::abs(s.rotation.norm() - 1.0) < 1e-12) || !s.translation.allFinite() ||
          s.file.empty())
        __builtin_trap();
    }
  } catch (const pointjet::InputError&) {
  }
  return 0;
}
