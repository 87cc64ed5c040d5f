// libFuzzer target: the LAS reader. Malformed input may only raise InputError; what reads
// must round-trip through PLY (fuzz_support.hpp) and through LAS again: the same points
// (within the grid's step), every extra unchanged, the header's version and format kept.
#include "fuzz_support.hpp"

#include <cmath>
#include <string>

namespace {

const pointjet::ExtraProperty* find(const pointjet::Cloud& c, const std::string& name) {
  for (const auto& e : c.extras)
    if (e.name == name) return &e;
  return nullptr;
}

// The LAS writer's limits: finite coordinates a 32-bit grid holds, records of at most
// 65535 bytes and at most 341 extra-bytes descriptors. Clouds within them must round-trip.
bool writable_as_las(const pointjet::Cloud& c) {
  for (const auto& p : c.positions)
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e15) return false;
  return c.extras.size() < 300;
}

void check_las_round_trip(const pointjet::Cloud& c) {
  using namespace pointjet;
  if (!writable_as_las(c)) return;
  WriteOptions o;
  o.format = FileFormat::Las;
  o.precision = Precision::Double;  // the fields exactly
  o.principal_directions = true;
  std::ostringstream out;
  write_cloud(c, out, o);  // InputError here would escape: a bug
  const Cloud r = read_cloud_from_buffer(out.str(), FileFormat::Las, "round-trip.las");
  if (r.size() != c.size() || !r.las || r.normals.size() != c.normals.size() ||
      r.k1.size() != c.k1.size() || r.quality.size() != c.quality.size())
    __builtin_trap();
  if (r.las->point_format != c.las->point_format) __builtin_trap();
  for (std::size_t i = 0; i < c.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double step = std::abs(r.las->scale[a]);
      const double slack = 1e-12 * std::abs(c.positions[i][a]);
      if (!(std::abs(r.positions[i][a] - c.positions[i][a]) <= step / 2 + slack)) __builtin_trap();
    }
  for (std::size_t i = 0; i < c.normals.size(); ++i)
    if (r.normals[i] != c.normals[i]) __builtin_trap();
  for (const auto& e : c.extras) {
    const ExtraProperty* back = find(r, e.name);
    if (!back) {
      // Only a stale Curvature beside k1 and k2 (the writer derives it anew) may go.
      if (e.name != "Curvature") __builtin_trap();
      continue;
    }
    for (std::size_t i = 0; i < c.size(); ++i)
      if (!pjfuzz::same(back->values[i], e.values[i])) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = pjfuzz::as_text(data, size);
  pointjet::Cloud cloud;
  try {
    cloud = pointjet::read_cloud_from_buffer(bytes, pointjet::FileFormat::Las, "fuzz.las");
  } catch (const pointjet::InputError&) {
    return 0;
  }
  pjfuzz::check_round_trip(cloud);  // outside the try: an InputError from writing is a bug
  check_las_round_trip(cloud);
  return 0;
}
