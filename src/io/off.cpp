// OFF: "OFF" (or NOFF with per-vertex normals, COFF with colours that are skipped), the
// counts "V F E", V vertex lines, F face lines "n i0 i1 ...". '#' starts a comment.
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/scalar_type.hpp"
#include "io/text_scan.hpp"

#include <algorithm>
#include <limits>
#include <ostream>

namespace pointjet::io_detail {

Mesh read_off(std::string_view data, const std::string& file, Points* normals) {
  LineCursor lines(data);
  std::string_view line;
  if (!lines.next_content(line, '#')) fail(file, "not an OFF file (it is empty)");
  Tokens head(line);
  std::string_view magic;
  head.next(magic);
  const bool has_normals = magic == "NOFF" || magic == "CNOFF";
  const bool has_colours = magic == "COFF" || magic == "CNOFF";
  if (magic != "OFF" && !has_normals && !has_colours)
    fail_at_line(file, lines.line_number(),
                 "not an OFF file (the first word is " + quote_token(magic) + ", not 'OFF')");
  // The counts may follow the magic on the same line.
  Tokens counts = head;
  if (counts.at_end()) {
    if (!lines.next_content(line, '#'))
      fail_at_line(file, lines.line_number(), "truncated: no vertex and face counts");
    counts = Tokens(line);
  }
  std::size_t nv = 0, nf = 0, ne = 0;
  std::string_view a, b, c;
  if (!counts.next(a) || !counts.next(b) || !parse_size(a, nv) || !parse_size(b, nf) ||
      (counts.next(c) && !parse_size(c, ne)) || !counts.at_end())
    fail_at_line(file, lines.line_number(), "expected the counts 'vertices faces [edges]'");
  const std::size_t rest = data.size() - lines.offset();
  if (nv > rest || nf > rest || nv > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
    fail_at_line(file, lines.line_number(),
                 "the counts (" + std::to_string(nv) + " vertices, " + std::to_string(nf) +
                     " faces) cannot fit in the " + std::to_string(rest) + " bytes that follow");

  Mesh mesh;
  mesh.vertices.reserve(nv);
  const std::size_t want = has_normals ? 6 : 3;
  for (std::size_t i = 0; i < nv; ++i) {
    if (!lines.next_content(line, '#'))
      fail_at_line(
          file, lines.line_number(),
          "truncated: the data ends at vertex " + std::to_string(i) + " of " + std::to_string(nv));
    Tokens tok(line);
    double v[6];
    std::string_view t;
    for (std::size_t k = 0; k < want; ++k) {
      if (!tok.next(t))
        fail_at_line(file, lines.line_number(),
                     "vertex " + std::to_string(i) + " has " + std::to_string(k) + " values, " +
                         std::to_string(want) + " needed");
      if (!parse_double(t, v[k]))
        fail_at_line(file, lines.line_number(),
                     "bad number " + quote_token(t) + " in vertex " + std::to_string(i));
    }
    // What follows (colours) is not pointjet's business, but it must be numbers.
    while (tok.next(t))
      if (double x; !parse_double(t, x))
        fail_at_line(file, lines.line_number(),
                     "bad number " + quote_token(t) + " in vertex " + std::to_string(i));
    mesh.vertices.emplace_back(v[0], v[1], v[2]);
    if (has_normals && normals) normals->emplace_back(v[3], v[4], v[5]);
  }
  mesh.faces.reserve(std::min(nf, rest));
  for (std::size_t i = 0; i < nf; ++i) {
    if (!lines.next_content(line, '#'))
      fail_at_line(
          file, lines.line_number(),
          "truncated: the data ends at face " + std::to_string(i) + " of " + std::to_string(nf));
    Tokens tok(line);
    std::string_view t;
    std::size_t n = 0;
    if (!tok.next(t) || !parse_size(t, n))
      fail_at_line(file, lines.line_number(),
                   "face " + std::to_string(i) + ": bad vertex count " + quote_token(t));
    if (n < 3)
      fail_at_line(file, lines.line_number(),
                   "face " + std::to_string(i) + " has " + std::to_string(n) +
                       " vertices (at least 3 needed)");
    Index first = 0, prev = 0;
    for (std::size_t k = 0; k < n; ++k) {
      std::size_t idx = 0;
      if (!tok.next(t))
        fail_at_line(
            file, lines.line_number(),
            "face " + std::to_string(i) + " lists fewer than " + std::to_string(n) + " vertices");
      if (!parse_size(t, idx) || idx >= nv)
        fail_at_line(file, lines.line_number(),
                     "face " + std::to_string(i) + ": bad vertex index " + quote_token(t) +
                         " (there are " + std::to_string(nv) + " vertices)");
      const Index cur = static_cast<Index>(idx);
      if (k == 0)
        first = cur;
      else if (k >= 2)
        mesh.faces.push_back({first, prev, cur});  // a triangle fan
      prev = cur;
    }
    while (tok.next(t))  // a face colour may follow
      if (double x; !parse_double(t, x))
        fail_at_line(file, lines.line_number(),
                     "bad number " + quote_token(t) + " after face " + std::to_string(i));
  }
  if (lines.next_content(line, '#'))
    fail_at_line(file, lines.line_number(),
                 "data after the last face (counts disagree with the header)");
  return mesh;
}

void write_off(const Points& vertices, const std::vector<std::array<Index, 3>>& faces,
               std::ostream& out, const WriteOptions& options) {
  check_face_indices(faces, vertices.size(), "mesh to write");
  const ScalarType t = field_type(options.precision, false, vertices);
  std::string buf =
      "OFF\n" + std::to_string(vertices.size()) + " " + std::to_string(faces.size()) + " 0\n";
  auto flush = [&] {
    if (buf.size() > (1 << 20)) {
      put(out, buf);
      buf.clear();
    }
  };
  for (const auto& v : vertices) {
    for (int c = 0; c < 3; ++c) {
      if (c) buf += ' ';
      append_decimal(buf, v[c], t);
    }
    buf += '\n';
    flush();
  }
  for (const auto& f : faces) {
    buf += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
           "\n";
    flush();
  }
  put(out, buf);
}

}  // namespace pointjet::io_detail
