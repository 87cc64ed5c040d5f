// PLY reading: ascii, binary little and big endian; every element and list property is
// read (or read past), vertex scalars become Cloud fields or extras, faces a triangle list.
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/ply_header.hpp"
#include "io/text_scan.hpp"

#include <algorithm>
#include <limits>

namespace pointjet::io_detail {
namespace {

std::string record_name(const PlyElement& e, std::size_t i) {
  return e.name + " " + std::to_string(i) + " of " + std::to_string(e.count);
}

// Values of ascii data: one record per line, whitespace-separated numbers.
class AsciiSource {
 public:
  AsciiSource(std::string_view data, std::size_t first_line, const std::string& file)
      : lines_(data, first_line), file_(file) {}

  void begin_record(const PlyElement& e, std::size_t i) {
    std::string_view line;
    if (!lines_.next_content(line))
      fail_at_line(file_, lines_.line_number(),
                   "truncated: the data ends before " + record_name(e, i) +
                       " (counts disagree with the header)");
    tokens_ = Tokens(line);
    element_ = &e;
    index_ = i;
  }
  double value(ScalarType t, const PlyProperty& p) {
    std::string_view tok;
    if (!tokens_.next(tok))
      error("too few values in " + record_name(*element_, index_) + ": property '" + p.name +
            "' is missing");
    double v = 0;
    if (!parse_double(tok, v) || !narrow_to(t, v))
      error("bad number " + quote_token(tok) + " for " + std::string(ply_name(t)) + " property '" +
            p.name + "' of " + record_name(*element_, index_));
    return v;
  }
  std::size_t list_count(const PlyProperty& p) {
    double n = value(p.count_type, p);
    if (n < 0)
      error("negative list length for '" + p.name + "' of " + record_name(*element_, index_));
    return static_cast<std::size_t>(n);
  }
  void end_record() {
    if (!tokens_.at_end())
      error("more values than the header declares in " + record_name(*element_, index_));
  }
  void finish() {
    std::string_view line;
    if (lines_.next_content(line)) error("data after the last element declared in the header");
  }
  [[noreturn]] void error(const std::string& what) const {
    fail_at_line(file_, lines_.line_number(), what);
  }

 private:
  LineCursor lines_;
  Tokens tokens_{std::string_view()};
  const std::string& file_;
  const PlyElement* element_ = nullptr;
  std::size_t index_ = 0;
};

// Values of binary data in either byte order.
class BinarySource {
 public:
  BinarySource(std::string_view data, std::size_t offset, bool big_endian, const std::string& file)
      : data_(data), pos_(offset), big_endian_(big_endian), file_(file) {}

  void begin_record(const PlyElement& e, std::size_t i) {
    element_ = &e;
    index_ = i;
  }
  double value(ScalarType t, const PlyProperty& p) {
    const std::size_t n = scalar_size(t);
    if (data_.size() - pos_ < n)
      error("truncated: " + record_name(*element_, index_) + " needs " + std::to_string(n) +
            " more bytes for '" + p.name + "', " + std::to_string(data_.size() - pos_) + " left");
    double v =
        decode_scalar(reinterpret_cast<const unsigned char*>(data_.data() + pos_), t, big_endian_);
    pos_ += n;
    return v;
  }
  std::size_t list_count(const PlyProperty& p) {
    const std::size_t at = pos_;
    double n = value(p.count_type, p);
    if (n < 0) {
      pos_ = at;
      error("negative list length for '" + p.name + "' of " + record_name(*element_, index_));
    }
    // Refuse lengths the rest of the data cannot hold before looping over them.
    if (n * scalar_size(p.type) > static_cast<double>(data_.size() - pos_)) {
      pos_ = at;
      error("truncated: list '" + p.name + "' of " + record_name(*element_, index_) + " has " +
            std::to_string(static_cast<std::size_t>(n)) + " items, more than the data left holds");
    }
    return static_cast<std::size_t>(n);
  }
  void end_record() {}
  void finish() {
    if (pos_ != data_.size())
      error(std::to_string(data_.size() - pos_) +
            " bytes after the last element declared in the header");
  }
  [[noreturn]] void error(const std::string& what) const { fail_at_byte(file_, pos_, what); }

 private:
  std::string_view data_;
  std::size_t pos_;
  bool big_endian_;
  const std::string& file_;
  const PlyElement* element_ = nullptr;
  std::size_t index_ = 0;
};

std::size_t min_record_bytes(const PlyElement& e) {
  std::size_t n = 0;
  for (const auto& p : e.properties) n += scalar_size(p.is_list ? p.count_type : p.type);
  return n;
}

std::string number_text(double v) {
  std::string s;
  append_decimal(s, v, ScalarType::Float64);
  return s;
}

bool is_face_list(const PlyProperty& p) {
  return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

template <class Source>
void read_body(Source& src, const PlyHeader& h, std::size_t data_bytes, bool want_faces,
               std::vector<Column>& vertex_cols, std::vector<std::array<Index, 3>>& faces) {
  std::size_t vertex_count = 0;
  for (const auto& e : h.elements)
    if (e.name == "vertex") vertex_count = e.count;

  std::vector<double> polygon;
  for (const auto& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = want_faces && e.name == "face";
    // Reserve no more than the data could hold: a lying header must not allocate.
    const std::size_t cap = std::min(e.count, data_bytes);
    if (is_vertex) {
      for (const auto& p : e.properties)
        if (!p.is_list) vertex_cols.push_back({p.name, p.type, {}});
      for (auto& c : vertex_cols) c.values.reserve(cap);
    }
    if (is_face) faces.reserve(cap);
    for (std::size_t i = 0; i < e.count; ++i) {
      src.begin_record(e, i);
      std::size_t col = 0;
      for (const auto& p : e.properties) {
        if (!p.is_list) {
          double v = src.value(p.type, p);
          if (is_vertex) vertex_cols[col++].values.push_back(v);
          continue;
        }
        const std::size_t n = src.list_count(p);
        const bool keep = is_face && is_face_list(p);
        if (keep) polygon.clear();
        for (std::size_t j = 0; j < n; ++j) {
          double v = src.value(p.type, p);
          if (keep) {
            if (!is_integer(p.type))
              src.error("face " + std::to_string(i) + ": vertex indices are of type " +
                        ply_name(p.type) + ", not an integer type");
            if (v < 0 || v >= static_cast<double>(vertex_count))
              src.error("face " + std::to_string(i) + ": vertex index " + number_text(v) +
                        " is outside [0, " + std::to_string(vertex_count) + ")");
            polygon.push_back(v);
          }
        }
        if (keep) {
          if (n < 3)
            src.error("face " + std::to_string(i) + " has " + std::to_string(n) +
                      " vertices (at least 3 needed)");
          for (std::size_t j = 1; j + 1 < n; ++j)  // a triangle fan
            faces.push_back({static_cast<Index>(polygon[0]), static_cast<Index>(polygon[j]),
                             static_cast<Index>(polygon[j + 1])});
        }
      }
      src.end_record();
    }
  }
  src.finish();
}

}  // namespace

PlyContents read_ply(std::string_view data, const std::string& file, bool want_faces) {
  const PlyHeader h = parse_ply_header(data, file);
  const PlyElement* vertex = nullptr;
  for (const auto& e : h.elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) fail(file, "the PLY header declares no vertex element");
  if (vertex->count > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
    fail(file, "too many vertices (" + std::to_string(vertex->count) + ")");

  const std::size_t data_bytes = data.size() - h.data_offset;
  std::vector<Column> cols;
  PlyContents out;
  if (h.format == PlyFormat::Ascii) {
    if (vertex->count > data_bytes)
      fail(file, "the header declares " + std::to_string(vertex->count) + " vertices but only " +
                     std::to_string(data_bytes) +
                     " bytes of data follow (counts disagree with the header)");
    AsciiSource src(data.substr(h.data_offset), h.header_lines + 1, file);
    read_body(src, h, data_bytes, want_faces, cols, out.faces);
  } else {
    std::size_t need = 0;
    for (const auto& e : h.elements) {
      const std::size_t per = min_record_bytes(e);
      if (per != 0 && e.count > (data_bytes - std::min(need, data_bytes)) / per)
        fail_at_byte(file, h.data_offset,
                     "truncated: the header declares " + std::to_string(e.count) + " " + e.name +
                         " records of at least " + std::to_string(per) + " bytes but only " +
                         std::to_string(data_bytes) + " bytes of data follow");
      need += e.count * per;
    }
    BinarySource src(data, h.data_offset, h.format == PlyFormat::BinaryBigEndian, file);
    read_body(src, h, data_bytes, want_faces, cols, out.faces);
  }
  out.cloud = cloud_from_columns(std::move(cols), file);
  if (want_faces && out.faces.empty()) {
    bool declared = false;
    for (const auto& e : h.elements) declared = declared || e.name == "face";
    if (!declared) fail(file, "the PLY file has no face element");
  }
  return out;
}

}  // namespace pointjet::io_detail
