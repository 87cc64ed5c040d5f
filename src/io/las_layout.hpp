// Internal: the byte layout of LAS 1.0-1.4 (ASPRS LAS specification 1.4, revision 15): the header
// fields, the standard dimensions of point data record formats 0-10, the extra-bytes
// descriptors (LASF_Spec record 4) and little-endian codecs. Shared by las_read.cpp and
// las_write.cpp.
#pragma once
#include "io/scalar_type.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace pointjet::io_detail {

// Header sizes by version and the byte offsets of the fields both sides use.
constexpr std::size_t kLasHeader12 = 227, kLasHeader13 = 235, kLasHeader14 = 375;
constexpr std::size_t kVlrHeader = 54, kEvlrHeader = 60, kExtraBytesDescriptor = 192;
namespace las_at {
constexpr std::size_t file_source_id = 4, global_encoding = 6, guid = 8, version_major = 24,
                      version_minor = 25, system_identifier = 26, generating_software = 58,
                      creation_day = 90, creation_year = 92, header_size = 94,
                      offset_to_points = 96, vlr_count = 100, point_format = 104,
                      record_length = 105, legacy_point_count = 107, legacy_by_return = 111,
                      scale = 131, offset = 155, bounds = 179, waveform_start = 227,
                      evlr_start = 235, evlr_count = 243, point_count = 247, by_return = 255;
}  // namespace las_at

// The stored types; the numbers are the extra-bytes data_type codes 1-10.
enum class LasType : std::uint8_t { U8 = 1, I8, U16, I16, U32, I32, U64, I64, F32, F64 };
std::size_t las_size(LasType t);
// The type a value of t is held as in a Column / ExtraProperty (64-bit integers: double,
// exact up to 2^53).
ScalarType las_scalar_type(LasType t);
// The stored type of an extra of this scalar type.
LasType las_type_of(ScalarType t);

double las_load(const unsigned char* p, LasType t);
// Stores v (integers rounded to nearest; the caller checked las_fits) at p.
void las_store(double v, LasType t, unsigned char* p);
// True when v, rounded for integer types, is in range of t (64-bit integers: the value
// 2^64 or 2^63 a double makes of the largest integer counts as fitting). NaN and infinity
// only in float types.
bool las_fits(double v, LasType t);

std::uint64_t load_u(const unsigned char* p, std::size_t bytes);
void store_u(std::uint64_t v, std::size_t bytes, unsigned char* p);
double load_f64(const unsigned char* p);
void store_f64(double v, unsigned char* p);

// One standard dimension of a point record: a whole value of `type` at `byte`, or, when
// bits > 0, the bits [bit, bit + bits) of the byte at `byte`.
struct LasField {
  const char* name;
  LasType type;
  std::uint16_t byte;
  std::uint8_t bit, bits;
};

constexpr int kLasMaxFormat = 10;
std::size_t las_record_size(int format);
const std::vector<LasField>& las_fields(int format);
// The smallest LAS 1.x minor version that defines the format (2, 3 or 4).
int las_min_version(int format);
bool las_has_gps(int format);
bool las_has_rgb(int format);
bool las_has_nir(int format);
bool las_has_wave(int format);
// True when some format has a standard dimension of this name.
bool is_las_dimension(std::string_view name);

// One extra-bytes descriptor, decoded. Types 11-30 (deprecated arrays) are split into
// `count` components by the reader; type 0 is `options` undescribed bytes.
struct LasExtraBytes {
  std::uint8_t data_type = 0;
  std::uint8_t options = 0;  // bit 0 no_data, 1 min, 2 max, 3 scale, 4 offset
  std::string name;
  std::string description;
  unsigned char no_data[24] = {};
  double scale[3] = {1, 1, 1};
  double offset[3] = {0, 0, 0};
  // Derived from data_type: the stored type of one component (none for type 0), the
  // components and the bytes the descriptor takes in a record.
  bool typed = false;
  LasType type = LasType::U8;
  int count = 1;
  std::size_t bytes = 0;
};
// Decodes the payload of a LASF_Spec 4 record; false (with *why) when malformed.
bool parse_extra_bytes(std::string_view payload, std::vector<LasExtraBytes>& out, std::string* why);
// A descriptor of one scalar (types 1-10) as 192 bytes.
std::string encode_extra_bytes(const LasExtraBytes& d);

// A fixed-size text field as written (up to the first NUL).
std::string las_text(const unsigned char* p, std::size_t bytes);

}  // namespace pointjet::io_detail
