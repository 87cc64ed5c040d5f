// Internal: the header of a PLY file.
#pragma once
#include "io/scalar_type.hpp"

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pointjet::io_detail {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  ScalarType type;  // the value type (of the items, for a list)
  bool is_list = false;
  ScalarType count_type = ScalarType::UInt8;  // lists only
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::vector<std::string> comments;  // `comment` and `obj_info` lines, as written
  std::size_t data_offset = 0;        // first byte after end_header's newline
  std::size_t header_lines = 0;       // lines up to and including end_header
};

// Parses and checks the header; throws InputError naming `file` and the line.
PlyHeader parse_ply_header(std::string_view data, const std::string& file);

}  // namespace pointjet::io_detail
