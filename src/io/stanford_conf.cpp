// Stanford 3D Scanning Repository .conf files: the pose of each range scan.
#include "io/formats.hpp"
#include "io/text_scan.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace pointjet {

using namespace io_detail;

std::vector<StanfordScan> read_stanford_conf_from_buffer(std::string_view data,
                                                         const std::string& name) {
  std::vector<StanfordScan> scans;
  LineCursor lines(data);
  std::string_view line;
  while (lines.next_content(line, '#')) {
    const std::size_t ln = lines.line_number();
    Tokens tok(line);
    std::string_view key, file, t;
    tok.next(key);
    if (key == "camera") continue;  // the viewer's camera, not a scan
    if (key != "bmesh")
      fail_at_line(name, ln, "expected 'camera' or 'bmesh', found " + quote_token(key));
    if (!tok.next(file)) fail_at_line(name, ln, "bmesh line without a file name");
    double v[7];
    for (double& x : v) {
      if (!tok.next(t))
        fail_at_line(name, ln,
                     "expected 'bmesh FILE tx ty tz qx qy qz qw' (7 numbers after the file)");
      if (!parse_double(t, x) || !std::isfinite(x))
        fail_at_line(name, ln, "bad number " + quote_token(t));
    }
    if (!tok.at_end()) fail_at_line(name, ln, "more than 7 numbers after the file name");
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // Eigen's constructor takes w first
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) < 1e-3))
      fail_at_line(name, ln, "the quaternion has length " + std::to_string(norm) + ", not 1");
    q.normalize();
    scans.push_back({std::string(file), Vec3(v[0], v[1], v[2]), q});
  }
  if (scans.empty()) fail(name, "no bmesh lines (not a Stanford .conf file?)");
  return scans;
}

std::vector<StanfordScan> read_stanford_conf(const std::string& conf_path) {
  return read_stanford_conf_from_buffer(slurp(conf_path), conf_path);
}

Mat3 pose_rotation(const StanfordScan& scan) {
  return scan.rotation.toRotationMatrix().transpose();
}

Vec3 apply_pose(const StanfordScan& scan, const Vec3& p) {
  return pose_rotation(scan) * p + scan.translation;
}

Cloud merge_stanford_conf(const std::string& conf_path) {
  const auto scans = read_stanford_conf(conf_path);
  const auto dir = std::filesystem::path(conf_path).parent_path();
  Cloud merged;
  bool first = true;
  for (const auto& s : scans) {
    const std::string scan_path = (dir / s.file).string();
    Cloud c = read_cloud(scan_path);
    for (std::size_t i = 0; i < c.positions.size(); ++i) {
      Vec3& p = c.positions[i];
      if (!p.allFinite())
        throw InputError(scan_path + ": point " + std::to_string(i) +
                         " has a NaN or infinite coordinate");
      p = apply_pose(s, p);
      if (!p.allFinite())
        throw InputError(scan_path + ": point " + std::to_string(i) +
                         " leaves the double range when posed");
    }
    const Mat3 r = pose_rotation(s);
    for (auto& n : c.normals) n = r * n;
    for (auto& d : c.d1) d = r * d;
    auto append = [](auto& into, const auto& from) {
      into.insert(into.end(), from.begin(), from.end());
    };
    // A field survives only when every scan has it.
    auto keep = [&](auto& into, const auto& from) {
      if (first || (!into.empty() && !from.empty()))
        append(into, from);
      else
        into.clear();
    };
    keep(merged.normals, c.normals);
    keep(merged.k1, c.k1);
    keep(merged.k2, c.k2);
    keep(merged.d1, c.d1);
    keep(merged.quality, c.quality);
    if (first) {
      merged.extras = std::move(c.extras);
    } else {
      std::vector<ExtraProperty> kept;
      for (auto& e : merged.extras)
        for (auto& f : c.extras)
          if (f.name == e.name && f.type == e.type) {
            append(e.values, f.values);
            kept.push_back(std::move(e));
            break;
          }
      merged.extras = std::move(kept);
    }
    append(merged.positions, c.positions);
    first = false;
  }
  return merged;
}

}  // namespace pointjet
