// PCD (Point Cloud Library) v0.7: ascii and binary; binary_compressed is refused.
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/scalar_type.hpp"
#include "io/text_scan.hpp"

#include <cmath>
#include <ostream>
#include <unordered_set>

namespace pointjet::io_detail {
namespace {

struct PcdField {
  std::string name;
  std::size_t size = 0;
  char type = 0;  // 'F', 'I', 'U'
  std::size_t count = 1;
  ScalarType scalar = ScalarType::Float32;
  bool skip = false;  // padding ("_") or a type pointjet cannot hold (64-bit integers)
};

// Maps SIZE + TYPE to a scalar type; false for combinations PCD does not define.
bool pcd_scalar(char type, std::size_t size, ScalarType& t, bool& skip) {
  skip = false;
  if (type == 'F' && size == 4)
    t = ScalarType::Float32;
  else if (type == 'F' && size == 8)
    t = ScalarType::Float64;
  else if (type == 'I' && size == 1)
    t = ScalarType::Int8;
  else if (type == 'I' && size == 2)
    t = ScalarType::Int16;
  else if (type == 'I' && size == 4)
    t = ScalarType::Int32;
  else if (type == 'U' && size == 1)
    t = ScalarType::UInt8;
  else if (type == 'U' && size == 2)
    t = ScalarType::UInt16;
  else if (type == 'U' && size == 4)
    t = ScalarType::UInt32;
  else if ((type == 'I' || type == 'U') && size == 8) {
    t = ScalarType::Float64;
    skip = true;
  } else
    return false;
  return true;
}

}  // namespace

Cloud read_pcd(std::string_view data, const std::string& file) {
  LineCursor lines(data);
  std::string_view line;
  std::vector<PcdField> fields;
  bool have_sizes = false, have_types = false, have_counts = false;
  std::size_t width = 0, height = 1, points = 0;
  bool have_width = false, have_points = false;
  std::string encoding;
  while (true) {
    if (!lines.next(line))
      fail_at_line(file, lines.line_number(), "the PCD header has no DATA line");
    const std::size_t ln = lines.line_number();
    std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    Tokens tok(t);
    std::string_view key, v;
    tok.next(key);
    std::vector<std::string_view> values;
    while (tok.next(v)) values.push_back(v);
    auto per_field = [&](const char* what) {
      if (fields.empty()) fail_at_line(file, ln, std::string(what) + " before FIELDS");
      if (values.size() != fields.size())
        fail_at_line(file, ln,
                     std::string(what) + " has " + std::to_string(values.size()) + " entries for " +
                         std::to_string(fields.size()) + " fields");
    };
    if (key == "VERSION") {
      // 0.5 to 0.7 (PCL writes ".7" or "0.7"); any other is a format this reader does not know.
      const std::string v = values.size() == 1 ? std::string(values[0]) : std::string();
      if (v != ".5" && v != ".6" && v != ".7" && v != "0.5" && v != "0.6" && v != "0.7")
        fail_at_line(file, ln, "unsupported PCD VERSION (expected 0.5, 0.6 or 0.7)");
      continue;
    }
    if (key == "FIELDS" || key == "COLUMNS") {
      if (values.empty()) fail_at_line(file, ln, "FIELDS lists no field");
      fields.clear();
      for (auto n : values) fields.push_back({std::string(n)});
    } else if (key == "SIZE") {
      per_field("SIZE");
      for (std::size_t i = 0; i < values.size(); ++i)
        if (!parse_size(values[i], fields[i].size))
          fail_at_line(file, ln, "bad SIZE " + quote_token(values[i]));
      have_sizes = true;
    } else if (key == "TYPE") {
      per_field("TYPE");
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (values[i].size() != 1)
          fail_at_line(file, ln, "bad TYPE " + quote_token(values[i]) + " (F, I or U)");
        fields[i].type = values[i][0];
      }
      have_types = true;
    } else if (key == "COUNT") {
      per_field("COUNT");
      for (std::size_t i = 0; i < values.size(); ++i)
        if (!parse_size(values[i], fields[i].count) || fields[i].count == 0 ||
            fields[i].count > 65536)
          fail_at_line(file, ln, "bad COUNT " + quote_token(values[i]));
      have_counts = true;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t n = 0;
      if (values.size() != 1 || !parse_size(values[0], n))
        fail_at_line(file, ln, "expected '" + std::string(key) + " <count>'");
      if (key == "WIDTH") {
        width = n;
        have_width = true;
      } else if (key == "HEIGHT")
        height = n;
      else {
        points = n;
        have_points = true;
      }
    } else if (key == "VIEWPOINT") {
      // The sensor pose: the points are already in the cloud's frame for pointjet.
      double x;
      if (values.size() != 7) fail_at_line(file, ln, "VIEWPOINT needs 7 numbers");
      for (auto s : values)
        if (!parse_double(s, x))
          fail_at_line(file, ln, "bad number " + quote_token(s) + " in VIEWPOINT");
    } else if (key == "DATA") {
      if (values.size() != 1) fail_at_line(file, ln, "expected 'DATA ascii|binary'");
      encoding = std::string(values[0]);
      if (encoding == "binary_compressed")
        fail_at_line(
            file, ln,
            "PCD 'DATA binary_compressed' is not supported (convert it to binary or ascii, "
            "e.g. with pcl_convert_pcd_ascii_binary)");
      if (encoding != "ascii" && encoding != "binary")
        fail_at_line(file, ln, "unknown PCD data encoding " + quote_token(values[0]));
      break;
    } else {
      fail_at_line(file, ln, "unknown PCD header keyword " + quote_token(key));
    }
  }
  const std::size_t data_line = lines.line_number();
  if (fields.empty() || !have_sizes || !have_types)
    fail(file, "the PCD header lacks FIELDS, SIZE or TYPE");
  (void)have_counts;
  if (!have_width) width = points;
  if (!have_points) points = width * height;
  if (height != 0 && width > points / height + 1) fail(file, "WIDTH x HEIGHT overflows");
  if (width * height != points)
    fail(file, "WIDTH x HEIGHT (" + std::to_string(width) + " x " + std::to_string(height) +
                   ") disagrees with POINTS " + std::to_string(points));

  std::size_t record = 0, values_per_point = 0;
  for (auto& f : fields) {
    if (!pcd_scalar(f.type, f.size, f.scalar, f.skip))
      fail_at_line(file, data_line,
                   "field " + quote_token(f.name) + " has an unknown TYPE/SIZE " +
                       std::string(1, f.type) + std::to_string(f.size));
    if (f.name == "_") f.skip = true;
    record += f.size * f.count;
    values_per_point += f.count;
  }
  // PCL's widest descriptors (SHOT: 361 values) are far below this; a header asking for
  // more is broken, and would cost a column per value.
  constexpr std::size_t kMaxValuesPerPoint = 65536;
  if (values_per_point > kMaxValuesPerPoint)
    fail_at_line(file, data_line,
                 std::to_string(values_per_point) + " values per point (COUNT) is more than the " +
                     std::to_string(kMaxValuesPerPoint) + " supported");
  // Columns: one per kept field component, "name" or "name_i" for arrays.
  std::vector<Column> cols;
  std::unordered_set<std::string> names;
  std::vector<int> target;  // per value of a record: column index or -1
  for (const auto& f : fields)
    for (std::size_t c = 0; c < f.count; ++c) {
      if (f.skip) {
        target.push_back(-1);
        continue;
      }
      target.push_back(static_cast<int>(cols.size()));
      std::string name = f.count == 1 ? f.name : f.name + "_" + std::to_string(c);
      if (!names.insert(name).second)
        fail_at_line(file, data_line, "field " + quote_token(name) + " appears twice");
      cols.push_back({std::move(name), f.scalar, {}});
    }
  const std::size_t rest = data.size() - lines.offset();
  if (encoding == "binary") {
    if (record == 0 || points > rest / record)
      fail_at_byte(file, lines.offset(),
                   "truncated: " + std::to_string(points) + " points of " + std::to_string(record) +
                       " bytes need more than the " + std::to_string(rest) + " bytes that follow");
    for (auto& c : cols) c.values.reserve(points);
    const auto* p = reinterpret_cast<const unsigned char*>(data.data() + lines.offset());
    for (std::size_t i = 0; i < points; ++i) {
      std::size_t k = 0;
      for (const auto& f : fields)
        for (std::size_t c = 0; c < f.count; ++c, ++k, p += f.size)
          if (target[k] >= 0) cols[target[k]].values.push_back(decode_scalar(p, f.scalar, false));
    }
    // Trailing bytes after the points are tolerated: PCL pads binary files to pages.
  } else {
    if (points > rest)
      fail(file, "POINTS " + std::to_string(points) + " cannot fit in the data that follows");
    for (auto& c : cols) c.values.reserve(points);
    for (std::size_t i = 0; i < points; ++i) {
      if (!lines.next_content(line))
        fail_at_line(file, lines.line_number(),
                     "truncated: the data ends at point " + std::to_string(i) + " of " +
                         std::to_string(points));
      Tokens tok(line);
      std::string_view t;
      std::size_t k = 0;
      for (const auto& f : fields)
        for (std::size_t c = 0; c < f.count; ++c, ++k) {
          if (!tok.next(t))
            fail_at_line(file, lines.line_number(),
                         "point " + std::to_string(i) + " has " + std::to_string(k) + " values, " +
                             std::to_string(values_per_point) + " expected");
          double v = 0;
          if (!parse_double(t, v) || (!f.skip && !narrow_to(f.scalar, v)))
            fail_at_line(file, lines.line_number(),
                         "bad number " + quote_token(t) + " for field " + quote_token(f.name));
          if (target[k] >= 0) cols[target[k]].values.push_back(v);
        }
      if (!tok.at_end())
        fail_at_line(file, lines.line_number(),
                     "point " + std::to_string(i) + " has more than " +
                         std::to_string(values_per_point) + " values");
    }
    if (lines.next_content(line))
      fail_at_line(file, lines.line_number(),
                   "data after the last point (POINTS says " + std::to_string(points) + ")");
  }
  return cloud_from_columns(std::move(cols), file);
}

namespace {
char pcd_type_letter(ScalarType t) {
  switch (t) {
    case ScalarType::Float32:
    case ScalarType::Float64:
      return 'F';
    case ScalarType::Int8:
    case ScalarType::Int16:
    case ScalarType::Int32:
      return 'I';
    default:
      return 'U';
  }
}
}  // namespace

void write_pcd(const Cloud& cloud, std::ostream& out, const WriteOptions& options) {
  // PCL names normals normal_x normal_y normal_z; pointjet's reader maps them back.
  auto cols = columns_for_writing(cloud, options.principal_directions,
                                  field_type(options.precision, true, cloud));
  for (auto& c : cols) {
    if (c.name == "nx") c.name = "normal_x";
    if (c.name == "ny") c.name = "normal_y";
    if (c.name == "nz") c.name = "normal_z";
  }
  const bool ascii = options.pcd_encoding == PcdEncoding::Ascii;
  std::string buf =
      "# .PCD v0.7 - Point Cloud Data file format (written by pointjet)\nVERSION 0.7\nFIELDS";
  for (const auto& c : cols) buf += " " + c.name;
  buf += "\nSIZE";
  for (const auto& c : cols) buf += " " + std::to_string(scalar_size(c.type));
  buf += "\nTYPE";
  for (const auto& c : cols) buf += std::string(" ") + pcd_type_letter(c.type);
  buf += "\nCOUNT";
  for (std::size_t i = 0; i < cols.size(); ++i) buf += " 1";
  const std::string n = std::to_string(cloud.size());
  buf += "\nWIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA ";
  buf += ascii ? "ascii\n" : "binary\n";
  unsigned char bytes[8];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (std::size_t k = 0; k < cols.size(); ++k) {
      double v = cols[k].data[i * cols[k].stride];
      if (is_integer(cols[k].type)) {
        v = std::nearbyint(v);
        if (!representable(cols[k].type, v))
          throw InputError("property '" + cols[k].name + "' of point " + std::to_string(i) +
                           " does not fit its type " + ply_name(cols[k].type));
      }
      if (ascii) {
        if (k) buf += ' ';
        append_decimal(buf, v, cols[k].type);
      } else {
        encode_scalar(v, cols[k].type, false, bytes);
        buf.append(reinterpret_cast<const char*>(bytes), scalar_size(cols[k].type));
      }
    }
    if (ascii) buf += '\n';
    if (buf.size() > (1 << 20)) {
      put(out, buf);
      buf.clear();
    }
  }
  put(out, buf);
}

}  // namespace pointjet::io_detail
