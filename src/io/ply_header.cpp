#include "io/ply_header.hpp"

#include "io/text_scan.hpp"

#include <unordered_set>

namespace pointjet::io_detail {

PlyHeader parse_ply_header(std::string_view data, const std::string& file) {
  PlyHeader h;
  LineCursor lines(data);
  std::string_view line;
  if (!lines.next(line) || trim(line) != "ply")
    fail(file, "not a PLY file (the first line is not 'ply')");
  bool have_format = false;
  std::unordered_set<std::string> element_names, property_names;  // of the current element
  while (true) {
    if (!lines.next(line))
      fail_at_line(file, lines.line_number(), "the PLY header has no end_header line");
    const std::size_t ln = lines.line_number();
    Tokens tok(line);
    std::string_view key;
    if (!tok.next(key)) continue;  // tolerate blank header lines
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info") {
      h.comments.emplace_back(trim(line));
      continue;
    }
    if (key == "format") {
      std::string_view f, version;
      if (!tok.next(f) || !tok.next(version) || !tok.at_end())
        fail_at_line(file, ln,
                     "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (f == "ascii")
        h.format = PlyFormat::Ascii;
      else if (f == "binary_little_endian")
        h.format = PlyFormat::BinaryLittleEndian;
      else if (f == "binary_big_endian")
        h.format = PlyFormat::BinaryBigEndian;
      else
        fail_at_line(file, ln, "unknown PLY format " + quote_token(f));
      if (version.substr(0, 1) != "1")
        fail_at_line(file, ln, "unsupported PLY version " + quote_token(version));
      have_format = true;
      continue;
    }
    if (key == "element") {
      std::string_view name, count;
      PlyElement e;
      if (!tok.next(name) || !tok.next(count) || !tok.at_end())
        fail_at_line(file, ln, "expected 'element <name> <count>'");
      if (!parse_size(count, e.count))
        fail_at_line(file, ln, "bad element count " + quote_token(count));
      e.name = std::string(name);
      if (!element_names.insert(e.name).second)
        fail_at_line(file, ln, "element " + quote_token(name) + " is declared twice");
      property_names.clear();
      h.elements.push_back(std::move(e));
      continue;
    }
    if (key == "property") {
      if (h.elements.empty()) fail_at_line(file, ln, "property before any element");
      PlyProperty p;
      std::string_view type, name;
      if (!tok.next(type)) fail_at_line(file, ln, "expected 'property <type> <name>'");
      if (type == "list") {
        std::string_view count_type, item_type;
        if (!tok.next(count_type) || !tok.next(item_type) || !tok.next(name) || !tok.at_end())
          fail_at_line(file, ln, "expected 'property list <count type> <item type> <name>'");
        auto ct = scalar_type_from_ply_name(count_type);
        auto it = scalar_type_from_ply_name(item_type);
        if (!ct || !is_integer(*ct))
          fail_at_line(file, ln, "bad list count type " + quote_token(count_type));
        if (!it) fail_at_line(file, ln, "unknown property type " + quote_token(item_type));
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
      } else {
        if (!tok.next(name) || !tok.at_end())
          fail_at_line(file, ln, "expected 'property <type> <name>'");
        auto t = scalar_type_from_ply_name(type);
        if (!t) fail_at_line(file, ln, "unknown property type " + quote_token(type));
        p.type = *t;
      }
      p.name = std::string(name);
      if (!property_names.insert(p.name).second)
        fail_at_line(file, ln, "property " + quote_token(name) + " is declared twice");
      h.elements.back().properties.push_back(std::move(p));
      continue;
    }
    fail_at_line(file, ln, "unknown PLY header keyword " + quote_token(key));
  }
  if (!have_format) fail(file, "the PLY header has no format line");
  for (const auto& e : h.elements)
    if (e.count > 0 && e.properties.empty())
      fail(file, "element " + quote_token(e.name) + " has records but no properties");
  h.data_offset = lines.offset();
  h.header_lines = lines.line_number();
  return h;
}

}  // namespace pointjet::io_detail
