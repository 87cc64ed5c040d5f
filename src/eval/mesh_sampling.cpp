// Uniform sampling of a triangle mesh and its edge statistics.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>

#include "eval/mesh_check.hpp"
#include "eval/random.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

namespace pointjet {

namespace detail {
void check_mesh(const Mesh& mesh, const char* who) {
  if (mesh.faces.empty()) throw InputError(std::string(who) + ": the mesh has no faces");
  const auto nv = mesh.vertices.size();
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (Index v : mesh.faces[f])
      if (v < 0 || std::size_t(v) >= nv)
        throw InputError(std::string(who) + ": face " + std::to_string(f) + " has vertex index " +
                         std::to_string(v) + ", out of range for " + std::to_string(nv) +
                         " vertices");
  for (std::size_t v = 0; v < nv; ++v)
    if (!mesh.vertices[v].allFinite())
      throw InputError(std::string(who) + ": vertex " + std::to_string(v) + " is not finite");
}
}  // namespace detail

SurfaceSample sample_mesh(const Mesh& mesh, std::size_t n, std::uint64_t seed) {
  detail::check_mesh(mesh, "sample_mesh");
  // Cumulative areas: a uniform draw in [0, total) picks each face with probability
  // proportional to its area; faces of zero area are never picked.
  std::vector<double> cumulative(mesh.faces.size());
  double total = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    total += 0.5 * detail::face_cross(mesh, f).norm();
    cumulative[f] = total;
  }
  if (!(total > 0.0)) throw InputError("the mesh has zero area: there is no surface to sample");

  detail::Random rng(seed);
  SurfaceSample s;
  s.points.reserve(n);
  s.normals.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double pick = rng.uniform() * total;
    std::size_t f = std::size_t(std::upper_bound(cumulative.begin(), cumulative.end(), pick) -
                                cumulative.begin());
    f = std::min(f, mesh.faces.size() - 1);
    // Uniform in the triangle: sqrt of the first draw spreads the points by area.
    const double r = std::sqrt(rng.uniform()), t = rng.uniform();
    const auto& tri = mesh.faces[f];
    const Vec3& a = mesh.vertices[std::size_t(tri[0])];
    const Vec3& b = mesh.vertices[std::size_t(tri[1])];
    const Vec3& c = mesh.vertices[std::size_t(tri[2])];
    s.points.push_back((1 - r) * a + r * (1 - t) * b + r * t * c);
    s.normals.push_back(detail::face_cross(mesh, f).normalized());
  }
  return s;
}

double mean_edge_length(const Mesh& mesh) {
  detail::check_mesh(mesh, "mean_edge_length");
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(mesh.faces.size() * 2);
  double sum = 0;
  std::size_t count = 0;
  for (const auto& t : mesh.faces)
    for (int e = 0; e < 3; ++e) {
      const auto u = std::uint32_t(std::min(t[e], t[(e + 1) % 3]));
      const auto v = std::uint32_t(std::max(t[e], t[(e + 1) % 3]));
      if (!seen.insert((std::uint64_t(u) << 32) | v).second) continue;
      sum += (mesh.vertices[u] - mesh.vertices[v]).norm();
      ++count;
    }
  return sum / double(count);
}

}  // namespace pointjet
