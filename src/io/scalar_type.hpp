// Internal: the scalar types of PLY (and PCD) files, their names, sizes and byte codecs.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pointjet::io_detail {

enum class ScalarType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

// PLY names, both spellings: char/int8, uchar/uint8, short/int16, ushort/uint16,
// int/int32, uint/uint32, float/float32, double/float64. nullopt when unknown.
std::optional<ScalarType> scalar_type_from_ply_name(std::string_view name);
// The classic PLY name ("uchar", "float", ...), the one written to files and held in
// ExtraProperty::type.
const char* ply_name(ScalarType t);
std::size_t scalar_size(ScalarType t);
bool is_integer(ScalarType t);

// True when v is exactly representable in t (integers: integral and in range; float:
// any value, it rounds; NaN/Inf only in float types).
bool representable(ScalarType t, double v);

// A value read from text, rounded to what type t holds (floats to float); false when t
// cannot hold it (integers: not integral or out of range; float: beyond its range).
bool narrow_to(ScalarType t, double& v);

// Decodes one value stored at p (scalar_size(t) bytes) in the given byte order.
double decode_scalar(const unsigned char* p, ScalarType t, bool big_endian);
// Encodes v (already checked with representable, integers rounded) at p.
void encode_scalar(double v, ScalarType t, bool big_endian, unsigned char* p);

// Appends the shortest decimal that reads back as the same value of type t.
void append_decimal(std::string& out, double v, ScalarType t);

}  // namespace pointjet::io_detail
