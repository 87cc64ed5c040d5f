// LAS writing: the standard dimensions of the chosen point format come from the extras of
// the same names (las_read.cpp names them), the cloud's fields and the other extras
// become extra bytes (LASF_Spec 4). Positions are stored as 32-bit integers on a grid
// (scale, offset) chosen by choose_grid below.
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/las_layout.hpp"

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <ostream>

namespace pointjet::io_detail {
namespace {

constexpr double kIntMin = -2147483648.0, kIntMax = 2147483647.0;

double power_of_ten(int k) {
  double p = 1;
  for (int i = 0; i < std::abs(k); ++i) p *= 10;
  return k < 0 ? 1 / p : p;  // exact powers divided once: the nearest double to 10^k
}

bool grid_fits(const Points& pts, const Vec3& scale, const Vec3& offset) {
  for (const Vec3& p : pts)
    for (int a = 0; a < 3; ++a) {
      const double q = std::nearbyint((p[a] - offset[a]) / scale[a]);
      if (!(q >= kIntMin && q <= kIntMax)) return false;
    }
  return true;
}

// The grid positions are stored on. A cloud read from LAS keeps its file's scale, and its
// offset while the points fit 32 bits around it. Otherwise the offset is the middle of the
// bounding box rounded to whole units, and the scale one power of ten for all axes: at most
// 1e-4 of the spacing estimate (bounding-box diagonal / sqrt(n), a surface's spacing) and
// at most 1e-4 (0.1 mm in metres), unless the extent needs a coarser one to fit 32 bits.
// docs/cli.md (LAS) says the same.
void choose_grid(const Cloud& cloud, Vec3& scale, Vec3& offset) {
  const Points& pts = cloud.positions;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite())
      throw InputError("point " + std::to_string(i) +
                       " has a NaN or infinite coordinate: LAS cannot hold it");
    lo = i ? lo.cwiseMin(pts[i]) : pts[i];
    hi = i ? hi.cwiseMax(pts[i]) : pts[i];
  }
  Vec3 mid;
  for (int a = 0; a < 3; ++a) mid[a] = std::nearbyint(lo[a] / 2 + hi[a] / 2);
  if (cloud.las) {
    scale = cloud.las->scale;
    offset = cloud.las->offset;
    if (grid_fits(pts, scale, offset)) return;
    offset = mid;
    if (grid_fits(pts, scale, offset)) return;
  }
  offset = mid;
  const double spacing = (hi - lo).norm() / std::sqrt(std::max<double>(1, double(pts.size())));
  const double target = spacing > 0 ? std::min(1e-4, 1e-4 * spacing) : 1e-4;
  int k = static_cast<int>(std::floor(std::log10(target)));
  const double half =
      std::max((hi - offset).cwiseAbs().maxCoeff(), (lo - offset).cwiseAbs().maxCoeff());
  if (half > 0) k = std::max(k, static_cast<int>(std::ceil(std::log10(half / kIntMax))));
  for (; k <= 308; ++k) {
    scale = Vec3::Constant(power_of_ten(k));
    if (grid_fits(pts, scale, offset)) return;
  }
  throw InputError("the coordinates are too large for LAS's 32-bit grid");
}

// A column of values to write, and where it comes from.
struct Dim {
  std::string name;
  ScalarType type;  // the column's own type
  const double* data;
  std::size_t stride;
  double at(std::size_t i) const { return data[i * stride]; }
};

const char* description_of(const std::string& name) {
  static const std::map<std::string, const char*> known = {
      {"NormalX", "unit normal x"},
      {"NormalY", "unit normal y"},
      {"NormalZ", "unit normal z"},
      {"Curvature", "mean curvature (k1 + k2) / 2"},
      {"k1", "principal curvature k1 (1/length)"},
      {"k2", "principal curvature k2 <= k1"},
      {"quality", "pointjet jet quality in [0, 1]"},
      {"d1x", "principal direction of k1, x"},
      {"d1y", "principal direction of k1, y"},
      {"d1z", "principal direction of k1, z"}};
  auto it = known.find(name);
  return it == known.end() ? "" : it->second;
}

// The value a type keeps of v: what reading it back gives.
double kept(double v, ScalarType t) {
  if (t == ScalarType::Float32) return double(float(v));
  return is_integer(t) ? std::nearbyint(v) : v;
}

class Writer {
 public:
  Writer(const Cloud& cloud, const WriteOptions& options) : cloud_(cloud), options_(options) {}

  void write(std::ostream& out) {
    const auto cols = columns_for_writing(cloud_, options_.principal_directions,
                                          field_type(options_.precision, true, cloud_));
    n_ = cloud_.size();
    choose_grid(cloud_, scale_, offset_);
    split_columns(cols);
    choose_format();
    map_standard_dims();
    describe_extras();
    encode_points();
    put(out, header_and_vlrs());
    write_points(out);
    put(out, evlrs_);
  }

 private:
  const Dim* find(const std::string& name) const {
    for (const Dim& d : standard_)
      if (d.name == name) return &d;
    return nullptr;
  }
  bool any(const std::string& name, double above) const {
    const Dim* d = find(name);
    if (!d) return false;
    for (std::size_t i = 0; i < n_; ++i)
      if (d->at(i) > above) return true;
    return false;
  }

  void split_columns(const std::vector<ColumnView>& cols) {
    const bool normals = cloud_.has_normals(), curvatures = cloud_.has_curvatures();
    for (const ColumnView& c : cols) {
      std::string name = c.name;
      if (name == "x" || name == "y" || name == "z") continue;
      if (is_las_dimension(name)) {
        standard_.push_back({name, c.type, c.data, c.stride});
        continue;
      }
      // The PDAL names for the fields; an extra of such a name gives way to the field.
      if (normals && (name == "NormalX" || name == "NormalY" || name == "NormalZ")) continue;
      if (curvatures && name == "Curvature") continue;
      if (name == "nx" || name == "ny" || name == "nz")
        name = std::string("Normal") + char(name[1] - 32);
      extras_.push_back({name, c.type, c.data, c.stride});
      if (name == "NormalZ" && curvatures) {
        curvature_.resize(n_);
        for (std::size_t i = 0; i < n_; ++i) curvature_[i] = (cloud_.k1[i] + cloud_.k2[i]) / 2;
        extras_.push_back({"Curvature", c.type, curvature_.data(), 1});
      }
    }
  }

  // The origin's format when it holds every dimension present, else the smallest of the
  // same family (0-5 or 6-10) that does; clouds from elsewhere get LAS 1.4 format 6-10.
  void choose_format() {
    const bool gps = find("gps_time") != nullptr;
    const bool rgb = find("red") || find("green") || find("blue");
    const bool nir = find("nir") != nullptr;
    bool wave = false;
    for (const char* w : {"wavepacket_index", "wavepacket_offset", "wavepacket_size",
                          "return_point_wave_location", "x_t", "y_t", "z_t"})
      wave = wave || find(w);
    const bool extended = nir || any("overlap", 0) || any("scanner_channel", 0) ||
                          any("classification", 31) || any("return_number", 7) ||
                          any("number_of_returns", 7);
    auto holds = [&](int f) {
      return (!gps || las_has_gps(f)) && (!rgb || las_has_rgb(f)) && (!nir || las_has_nir(f)) &&
             (!wave || las_has_wave(f)) && (!extended || f >= 6);
    };
    const LasHeader* origin = cloud_.las ? &*cloud_.las : nullptr;
    int format = -1;
    if (origin && origin->point_format >= 0 && origin->point_format <= kLasMaxFormat &&
        holds(origin->point_format))
      format = origin->point_format;
    const bool legacy = origin && origin->point_format < 6 && !extended;
    for (int f = legacy ? 0 : 6; format < 0 && f <= kLasMaxFormat; ++f)
      if (holds(f)) format = f;
    format_ = format;
    minor_ = std::max(origin ? std::min(std::max(origin->version_minor, 0), 4) : 4,
                      las_min_version(format_));
    if (n_ > 0xffffffffull) minor_ = 4;
    // EVLRs need LAS 1.4, except the waveform record that 1.3 defines.
    if (origin)
      for (const LasVlr& v : origin->vlrs)
        if (v.extended) minor_ = std::max(minor_, is_waveform(v) ? 3 : 4);
  }

  static bool is_waveform(const LasVlr& v) {
    return v.user_id == "LASF_Spec" && v.record_id == 65535;
  }

  struct Slot {
    LasField field;
    const Dim* dim;  // null: the default value
    double factor = 1;
  };

  void map_standard_dims() {
    for (const LasField& f : las_fields(format_)) {
      Slot s{f, find(f.name)};
      const std::string name = f.name;
      // Legacy formats hold the scan angle in whole degrees, extended ones in 0.006 degrees.
      if (!s.dim && name == "scan_angle" && (s.dim = find("scan_angle_rank"))) s.factor = 1 / 0.006;
      if (!s.dim && name == "scan_angle_rank" && (s.dim = find("scan_angle"))) s.factor = 0.006;
      slots_.push_back(s);
    }
  }

  std::uint8_t default_of(const LasField& f) const {
    const std::string name = f.name;
    return name == "return_number" || name == "number_of_returns" ? 1 : 0;
  }

  double standard_value(const Slot& s, std::size_t i) const {
    if (!s.dim) return default_of(s.field);
    double v = s.dim->at(i) * s.factor;
    if (s.factor != 1)
      v = std::clamp(std::nearbyint(v), s.field.type == LasType::I8 ? -128.0 : -32768.0,
                     s.field.type == LasType::I8 ? 127.0 : 32767.0);
    const bool ok = s.field.bits > 0 ? std::isfinite(v) && std::nearbyint(v) >= 0 &&
                                           std::nearbyint(v) < double(1u << s.field.bits)
                                     : las_fits(v, s.field.type);
    if (!ok)
      throw InputError(std::string("'") + s.field.name + "' of point " + std::to_string(i) +
                       " is " + std::to_string(s.dim->at(i)) + ": LAS point format " +
                       std::to_string(format_) + " holds " +
                       (s.field.bits > 0 ? "0 to " + std::to_string((1u << s.field.bits) - 1)
                                         : std::string("values of its type")) +
                       " there");
    return v;
  }

  // Reuses the origin's descriptor of the same name (type, scale, offset, no-data) when
  // every value reads back from it as from the column's own type; else describes the
  // column's own type.
  void describe_extras() {
    std::map<std::string, LasExtraBytes> origin;
    if (cloud_.las)
      for (const LasVlr& v : cloud_.las->vlrs)
        if (v.user_id == "LASF_Spec" && v.record_id == 4) {
          std::vector<LasExtraBytes> parsed;
          std::string why;
          if (parse_extra_bytes(v.data, parsed, &why))
            for (auto& e : parsed)
              if (e.typed && e.count == 1) origin.emplace(e.name, e);
          break;
        }
    record_ = las_record_size(format_);
    for (Dim& d : extras_) {
      // A field the file held as double stays double unless a precision was asked for.
      auto it = origin.find(d.name);
      if (options_.precision == Precision::Auto && *description_of(d.name) && it != origin.end() &&
          it->second.type == LasType::F64 && !(it->second.options & 0x18))
        d.type = ScalarType::Float64;
    }
    for (const Dim& d : extras_) {
      if (d.name.size() > 32)
        throw InputError("the extra property " + d.name +
                         " has a name longer than the 32 bytes LAS extra bytes allow");
      LasExtraBytes e;
      auto it = origin.find(d.name);
      if (it != origin.end() && reads_back(d, it->second)) {
        e = it->second;
        e.options &= 0x19;  // no_data, scale, offset; min and max are not kept up to date
      } else {
        e.type = las_type_of(d.type);
        e.data_type = static_cast<std::uint8_t>(e.type);
        e.name = d.name;
        e.description = description_of(d.name);
      }
      record_ += las_size(e.type);
      descriptors_.push_back(e);
    }
    if (record_ > 0xffff)
      throw InputError("the point records would take " + std::to_string(record_) +
                       " bytes: LAS allows 65535 (too many extra properties)");
  }

  bool reads_back(const Dim& d, const LasExtraBytes& e) const {
    const double s = e.options & 8 ? e.scale[0] : 1, o = e.options & 16 ? e.offset[0] : 0;
    const bool scaled = (e.options & 0x18) != 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const double want = kept(d.at(i), d.type);
      double raw = scaled ? (want - o) / s : want;
      if (!las_fits(raw, e.type)) return false;
      raw = e.type == LasType::F32   ? double(float(raw))
            : e.type == LasType::F64 ? raw
                                     : std::nearbyint(raw);  // every integer type, 64-bit too
      const double got = scaled ? raw * s + o : raw;
      if (!(got == want || (std::isnan(got) && std::isnan(want)))) return false;
    }
    return true;
  }

  double extra_raw(std::size_t k, std::size_t i) const {
    const LasExtraBytes& e = descriptors_[k];
    const double v = kept(extras_[k].at(i), extras_[k].type);
    if (e.options & 0x18)
      return (v - (e.options & 16 ? e.offset[0] : 0)) / (e.options & 8 ? e.scale[0] : 1);
    if (!las_fits(v, e.type))
      throw InputError("extra property '" + extras_[k].name + "' of point " + std::to_string(i) +
                       " (" + std::to_string(v) + ") does not fit its type " +
                       ply_name(extras_[k].type));
    return v;
  }

  std::string header_and_vlrs() {
    std::vector<LasVlr> vlrs;
    const LasHeader* origin = cloud_.las ? &*cloud_.las : nullptr;
    if (origin)
      for (const LasVlr& v : origin->vlrs)
        if (!v.extended && !(v.user_id == "LASF_Spec" && v.record_id == 4)) vlrs.push_back(v);
    if (!descriptors_.empty()) {
      LasVlr eb{"LASF_Spec", 4, "extra bytes", "", false};
      for (const auto& d : descriptors_) eb.data += encode_extra_bytes(d);
      vlrs.push_back(eb);
    }
    const std::size_t header_size = minor_ >= 4   ? kLasHeader14
                                    : minor_ == 3 ? kLasHeader13
                                                  : kLasHeader12;
    std::size_t points_at = header_size;
    for (const LasVlr& v : vlrs) {
      if (v.data.size() > 0xffff)
        throw InputError("the VLR " + v.user_id + " " + std::to_string(v.record_id) +
                         " holds more than 65535 bytes");
      points_at += kVlrHeader + v.data.size();
    }
    if (points_at > 0xffffffffull) throw InputError("the LAS VLRs are too large");

    // EVLRs after the points; the 1.3 waveform record is one of them.
    std::uint64_t waveform_at = 0, evlr_at = 0, evlr_count = 0;
    const std::uint64_t points_end = points_at + std::uint64_t(n_) * record_;
    if (origin)
      for (const LasVlr& v : origin->vlrs) {
        if (!v.extended || (minor_ < 3) || (minor_ == 3 && !is_waveform(v))) continue;
        const std::uint64_t at = points_end + evlrs_.size();
        if (is_waveform(v) && !waveform_at) waveform_at = at;
        if (!evlr_count++) evlr_at = at;
        evlrs_ += vlr_header(v, true) + v.data;
      }

    std::string h(header_size, '\0');
    auto* p = reinterpret_cast<unsigned char*>(h.data());
    std::memcpy(p, "LASF", 4);
    std::uint16_t encoding = origin ? origin->global_encoding : (format_ >= 6 ? 16 : 0);
    if (!waveform_at) encoding &= static_cast<std::uint16_t>(~2u);
    if (origin) {
      store_u(origin->file_source_id, 2, p + las_at::file_source_id);
      std::memcpy(p + las_at::guid, origin->guid.data(), 16);
      store_u(origin->creation_day, 2, p + las_at::creation_day);
      store_u(origin->creation_year, 2, p + las_at::creation_year);
    }
    store_u(encoding, 2, p + las_at::global_encoding);
    p[las_at::version_major] = 1;
    p[las_at::version_minor] = static_cast<unsigned char>(minor_);
    text(origin && !origin->system_identifier.empty() ? origin->system_identifier : "PROCESSING",
         p + las_at::system_identifier);
    text("pointjet", p + las_at::generating_software);
    store_u(header_size, 2, p + las_at::header_size);
    store_u(points_at, 4, p + las_at::offset_to_points);
    store_u(vlrs.size(), 4, p + las_at::vlr_count);
    p[las_at::point_format] = static_cast<unsigned char>(format_);
    store_u(record_, 2, p + las_at::record_length);
    const bool legacy_counts = format_ < 6 && n_ <= 0xffffffffull;
    if (legacy_counts) {
      store_u(n_, 4, p + las_at::legacy_point_count);
      for (int r = 0; r < 5; ++r) store_u(by_return_[r], 4, p + las_at::legacy_by_return + 4 * r);
    }
    for (int a = 0; a < 3; ++a) {
      store_f64(scale_[a], p + las_at::scale + 8 * a);
      store_f64(offset_[a], p + las_at::offset + 8 * a);
      store_f64(n_ ? hi_[a] : 0, p + las_at::bounds + 16 * a);
      store_f64(n_ ? lo_[a] : 0, p + las_at::bounds + 16 * a + 8);
    }
    if (minor_ >= 3) store_u(waveform_at, 8, p + las_at::waveform_start);
    if (minor_ >= 4) {
      store_u(evlr_count ? evlr_at : 0, 8, p + las_at::evlr_start);
      store_u(evlr_count, 4, p + las_at::evlr_count);
      store_u(n_, 8, p + las_at::point_count);
      for (int r = 0; r < 15; ++r) store_u(by_return_[r], 8, p + las_at::by_return + 8 * r);
    }
    for (const LasVlr& v : vlrs) h += vlr_header(v, false) + v.data;
    return h;
  }

  static void text(const std::string& s, unsigned char* p) {
    std::memcpy(p, s.data(), std::min<std::size_t>(s.size(), 32));
  }

  static std::string vlr_header(const LasVlr& v, bool extended) {
    std::string h(extended ? kEvlrHeader : kVlrHeader, '\0');
    auto* p = reinterpret_cast<unsigned char*>(h.data());
    std::memcpy(p + 2, v.user_id.data(), std::min<std::size_t>(v.user_id.size(), 16));
    store_u(v.record_id, 2, p + 18);
    store_u(v.data.size(), extended ? 8 : 2, p + 20);
    const std::size_t d = extended ? 28 : 22;
    std::memcpy(p + d, v.description.data(), std::min<std::size_t>(v.description.size(), 32));
    return h;
  }

  void write_points(std::ostream& out) { put(out, records_); }

  // Every record, before the header: the header holds their bounds and counts by return.
  void encode_points() {
    records_.assign(n_ * record_, '\0');
    lo_ = Vec3::Constant(std::numeric_limits<double>::infinity());
    hi_ = Vec3::Constant(-std::numeric_limits<double>::infinity());
    const Dim* returns = find("return_number");
    for (std::size_t i = 0; i < n_; ++i) {
      auto* rec = reinterpret_cast<unsigned char*>(records_.data()) + i * record_;
      for (int a = 0; a < 3; ++a) {
        const double q = std::nearbyint((cloud_.positions[i][a] - offset_[a]) / scale_[a]);
        las_store(q, LasType::I32, rec + 4 * a);
        const double back = q * scale_[a] + offset_[a];
        lo_[a] = std::min(lo_[a], back);
        hi_[a] = std::max(hi_[a], back);
      }
      for (const Slot& s : slots_) {
        const double v = standard_value(s, i);
        if (s.field.bits > 0)
          rec[s.field.byte] |=
              static_cast<unsigned char>(static_cast<unsigned>(std::nearbyint(v)) << s.field.bit);
        else
          las_store(v, s.field.type, rec + s.field.byte);
      }
      std::size_t at = las_record_size(format_);
      for (std::size_t k = 0; k < extras_.size(); ++k) {
        las_store(extra_raw(k, i), descriptors_[k].type, rec + at);
        at += las_size(descriptors_[k].type);
      }
      const double r = returns ? std::nearbyint(returns->at(i)) : 1;
      if (r >= 1 && r <= 15) ++by_return_[static_cast<int>(r) - 1];
    }
  }

 private:
  const Cloud& cloud_;
  const WriteOptions& options_;
  std::size_t n_ = 0, record_ = 0;
  int format_ = 6, minor_ = 4;
  Vec3 scale_, offset_, lo_, hi_;
  std::vector<Dim> standard_, extras_;
  std::vector<double> curvature_;
  std::vector<Slot> slots_;
  std::vector<LasExtraBytes> descriptors_;
  std::uint64_t by_return_[15] = {};
  std::string records_, evlrs_;
};

}  // namespace

void write_las(const Cloud& cloud, std::ostream& out, const WriteOptions& options) {
  Writer(cloud, options).write(out);
}

}  // namespace pointjet::io_detail
