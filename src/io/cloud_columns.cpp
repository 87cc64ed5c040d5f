#include "io/cloud_columns.hpp"

#include "io/text_scan.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>

namespace pointjet::io_detail {
namespace {

// A group of columns that together make one Cloud field.
struct Group {
  std::vector<std::vector<std::string>> spellings;  // per component, accepted names
};

std::optional<std::size_t> find(const std::vector<Column>& cols,
                                const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < cols.size(); ++i)
    for (const auto& n : names)
      if (cols[i].name == n) return i;
  return std::nullopt;
}

// Finds all components of a group; nullopt unless every one is present.
template <std::size_t N>
std::optional<std::array<std::size_t, N>> find_group(
    const std::vector<Column>& cols, const std::array<std::vector<std::string>, N>& names) {
  std::array<std::size_t, N> idx{};
  for (std::size_t c = 0; c < N; ++c) {
    auto i = find(cols, names[c]);
    if (!i) return std::nullopt;
    idx[c] = *i;
  }
  return idx;
}

Points take_vec3(std::vector<Column>& cols, const std::array<std::size_t, 3>& idx,
                 std::vector<bool>& used) {
  const std::size_t n = cols[idx[0]].values.size();
  Points out(n);
  for (std::size_t c = 0; c < 3; ++c) {
    const auto& v = cols[idx[c]].values;
    for (std::size_t i = 0; i < n; ++i) out[i][c] = v[i];
    used[idx[c]] = true;
  }
  return out;
}

}  // namespace

Cloud cloud_from_columns(std::vector<Column> cols, const std::string& file) {
  Cloud cloud;
  std::vector<bool> used(cols.size(), false);
  using Names3 = std::array<std::vector<std::string>, 3>;
  auto pos = find_group<3>(cols, Names3{{{"x"}, {"y"}, {"z"}}});
  if (!pos) fail(file, "the vertices have no x, y and z properties");
  cloud.positions = take_vec3(cols, *pos, used);
  if (auto n =
          find_group<3>(cols, Names3{{{"nx", "normal_x"}, {"ny", "normal_y"}, {"nz", "normal_z"}}}))
    cloud.normals = take_vec3(cols, *n, used);
  if (auto d = find_group<3>(cols, Names3{{{"d1x"}, {"d1y"}, {"d1z"}}}))
    cloud.d1 = take_vec3(cols, *d, used);
  using Names2 = std::array<std::vector<std::string>, 2>;
  if (auto k = find_group<2>(cols, Names2{{{"k1"}, {"k2"}}})) {
    cloud.k1 = std::move(cols[(*k)[0]].values);
    cloud.k2 = std::move(cols[(*k)[1]].values);
    used[(*k)[0]] = used[(*k)[1]] = true;
  }
  if (auto q = find(cols, {"quality"})) {
    cloud.quality = std::move(cols[*q].values);
    used[*q] = true;
  }
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (!used[i])
      cloud.extras.push_back({cols[i].name, ply_name(cols[i].type), std::move(cols[i].values)});
  return cloud;
}

void check_cloud_sizes(const Cloud& c) {
  const std::size_t n = c.size();
  auto check = [n](std::size_t size, const std::string& what) {
    if (size != 0 && size != n)
      throw InputError("cloud field '" + what + "' has " + std::to_string(size) + " entries for " +
                       std::to_string(n) + " points");
  };
  check(c.normals.size(), "normals");
  check(c.k1.size(), "k1");
  check(c.k2.size(), "k2");
  if (c.k1.empty() != c.k2.empty()) throw InputError("cloud has only one of k1 and k2");
  check(c.d1.size(), "d1");
  check(c.quality.size(), "quality");
  for (const auto& e : c.extras) {
    if (e.values.size() != n)
      throw InputError("extra property '" + e.name + "' has " + std::to_string(e.values.size()) +
                       " entries for " + std::to_string(n) + " points");
    if (!scalar_type_from_ply_name(e.type))
      throw InputError("extra property '" + e.name + "' has unknown type '" + e.type + "'");
  }
}

std::vector<ColumnView> columns_for_writing(const Cloud& c, bool principal_directions,
                                            ScalarType t) {
  check_cloud_sizes(c);
  std::vector<ColumnView> cols;
  auto add3 = [&](const Points& p, const char* a, const char* b, const char* d) {
    const double* base = p.empty() ? nullptr : p[0].data();
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "Points must be packed xyz triples");
    cols.push_back({a, t, base, 3});
    cols.push_back({b, t, base ? base + 1 : nullptr, 3});
    cols.push_back({d, t, base ? base + 2 : nullptr, 3});
  };
  add3(c.positions, "x", "y", "z");
  if (c.has_normals()) add3(c.normals, "nx", "ny", "nz");
  if (c.has_curvatures()) {
    cols.push_back({"k1", t, c.k1.data(), 1});
    cols.push_back({"k2", t, c.k2.data(), 1});
  }
  if (!c.quality.empty()) cols.push_back({"quality", t, c.quality.data(), 1});
  if (principal_directions && !c.d1.empty()) add3(c.d1, "d1x", "d1y", "d1z");
  const std::size_t fields = cols.size();
  for (const auto& e : c.extras) {
    bool taken = false;
    for (std::size_t i = 0; i < fields; ++i) taken = taken || cols[i].name == e.name;
    if (!taken) cols.push_back({e.name, *scalar_type_from_ply_name(e.type), e.values.data(), 1});
  }
  return cols;
}

namespace {

// The first value of the cloud's own fields that float would turn into infinity, if any.
bool beyond_float(const Cloud& c, std::string* what) {
  const double top = double(std::numeric_limits<float>::max());
  auto over = [top](double v) { return std::isfinite(v) && std::abs(v) > top; };
  auto check3 = [&](const Points& p, const char* name) {
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int a = 0; a < 3; ++a)
        if (over(p[i][a])) {
          *what = std::string(name) + " of point " + std::to_string(i);
          return true;
        }
    return false;
  };
  auto check1 = [&](const std::vector<double>& v, const char* name) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (over(v[i])) {
        *what = std::string(name) + " of point " + std::to_string(i);
        return true;
      }
    return false;
  };
  return check3(c.positions, "a coordinate") || check3(c.normals, "a normal") ||
         check3(c.d1, "a direction") || check1(c.k1, "k1") || check1(c.k2, "k2") ||
         check1(c.quality, "the quality");
}

}  // namespace

namespace {
ScalarType resolve(Precision p, bool auto_is_float, const std::function<bool(std::string*)>& over) {
  if (p == Precision::Double || (p == Precision::Auto && !auto_is_float))
    return ScalarType::Float64;
  std::string what;
  if (!over(&what)) return ScalarType::Float32;
  // A format whose default is float writes double rather than infinity.
  if (p == Precision::Auto) return ScalarType::Float64;
  throw InputError(what + " is beyond the float range (3.4e38): write double precision instead");
}
}  // namespace

ScalarType field_type(Precision p, bool auto_is_float, const Cloud& cloud) {
  return resolve(p, auto_is_float, [&](std::string* what) { return beyond_float(cloud, what); });
}

ScalarType field_type(Precision p, bool auto_is_float, const Points& vertices) {
  return resolve(p, auto_is_float, [&](std::string* what) {
    Cloud c;
    c.positions = vertices;  // only when float was asked for
    return beyond_float(c, what);
  });
}

}  // namespace pointjet::io_detail
