// LAS reading: versions 1.0-1.4, point data record formats 0-10. Every standard dimension
// becomes an extra of the cloud (named as laspy names them), every extra-bytes dimension
// too (NormalX NormalY NormalZ become the normals, k1 k2 quality the fields), and the
// header with its VLRs is kept in Cloud::las for the writer.
#include "io/las_read.hpp"
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/las_layout.hpp"
#include "io/text_scan.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

namespace pointjet::io_detail {

void fail_laz(const std::string& file) {
  fail(file,
       "LAZ (compressed LAS) is read and written by pointjet's Python package only: "
       "pointjet.read / pointjet.write with laspy and lazrs installed (pip install laspy "
       "lazrs); the C++ library and the command line read and write uncompressed .las");
}

namespace {

// Where one column's values are in a record.
struct Source {
  LasType type;
  std::size_t byte;
  int bit = 0, bits = 0;
  bool scaled = false;
  double scale = 1, offset = 0;
};

// A dimension name usable as a PLY property and in messages: no blanks or control bytes.
std::string clean_name(std::string name, std::size_t index) {
  for (char& c : name)
    if (static_cast<unsigned char>(c) <= ' ' || static_cast<unsigned char>(c) >= 0x7f) c = '_';
  if (name.empty()) name = "extra_" + std::to_string(index);
  // An extra named like a standard dimension would become that dimension when written.
  if (is_las_dimension(name) || name == "x" || name == "y" || name == "z") return name + "_extra";
  if (name == "NormalX") return "nx";
  if (name == "NormalY") return "ny";
  if (name == "NormalZ") return "nz";
  return name;
}

// `data` is the whole file (read) or its start up to the points at least (head), of a
// file of `file_size` bytes: the header's bounds are checked against file_size; the
// EVLRs, after the points, are read by read() only, from the whole file.
class Reader {
 public:
  Reader(std::string_view data, std::uint64_t file_size, const std::string& file)
      : data_(data),
        p_(reinterpret_cast<const unsigned char*>(data.data())),
        size_(file_size),
        file_(file) {}

  Cloud read() {
    read_header();
    read_vlrs();
    read_evlrs();
    add_columns();
    decode_points();
    Cloud cloud = cloud_from_columns(std::move(cols_), file_);
    cloud.las = std::move(h_);
    return cloud;
  }

  // The checks of read() up to the points (the columns included: a file read() refuses
  // for its extra bytes is refused here too).
  LasPoints head() {
    read_header();
    read_vlrs();
    add_columns();
    LasPoints l;
    l.count = count_;
    l.at = points_at_;
    l.record = record_;
    l.scale = h_.scale;
    l.offset = h_.offset;
    return l;
  }

 private:
  std::uint64_t u(std::size_t at, std::size_t bytes) const { return load_u(p_ + at, bytes); }
  [[noreturn]] void error(std::size_t at, const std::string& what) const {
    fail_at_byte(file_, at, what);
  }
  std::string size_text() const { return std::to_string(size_); }

  void read_header() {
    if (size_ < 4 || data_.substr(0, 4) != "LASF")
      fail(file_, "not a LAS file (it does not start with \"LASF\")");
    if (size_ < kLasHeader12)
      error(size_, "truncated: a LAS header takes at least 227 bytes, the file has " + size_text());
    const int major = p_[las_at::version_major], minor = p_[las_at::version_minor];
    if (major != 1 || minor > 4)
      error(las_at::version_major, "LAS version " + std::to_string(major) + "." +
                                       std::to_string(minor) + " is not supported (1.0 to 1.4)");
    h_.version_minor = minor;
    header_size_ = u(las_at::header_size, 2);
    const std::size_t need = minor >= 4 ? kLasHeader14 : minor == 3 ? kLasHeader13 : kLasHeader12;
    if (header_size_ < need)
      error(las_at::header_size, "the header size " + std::to_string(header_size_) +
                                     " is below the " + std::to_string(need) + " bytes of LAS 1." +
                                     std::to_string(minor));
    if (header_size_ > size_)
      error(size_, "truncated: the header takes " + std::to_string(header_size_) +
                       " bytes, the file has " + size_text());
    points_at_ = u(las_at::offset_to_points, 4);
    if (points_at_ < header_size_)
      error(las_at::offset_to_points, "the points start at byte " + std::to_string(points_at_) +
                                          ", inside the " + std::to_string(header_size_) +
                                          "-byte header");
    if (points_at_ > size_)
      error(size_, "truncated: the points start at byte " + std::to_string(points_at_) +
                       ", the file has " + size_text() + " bytes");
    const unsigned format = p_[las_at::point_format];
    if (format & 0xc0) fail_laz(file_);  // LASzip marks compressed data in the top bits
    if (format > kLasMaxFormat)
      error(las_at::point_format,
            "point data record format " + std::to_string(format) + " is not defined (0 to 10)");
    h_.point_format = static_cast<int>(format);
    record_ = u(las_at::record_length, 2);
    base_ = las_record_size(h_.point_format);
    if (record_ < base_)
      error(las_at::record_length, "point records of " + std::to_string(record_) +
                                       " bytes are shorter than the " + std::to_string(base_) +
                                       " bytes of format " + std::to_string(format));
    count_ = u(las_at::legacy_point_count, 4);
    if (minor >= 4) {
      const std::uint64_t n64 = u(las_at::point_count, 8);
      if (n64 != 0 && count_ != 0 && count_ != n64)
        error(las_at::legacy_point_count, "the legacy point count " + std::to_string(count_) +
                                              " disagrees with the 64-bit count " +
                                              std::to_string(n64));
      if (n64 != 0) count_ = n64;
    }
    const std::uint64_t room = (size_ - points_at_) / record_;
    if (count_ > room)
      error(size_, "truncated: the header says " + std::to_string(count_) + " points of " +
                       std::to_string(record_) + " bytes from byte " + std::to_string(points_at_) +
                       ", the file holds " + std::to_string(room));
    for (int a = 0; a < 3; ++a) {
      const char axis = static_cast<char>('x' + a);
      const double s = load_f64(p_ + las_at::scale + 8 * a);
      const double o = load_f64(p_ + las_at::offset + 8 * a);
      if (!std::isfinite(s) || s == 0)
        error(las_at::scale + 8 * a, std::string("the ") + axis + " scale factor is " +
                                         std::to_string(s) + " (it must be finite and non-zero)");
      if (!std::isfinite(o))
        error(las_at::offset + 8 * a, std::string("the ") + axis + " offset is not finite");
      h_.scale[a] = s;
      h_.offset[a] = o;
    }
    h_.file_source_id = static_cast<std::uint16_t>(u(las_at::file_source_id, 2));
    h_.global_encoding = static_cast<std::uint16_t>(u(las_at::global_encoding, 2));
    std::memcpy(h_.guid.data(), p_ + las_at::guid, 16);
    h_.system_identifier = las_text(p_ + las_at::system_identifier, 32);
    h_.creation_day = static_cast<std::uint16_t>(u(las_at::creation_day, 2));
    h_.creation_year = static_cast<std::uint16_t>(u(las_at::creation_year, 2));
  }

  void read_vlrs() {
    const std::uint64_t n = u(las_at::vlr_count, 4);
    std::size_t at = header_size_;
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::string which = "VLR " + std::to_string(i + 1) + " of " + std::to_string(n);
      if (points_at_ - at < kVlrHeader)
        error(at, which + ": its header runs past the start of the points (byte " +
                      std::to_string(points_at_) + ")");
      LasVlr v;
      v.user_id = las_text(p_ + at + 2, 16);
      v.record_id = static_cast<std::uint16_t>(u(at + 18, 2));
      const std::size_t length = u(at + 20, 2);
      v.description = las_text(p_ + at + 22, 32);
      at += kVlrHeader;
      if (points_at_ - at < length)
        error(at, which + " (" + v.user_id + " " + std::to_string(v.record_id) + ") of " +
                      std::to_string(length) + " bytes runs past the start of the points");
      v.data.assign(data_.substr(at, length));
      at += length;
      h_.vlrs.push_back(std::move(v));
    }
  }

  // One EVLR at `at` (LAS 1.3's waveform record has the same layout).
  std::size_t read_evlr(std::size_t at, const std::string& which) {
    if (data_.size() - at < kEvlrHeader)
      error(at, "truncated: " + which + " has no room for its 60-byte header");
    LasVlr v;
    v.extended = true;
    v.user_id = las_text(p_ + at + 2, 16);
    v.record_id = static_cast<std::uint16_t>(u(at + 18, 2));
    const std::uint64_t length = u(at + 20, 8);
    v.description = las_text(p_ + at + 28, 32);
    at += kEvlrHeader;
    if (data_.size() - at < length)
      error(at, "truncated: " + which + " (" + v.user_id + " " + std::to_string(v.record_id) +
                    ") of " + std::to_string(length) + " bytes runs past the end of the file");
    v.data.assign(data_.substr(at, static_cast<std::size_t>(length)));
    h_.vlrs.push_back(std::move(v));
    return at + static_cast<std::size_t>(length);
  }

  void read_evlrs() {
    const std::uint64_t points_end = points_at_ + count_ * record_;
    if (h_.version_minor >= 4) {
      const std::uint64_t start = u(las_at::evlr_start, 8), n = u(las_at::evlr_count, 4);
      if (n == 0) return;
      if (start < points_end || start > data_.size())
        error(las_at::evlr_start, "the EVLRs start at byte " + std::to_string(start) +
                                      ", outside the bytes after the points (" +
                                      std::to_string(points_end) + " to " + size_text() + ")");
      std::size_t at = static_cast<std::size_t>(start);
      for (std::uint64_t i = 0; i < n; ++i)
        at = read_evlr(at, "EVLR " + std::to_string(i + 1) + " of " + std::to_string(n));
    } else if (h_.version_minor == 3 && (h_.global_encoding & 2)) {
      const std::uint64_t start = u(las_at::waveform_start, 8);
      if (start == 0) return;
      if (start < points_end || start > data_.size())
        error(las_at::waveform_start, "the waveform data starts at byte " + std::to_string(start) +
                                          ", outside the bytes after the points");
      read_evlr(static_cast<std::size_t>(start), "the waveform data record");
    }
  }

  void add(std::string name, ScalarType type, Source s) {
    if (!names_.insert(name).second)
      fail(file_, "two point dimensions are named " + quote_token(name));
    cols_.push_back({std::move(name), type, {}});
    src_.push_back(s);
  }

  void add_columns() {
    for (const char* axis : {"x", "y", "z"}) add(axis, ScalarType::Float64, {LasType::I32, 0});
    for (const LasField& f : las_fields(h_.point_format))
      add(f.name, las_scalar_type(f.type), {f.type, f.byte, f.bit, f.bits});
    std::vector<LasExtraBytes> extra;
    for (const LasVlr& v : h_.vlrs)
      if (v.user_id == "LASF_Spec" && v.record_id == 4) {
        std::string why;
        if (!parse_extra_bytes(v.data, extra, &why))
          fail(file_, "the extra-bytes record (LASF_Spec 4) is malformed: " + why);
        break;
      }
    std::size_t at = base_;
    for (std::size_t i = 0; i < extra.size(); ++i) {
      const LasExtraBytes& e = extra[i];
      if (e.bytes > record_ - at)
        fail(file_, "the extra-bytes descriptors need more than the " +
                        std::to_string(record_ - base_) + " bytes the records hold beyond format " +
                        std::to_string(h_.point_format) + "'s " + std::to_string(base_));
      const std::string name = clean_name(e.name, i);
      // Components of arrays (deprecated types) and of undescribed bytes: name[k], within
      // the 32 bytes a writer may use.
      auto component = [&](std::size_t count, std::size_t k) {
        if (count == 1) return name;
        const std::string suffix = "[" + std::to_string(k) + "]";
        return name.substr(0, 32 - suffix.size()) + suffix;
      };
      if (!e.typed) {
        for (std::size_t k = 0; k < e.bytes; ++k)
          add(component(e.bytes, k), ScalarType::UInt8, {LasType::U8, at + k});
      } else {
        for (int c = 0; c < e.count; ++c) {
          Source s{e.type, at + las_size(e.type) * static_cast<std::size_t>(c)};
          s.scaled = (e.options & 0x18) != 0;
          if (e.options & 8) s.scale = e.scale[c];
          if (e.options & 16) s.offset = e.offset[c];
          add(component(static_cast<std::size_t>(e.count), static_cast<std::size_t>(c)),
              s.scaled ? ScalarType::Float64 : las_scalar_type(e.type), s);
        }
      }
      at += e.bytes;
    }
    for (std::size_t k = at; k < record_; ++k)
      add("extra_byte_" + std::to_string(k - base_), ScalarType::UInt8, {LasType::U8, k});
    // pointjet writes Curvature = (k1 + k2) / 2 beside k1 and k2: it is derived, not kept.
    if (names_.count("k1") && names_.count("k2") && names_.count("Curvature"))
      for (std::size_t k = 0; k < cols_.size(); ++k)
        if (cols_[k].name == "Curvature") {
          cols_.erase(cols_.begin() + static_cast<std::ptrdiff_t>(k));
          src_.erase(src_.begin() + static_cast<std::ptrdiff_t>(k));
          break;
        }
  }

  void decode_points() {
    const std::size_t n = static_cast<std::size_t>(count_);
    for (auto& c : cols_) c.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned char* rec = p_ + points_at_ + i * record_;
      for (int a = 0; a < 3; ++a) cols_[a].values[i] = las_position(rec, a, h_.scale, h_.offset);
      for (std::size_t k = 3; k < cols_.size(); ++k) {
        const Source& s = src_[k];
        double v;
        if (s.bits > 0)
          v = (rec[s.byte] >> s.bit) & ((1u << s.bits) - 1u);
        else
          v = las_load(rec + s.byte, s.type);
        cols_[k].values[i] = s.scaled ? v * s.scale + s.offset : v;
      }
    }
  }

  std::string_view data_;
  const unsigned char* p_;
  std::uint64_t size_;
  const std::string& file_;
  LasHeader h_;
  std::size_t header_size_ = 0, points_at_ = 0, record_ = 0, base_ = 0;
  std::uint64_t count_ = 0;
  std::vector<Column> cols_;
  std::vector<Source> src_;
  std::set<std::string> names_;
};

}  // namespace

Cloud read_las(std::string_view data, const std::string& file) {
  return Reader(data, data.size(), file).read();
}

std::size_t las_head_bytes(std::string_view first, std::uint64_t file_size) {
  std::uint64_t need = kLasHeader14;
  if (first.size() >= las_at::offset_to_points + 4)
    need = std::max<std::uint64_t>(
        need,
        load_u(reinterpret_cast<const unsigned char*>(first.data()) + las_at::offset_to_points, 4));
  return static_cast<std::size_t>(std::min(need, file_size));
}

LasPoints read_las_head(std::string_view head, std::uint64_t file_size, const std::string& file) {
  if (head.size() < las_head_bytes(head, file_size))
    fail(file, "internal: the LAS header was not read whole");
  return Reader(head, file_size, file).head();
}

}  // namespace pointjet::io_detail
