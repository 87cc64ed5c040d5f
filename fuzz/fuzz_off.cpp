// libFuzzer target: the OFF reader. Malformed input may only raise InputError; what reads
// must round-trip (fuzz_support.hpp).
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pjfuzz::as_text(data, size);
  try {
    const pointjet::Mesh m = pointjet::read_mesh_from_buffer(text, pointjet::FileFormat::Off, "fuzz.off");
    for (const auto& t : m.faces)
      for (pointjet::Index v : t)
        if (v < 0 || static_cast<std::size_t>(v) >= m.vertices.size()) __builtin_trap();
  } catch (const pointjet::InputError&) {
  }
  pointjet::Cloud cloud;
  try {
    cloud = pointjet::read_cloud_from_buffer(text, pointjet::FileFormat::Off, "fuzz.off");
  } catch (const pointjet::InputError&) {
    return 0;
  }
  pjfuzz::check_round_trip(cloud);  // outside the try: an InputError from writing is a bug
  return 0;
}
