#include "io/las_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace pointjet::io_detail {

std::size_t las_size(LasType t) {
  switch (t) {
    case LasType::U8:
    case LasType::I8:
      return 1;
    case LasType::U16:
    case LasType::I16:
      return 2;
    case LasType::U32:
    case LasType::I32:
    case LasType::F32:
      return 4;
    case LasType::U64:
    case LasType::I64:
    case LasType::F64:
      return 8;
  }
  return 0;
}

ScalarType las_scalar_type(LasType t) {
  switch (t) {
    case LasType::U8:
      return ScalarType::UInt8;
    case LasType::I8:
      return ScalarType::Int8;
    case LasType::U16:
      return ScalarType::UInt16;
    case LasType::I16:
      return ScalarType::Int16;
    case LasType::U32:
      return ScalarType::UInt32;
    case LasType::I32:
      return ScalarType::Int32;
    case LasType::F32:
      return ScalarType::Float32;
    case LasType::U64:
    case LasType::I64:
    case LasType::F64:
      return ScalarType::Float64;
  }
  return ScalarType::Float64;
}

LasType las_type_of(ScalarType t) {
  switch (t) {
    case ScalarType::UInt8:
      return LasType::U8;
    case ScalarType::Int8:
      return LasType::I8;
    case ScalarType::UInt16:
      return LasType::U16;
    case ScalarType::Int16:
      return LasType::I16;
    case ScalarType::UInt32:
      return LasType::U32;
    case ScalarType::Int32:
      return LasType::I32;
    case ScalarType::Float32:
      return LasType::F32;
    case ScalarType::Float64:
      return LasType::F64;
  }
  return LasType::F64;
}

std::uint64_t load_u(const unsigned char* p, std::size_t bytes) {
  std::uint64_t v = 0;
  for (std::size_t i = bytes; i-- > 0;) v = (v << 8) | p[i];
  return v;
}

void store_u(std::uint64_t v, std::size_t bytes, unsigned char* p) {
  for (std::size_t i = 0; i < bytes; ++i, v >>= 8) p[i] = static_cast<unsigned char>(v & 0xff);
}

double load_f64(const unsigned char* p) {
  const std::uint64_t u = load_u(p, 8);
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}

void store_f64(double v, unsigned char* p) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  store_u(u, 8, p);
}

namespace {
template <class T>
T sign_extend(std::uint64_t u) {
  return static_cast<T>(u);  // two's complement: the low bytes are the value
}
}  // namespace

double las_load(const unsigned char* p, LasType t) {
  const std::uint64_t u = load_u(p, las_size(t));
  switch (t) {
    case LasType::U8:
    case LasType::U16:
    case LasType::U32:
    case LasType::U64:
      return static_cast<double>(u);
    case LasType::I8:
      return sign_extend<std::int8_t>(u);
    case LasType::I16:
      return sign_extend<std::int16_t>(u);
    case LasType::I32:
      return sign_extend<std::int32_t>(u);
    case LasType::I64:
      return static_cast<double>(sign_extend<std::int64_t>(u));
    case LasType::F32: {
      const auto u32 = static_cast<std::uint32_t>(u);
      float f;
      std::memcpy(&f, &u32, 4);
      return f;
    }
    case LasType::F64:
      return load_f64(p);
  }
  return 0;
}

bool las_fits(double v, LasType t) {
  if (t == LasType::F64) return true;
  if (t == LasType::F32)
    return !std::isfinite(v) || std::abs(v) <= double(std::numeric_limits<float>::max());
  if (!std::isfinite(v)) return false;
  v = std::nearbyint(v);
  switch (t) {
    case LasType::U8:
      return v >= 0 && v <= 255;
    case LasType::I8:
      return v >= -128 && v <= 127;
    case LasType::U16:
      return v >= 0 && v <= 65535;
    case LasType::I16:
      return v >= -32768 && v <= 32767;
    case LasType::U32:
      return v >= 0 && v <= 4294967295.0;
    case LasType::I32:
      return v >= -2147483648.0 && v <= 2147483647.0;
    case LasType::U64:
      return v >= 0 && v <= 18446744073709551616.0;
    case LasType::I64:
      return v >= -9223372036854775808.0 && v <= 9223372036854775808.0;
    default:
      return true;
  }
}

void las_store(double v, LasType t, unsigned char* p) {
  if (t == LasType::F64) return store_f64(v, p);
  if (t == LasType::F32) {
    const float f = static_cast<float>(v);
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return store_u(u, 4, p);
  }
  v = std::nearbyint(v);
  std::uint64_t u;
  if (t == LasType::U64)
    u = v >= 18446744073709551615.0 ? ~std::uint64_t{0} : static_cast<std::uint64_t>(v);
  else if (t == LasType::I64 && v >= 9223372036854775807.0)
    u = static_cast<std::uint64_t>(INT64_MAX);
  else
    u = static_cast<std::uint64_t>(static_cast<std::int64_t>(v));
  store_u(u, las_size(t), p);
}

namespace {

using T = LasType;

// Formats 0-5: the 20 bytes every legacy record starts with.
std::vector<LasField> legacy_core() {
  return {{"intensity", T::U16, 12, 0, 0},
          {"return_number", T::U8, 14, 0, 3},
          {"number_of_returns", T::U8, 14, 3, 3},
          {"scan_direction_flag", T::U8, 14, 6, 1},
          {"edge_of_flight_line", T::U8, 14, 7, 1},
          {"classification", T::U8, 15, 0, 5},
          {"synthetic", T::U8, 15, 5, 1},
          {"key_point", T::U8, 15, 6, 1},
          {"withheld", T::U8, 15, 7, 1},
          {"scan_angle_rank", T::I8, 16, 0, 0},
          {"user_data", T::U8, 17, 0, 0},
          {"point_source_id", T::U16, 18, 0, 0}};
}

// Formats 6-10: the 30 bytes every extended record starts with.
std::vector<LasField> extended_core() {
  return {{"intensity", T::U16, 12, 0, 0},
          {"return_number", T::U8, 14, 0, 4},
          {"number_of_returns", T::U8, 14, 4, 4},
          {"synthetic", T::U8, 15, 0, 1},
          {"key_point", T::U8, 15, 1, 1},
          {"withheld", T::U8, 15, 2, 1},
          {"overlap", T::U8, 15, 3, 1},
          {"scanner_channel", T::U8, 15, 4, 2},
          {"scan_direction_flag", T::U8, 15, 6, 1},
          {"edge_of_flight_line", T::U8, 15, 7, 1},
          {"classification", T::U8, 16, 0, 0},
          {"user_data", T::U8, 17, 0, 0},
          {"scan_angle", T::I16, 18, 0, 0},
          {"point_source_id", T::U16, 20, 0, 0},
          {"gps_time", T::F64, 22, 0, 0}};
}

void add_gps(std::vector<LasField>& f, std::uint16_t at) {
  f.push_back({"gps_time", T::F64, at, 0, 0});
}

void add_rgb(std::vector<LasField>& f, std::uint16_t at) {
  f.push_back({"red", T::U16, at, 0, 0});
  f.push_back({"green", T::U16, static_cast<std::uint16_t>(at + 2), 0, 0});
  f.push_back({"blue", T::U16, static_cast<std::uint16_t>(at + 4), 0, 0});
}

void add_wave(std::vector<LasField>& f, std::uint16_t at) {
  auto a = [at](int d) { return static_cast<std::uint16_t>(at + d); };
  f.push_back({"wavepacket_index", T::U8, a(0), 0, 0});
  f.push_back({"wavepacket_offset", T::U64, a(1), 0, 0});
  f.push_back({"wavepacket_size", T::U32, a(9), 0, 0});
  f.push_back({"return_point_wave_location", T::F32, a(13), 0, 0});
  f.push_back({"x_t", T::F32, a(17), 0, 0});
  f.push_back({"y_t", T::F32, a(21), 0, 0});
  f.push_back({"z_t", T::F32, a(25), 0, 0});
}

std::vector<std::vector<LasField>> all_fields() {
  std::vector<std::vector<LasField>> f(kLasMaxFormat + 1);
  for (int i = 0; i <= 5; ++i) f[i] = legacy_core();
  add_gps(f[1], 20);
  add_rgb(f[2], 20);
  add_gps(f[3], 20);
  add_rgb(f[3], 28);
  add_gps(f[4], 20);
  add_wave(f[4], 28);
  add_gps(f[5], 20);
  add_rgb(f[5], 28);
  add_wave(f[5], 34);
  for (int i = 6; i <= 10; ++i) f[i] = extended_core();
  add_rgb(f[7], 30);
  add_rgb(f[8], 30);
  f[8].push_back({"nir", T::U16, 36, 0, 0});
  add_wave(f[9], 30);
  add_rgb(f[10], 30);
  f[10].push_back({"nir", T::U16, 36, 0, 0});
  add_wave(f[10], 38);
  return f;
}

}  // namespace

std::size_t las_record_size(int format) {
  static constexpr std::size_t sizes[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  return sizes[format];
}

const std::vector<LasField>& las_fields(int format) {
  static const std::vector<std::vector<LasField>> fields = all_fields();
  return fields[format];
}

int las_min_version(int format) { return format <= 3 ? 2 : format <= 5 ? 3 : 4; }
bool las_has_gps(int format) { return format != 0 && format != 2; }
bool las_has_rgb(int f) { return f == 2 || f == 3 || f == 5 || f == 7 || f == 8 || f == 10; }
bool las_has_nir(int f) { return f == 8 || f == 10; }
bool las_has_wave(int f) { return f == 4 || f == 5 || f == 9 || f == 10; }

bool is_las_dimension(std::string_view name) {
  for (int f : {5, 10})
    for (const LasField& d : las_fields(f))
      if (name == d.name) return true;
  return name == "scan_angle_rank" || name == "scan_angle";
}

std::string las_text(const unsigned char* p, std::size_t bytes) {
  std::size_t n = 0;
  while (n < bytes && p[n] != 0) ++n;
  return std::string(reinterpret_cast<const char*>(p), n);
}

bool parse_extra_bytes(std::string_view payload, std::vector<LasExtraBytes>& out,
                       std::string* why) {
  if (payload.size() % kExtraBytesDescriptor != 0) {
    *why = "its length " + std::to_string(payload.size()) + " is not a multiple of 192 bytes";
    return false;
  }
  const auto* p = reinterpret_cast<const unsigned char*>(payload.data());
  for (std::size_t at = 0; at < payload.size(); at += kExtraBytesDescriptor) {
    const unsigned char* d = p + at;
    LasExtraBytes e;
    e.data_type = d[2];
    e.options = d[3];
    e.name = las_text(d + 4, 32);
    std::memcpy(e.no_data, d + 40, 24);
    for (int c = 0; c < 3; ++c) {
      e.scale[c] = load_f64(d + 112 + 8 * c);
      e.offset[c] = load_f64(d + 136 + 8 * c);
    }
    e.description = las_text(d + 160, 32);
    const int t = e.data_type;
    if (t == 0) {
      e.bytes = e.options;  // undescribed bytes: options holds their number
    } else if (t <= 30) {
      e.typed = true;
      e.type = static_cast<LasType>((t - 1) % 10 + 1);
      e.count = (t - 1) / 10 + 1;
      e.bytes = las_size(e.type) * static_cast<std::size_t>(e.count);
    } else {
      *why = "descriptor " + std::to_string(at / kExtraBytesDescriptor) + " has data type " +
             std::to_string(t) + " (0 to 30 are defined)";
      return false;
    }
    out.push_back(std::move(e));
  }
  return true;
}

std::string encode_extra_bytes(const LasExtraBytes& e) {
  unsigned char d[kExtraBytesDescriptor] = {};
  d[2] = e.data_type;
  d[3] = e.options;
  std::memcpy(d + 4, e.name.data(), std::min<std::size_t>(e.name.size(), 32));
  std::memcpy(d + 40, e.no_data, 24);
  for (int c = 0; c < 3; ++c) {
    store_f64(e.options & 8 ? e.scale[c] : 0.0, d + 112 + 8 * c);
    store_f64(e.options & 16 ? e.offset[c] : 0.0, d + 136 + 8 * c);
  }
  std::memcpy(d + 160, e.description.data(), std::min<std::size_t>(e.description.size(), 32));
  return std::string(reinterpret_cast<const char*>(d), sizeof d);
}

}  // namespace pointjet::io_detail
