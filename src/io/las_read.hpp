// Internal: what a streaming LAS reader needs from the in-core one (las_read.cpp): the
// header and VLRs parsed and checked as read_las checks them, and the position decoding,
// so that a streamed point is the in-core point bit for bit.
#pragma once
#include "io/las_layout.hpp"

#include <pointjet/types.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace pointjet {
class PointReader;
}

namespace pointjet::io_detail {

// Where a LAS file's point records are and how their positions are stored.
struct LasPoints {
  std::uint64_t count = 0;
  std::size_t at = 0;      // the first record's byte
  std::size_t record = 0;  // bytes per record
  Vec3 scale = Vec3::Ones(), offset = Vec3::Zero();
};

// The bytes of the file's start that read_las_head needs: the header and the VLRs, up to
// the offset to the points, from the file's first (up to) 100 bytes. Not checked here.
std::size_t las_head_bytes(std::string_view first, std::uint64_t file_size);
// Parses and checks the header and the VLRs (InputError as read_las), given the file's
// first las_head_bytes bytes (or more) and the whole file's size. The EVLRs after the
// points are not read (they hold no positions).
LasPoints read_las_head(std::string_view head, std::uint64_t file_size, const std::string& file);

// Axis a (0-2) of the record at `record`.
inline double las_position(const unsigned char* record, int a, const Vec3& scale,
                           const Vec3& offset) {
  return las_load(record + 4 * a, LasType::I32) * scale[a] + offset[a];
}

// Uncompressed LAS as a PointReader (tiles.hpp), in chunks (las_stream.cpp).
std::unique_ptr<PointReader> open_las_point_reader(const std::string& path);

}  // namespace pointjet::io_detail
