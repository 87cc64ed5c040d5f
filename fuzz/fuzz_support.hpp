// Shared by the fuzz targets: what every successful read must satisfy.
#pragma once
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace pjfuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// A cloud that was read must be consistent, write in every format that holds all of it,
// and read back unchanged; anything else is a bug (trap = a crash libFuzzer reports).
inline void check_round_trip(const pointjet::Cloud& c) {
  using namespace pointjet;
  const std::size_t n = c.size();
  auto sized = [n](std::size_t s) { return s == 0 || s == n; };
  if (!sized(c.normals.size()) || !sized(c.k1.size()) || !sized(c.d1.size()) ||
      !sized(c.quality.size()))
    __builtin_trap();
  // The extras that come back: all but those named like a field the cloud writes (an
  // extra "ny" beside normals gives way to the field, by design: the writer's contract).
  std::vector<std::string> fields = {"x", "y", "z"};
  if (c.has_normals()) fields.insert(fields.end(), {"nx", "ny", "nz"});
  if (c.has_curvatures()) fields.insert(fields.end(), {"k1", "k2"});
  if (!c.quality.empty()) fields.push_back("quality");
  if (!c.d1.empty()) fields.insert(fields.end(), {"d1x", "d1y", "d1z"});
  std::vector<const ExtraProperty*> kept;
  for (const auto& e : c.extras)
    if (std::find(fields.begin(), fields.end(), e.name) == fields.end()) kept.push_back(&e);
  for (PlyEncoding enc : {PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii}) {
    WriteOptions o;
    o.format = FileFormat::Ply;
    o.ply_encoding = enc;
    o.principal_directions = true;
    std::ostringstream out;
    write_cloud(c, out, o);  // InputError here would escape: also a bug
    const Cloud r = read_cloud_from_buffer(out.str(), FileFormat::Ply, "round-trip");
    if (r.size() != n || r.extras.size() != kept.size() || r.normals.size() != c.normals.size())
      __builtin_trap();
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        if (!same(r.positions[i][k], c.positions[i][k])) __builtin_trap();
    for (std::size_t e = 0; e < kept.size(); ++e)
      for (std::size_t i = 0; i < n; ++i)
        if (!same(r.extras[e].values[i], kept[e]->values[i])) __builtin_trap();
  }
}

// A format that holds meshes and clouds (OFF, PLY): a mesh that reads must index only its
// own vertices; a cloud that reads must round-trip. Malformed input may only raise InputError.
inline int fuzz_mesh_and_cloud(std::string_view text, pointjet::FileFormat format,
                               const char* name) {
  try {
    const pointjet::Mesh m = pointjet::read_mesh_from_buffer(text, format, name);
    for (const auto& t : m.faces)
      for (pointjet::Index v : t)
        if (v < 0 || static_cast<std::size_t>(v) >= m.vertices.size()) __builtin_trap();
  } catch (const pointjet::InputError&) {
  }
  pointjet::Cloud cloud;
  try {
    cloud = pointjet::read_cloud_from_buffer(text, format, name);
  } catch (const pointjet::InputError&) {
    return 0;
  }
  check_round_trip(cloud);  // outside the try: an InputError from writing is a bug
  return 0;
}

}  // namespace pjfuzz
