#include "io/scalar_type.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace pointjet::io_detail {
namespace {

struct TypeInfo {
  ScalarType type;
  const char* name;
  const char* alias;
  std::size_t size;
  double lo, hi;  // integer range; unused for floats
};

constexpr TypeInfo kTypes[] = {
    {ScalarType::Int8, "char", "int8", 1, -128.0, 127.0},
    {ScalarType::UInt8, "uchar", "uint8", 1, 0.0, 255.0},
    {ScalarType::Int16, "short", "int16", 2, -32768.0, 32767.0},
    {ScalarType::UInt16, "ushort", "uint16", 2, 0.0, 65535.0},
    {ScalarType::Int32, "int", "int32", 4, -2147483648.0, 2147483647.0},
    {ScalarType::UInt32, "uint", "uint32", 4, 0.0, 4294967295.0},
    {ScalarType::Float32, "float", "float32", 4, 0, 0},
    {ScalarType::Float64, "double", "float64", 8, 0, 0},
};

const TypeInfo& info(ScalarType t) { return kTypes[static_cast<int>(t)]; }

// Loads n bytes in file order into a native-order buffer.
void load(const unsigned char* p, std::size_t n, bool big_endian, unsigned char* out) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  constexpr bool host_big = true;
#else
  constexpr bool host_big = false;
#endif
  if (big_endian == host_big) {
    std::memcpy(out, p, n);
  } else {
    for (std::size_t i = 0; i < n; ++i) out[i] = p[n - 1 - i];
  }
}

template <class T>
T load_as(const unsigned char* p, bool big_endian) {
  unsigned char b[sizeof(T)];
  load(p, sizeof(T), big_endian, b);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
void store_as(T v, bool big_endian, unsigned char* p) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  load(b, sizeof(T), big_endian, p);  // the byte swap is its own inverse
}

}  // namespace

std::optional<ScalarType> scalar_type_from_ply_name(std::string_view name) {
  for (const auto& t : kTypes)
    if (name == t.name || name == t.alias) return t.type;
  return std::nullopt;
}

const char* ply_name(ScalarType t) { return info(t).name; }
std::size_t scalar_size(ScalarType t) { return info(t).size; }
bool is_integer(ScalarType t) { return t != ScalarType::Float32 && t != ScalarType::Float64; }

bool representable(ScalarType t, double v) {
  if (!is_integer(t)) return true;
  const auto& i = info(t);
  return std::isfinite(v) && v == std::floor(v) && v >= i.lo && v <= i.hi;
}

bool narrow_to(ScalarType t, double& v) {
  if (t == ScalarType::Float64) return true;
  if (t == ScalarType::Float32) {
    // 2^128 is where float rounding would overflow to infinity.
    if (std::isfinite(v) && std::abs(v) >= 3.4028236692093846e38) return false;
    v = static_cast<float>(v);
    return true;
  }
  return representable(t, v);
}

double decode_scalar(const unsigned char* p, ScalarType t, bool big_endian) {
  switch (t) {
    case ScalarType::Int8:
      return static_cast<std::int8_t>(p[0]);
    case ScalarType::UInt8:
      return p[0];
    case ScalarType::Int16:
      return load_as<std::int16_t>(p, big_endian);
    case ScalarType::UInt16:
      return load_as<std::uint16_t>(p, big_endian);
    case ScalarType::Int32:
      return load_as<std::int32_t>(p, big_endian);
    case ScalarType::UInt32:
      return load_as<std::uint32_t>(p, big_endian);
    case ScalarType::Float32:
      return load_as<float>(p, big_endian);
    case ScalarType::Float64:
      return load_as<double>(p, big_endian);
  }
  return 0;
}

void encode_scalar(double v, ScalarType t, bool big_endian, unsigned char* p) {
  switch (t) {
    case ScalarType::Int8:
      p[0] = static_cast<unsigned char>(static_cast<std::int8_t>(v));
      break;
    case ScalarType::UInt8:
      p[0] = static_cast<unsigned char>(v);
      break;
    case ScalarType::Int16:
      store_as(static_cast<std::int16_t>(v), big_endian, p);
      break;
    case ScalarType::UInt16:
      store_as(static_cast<std::uint16_t>(v), big_endian, p);
      break;
    case ScalarType::Int32:
      store_as(static_cast<std::int32_t>(v), big_endian, p);
      break;
    case ScalarType::UInt32:
      store_as(static_cast<std::uint32_t>(v), big_endian, p);
      break;
    case ScalarType::Float32:
      store_as(static_cast<float>(v), big_endian, p);
      break;
    case ScalarType::Float64:
      store_as(v, big_endian, p);
      break;
  }
}

void append_decimal(std::string& out, double v, ScalarType t) {
  char buf[64];
  std::to_chars_result r;
  if (is_integer(t))
    r = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(v));
  else if (t == ScalarType::Float32)
    r = std::to_chars(buf, buf + sizeof buf, static_cast<float>(v));
  else
    r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace pointjet::io_detail
