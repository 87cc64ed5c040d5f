// PLY writing: binary (either byte order) or ascii, the cloud's fields and extras as
// vertex properties, optionally a face element.
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/scalar_type.hpp"

#include <pointjet/errors.hpp>

#include <cmath>
#include <ostream>

namespace pointjet::io_detail {

void put(std::ostream& out, const std::string& bytes) {
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw InputError("writing failed (disk full or stream closed?)");
}

void check_face_indices(const std::vector<std::array<Index, 3>>& faces, std::size_t vertex_count,
                        const std::string& file) {
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (Index v : faces[i])
      if (v < 0 || static_cast<std::size_t>(v) >= vertex_count)
        throw InputError(file + ": face " + std::to_string(i) + " has vertex index " +
                         std::to_string(v) + " outside [0, " + std::to_string(vertex_count) + ")");
}

namespace {

// The value to store: integers rounded, and refused when the type cannot hold them.
double storable(const ColumnView& c, std::size_t i) {
  double v = c.data[i * c.stride];
  if (!is_integer(c.type)) return v;
  v = std::nearbyint(v);
  if (!representable(c.type, v))
    throw InputError("property '" + c.name + "' of point " + std::to_string(i) + " (" +
                     std::to_string(c.data[i * c.stride]) + ") does not fit its type " +
                     ply_name(c.type));
  return v;
}

}  // namespace

void write_ply(const Cloud& cloud, std::ostream& out, const WriteOptions& options,
               const std::vector<std::array<Index, 3>>* faces) {
  const auto cols = columns_for_writing(cloud, options.principal_directions,
                                        field_type(options.precision, false, cloud));
  if (faces) check_face_indices(*faces, cloud.size(), "mesh to write");
  const bool ascii = options.ply_encoding == PlyEncoding::Ascii;
  const bool big = options.ply_encoding == PlyEncoding::BinaryBigEndian;

  std::string buf = "ply\nformat ";
  buf += ascii ? "ascii" : big ? "binary_big_endian" : "binary_little_endian";
  buf += " 1.0\ncomment written by pointjet\nelement vertex " + std::to_string(cloud.size()) + "\n";
  for (const auto& c : cols)
    buf += "property " + std::string(ply_name(c.type)) + " " + c.name + "\n";
  if (faces)
    buf += "element face " + std::to_string(faces->size()) +
           "\nproperty list uchar int vertex_indices\n";
  buf += "end_header\n";

  constexpr std::size_t kChunk = 1 << 20;
  unsigned char bytes[8];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const double v = storable(cols[k], i);
      if (ascii) {
        if (k) buf += ' ';
        append_decimal(buf, v, cols[k].type);
      } else {
        encode_scalar(v, cols[k].type, big, bytes);
        buf.append(reinterpret_cast<const char*>(bytes), scalar_size(cols[k].type));
      }
    }
    if (ascii) buf += '\n';
    if (buf.size() > kChunk) {
      put(out, buf);
      buf.clear();
    }
  }
  if (faces) {
    for (const auto& f : *faces) {
      if (ascii) {
        buf += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
               std::to_string(f[2]) + "\n";
      } else {
        buf += '\3';
        for (Index v : f) {
          encode_scalar(v, ScalarType::Int32, big, bytes);
          buf.append(reinterpret_cast<const char*>(bytes), 4);
        }
      }
      if (buf.size() > kChunk) {
        put(out, buf);
        buf.clear();
      }
    }
  }
  put(out, buf);
}

}  // namespace pointjet::io_detail
