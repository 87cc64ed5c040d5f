// XYZ: one point per line, "x y z" or "x y z nx ny nz"; blank lines and '#' comments skipped.
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/scalar_type.hpp"
#include "io/text_scan.hpp"

#include <ostream>

namespace pointjet::io_detail {

Cloud read_xyz(std::string_view data, const std::string& file) {
  Cloud cloud;
  LineCursor lines(data);
  std::string_view line;
  std::size_t columns = 0;  // fixed by the first data line
  while (lines.next_content(line, '#')) {
    Tokens tok(line);
    const std::size_t n = tok.count();
    if (columns == 0) {
      if (n != 3 && n != 6)
        fail_at_line(
            file, lines.line_number(),
            "expected 3 (x y z) or 6 (x y z nx ny nz) columns, found " + std::to_string(n));
      columns = n;
    } else if (n != columns) {
      fail_at_line(file, lines.line_number(),
                   "expected " + std::to_string(columns) + " columns like the first line, found " +
                       std::to_string(n));
    }
    double v[6];
    std::string_view t;
    for (std::size_t c = 0; c < n; ++c) {
      tok.next(t);
      if (!parse_double(t, v[c]))
        fail_at_line(file, lines.line_number(),
                     "bad number " + quote_token(t) + " in column " + std::to_string(c + 1));
    }
    cloud.positions.emplace_back(v[0], v[1], v[2]);
    if (n == 6) cloud.normals.emplace_back(v[3], v[4], v[5]);
  }
  if (cloud.empty()) fail(file, "no points (an empty XYZ file)");
  return cloud;
}

void write_xyz(const Cloud& cloud, std::ostream& out, const WriteOptions& options) {
  check_cloud_sizes(cloud);
  const ScalarType t = field_type(options.precision, false, cloud);
  std::string buf;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (c) buf += ' ';
      append_decimal(buf, cloud.positions[i][c], t);
    }
    if (cloud.has_normals())
      for (int c = 0; c < 3; ++c) {
        buf += ' ';
        append_decimal(buf, cloud.normals[i][c], t);
      }
    buf += '\n';
    if (buf.size() > (1 << 20)) {
      put(out, buf);
      buf.clear();
    }
  }
  put(out, buf);
}

}  // namespace pointjet::io_detail
