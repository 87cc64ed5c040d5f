// Crease edges of a mesh and the distance to them: the "near an edge" split of docs/peers.md.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>

#include "core/parallel.hpp"
#include "eval/mesh_check.hpp"

#include <algorithm>
#include <map>

namespace pointjet {

std::vector<std::array<Index, 2>> crease_edges(const Mesh& mesh, double angle_deg) {
  detail::check_mesh(mesh, "crease_edges");
  // Faces around each undirected edge, in a sorted map so the output order is fixed.
  std::map<std::pair<Index, Index>, std::vector<std::size_t>> around;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int e = 0; e < 3; ++e) {
      const Index a = mesh.faces[f][e], b = mesh.faces[f][(e + 1) % 3];
      if (a != b) around[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<std::array<Index, 2>> creases;
  for (const auto& [edge, faces] : around) {
    bool crease = faces.size() != 2;
    if (!crease) {
      const Vec3 n0 = detail::face_cross(mesh, faces[0]), n1 = detail::face_cross(mesh, faces[1]);
      // Oriented normals: a fold by more than angle_deg, either way, is a crease.
      const double c = n0.dot(n1), s = n0.cross(n1).norm();
      crease = std::atan2(s, c) * 180.0 / 3.14159265358979323846 > angle_deg;
    }
    if (crease) creases.push_back({edge.first, edge.second});
  }
  return creases;
}

std::vector<double> crease_distances(const Points& points, const Mesh& mesh, double angle_deg,
                                     int threads) {
  const auto edges = crease_edges(mesh, angle_deg);
  std::vector<double> d(points.size(), INFINITY);
  if (edges.empty()) return d;
  // Each edge as a triangle (a, b, b) of zero area: the BVH measures the segment exactly.
  Mesh segments;
  segments.vertices = mesh.vertices;
  for (const auto& e : edges) segments.faces.push_back({e[0], e[1], e[1]});
  const MeshDistance index(std::move(segments));
  detail::parallel_for(points.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) d[i] = index.distance(points[i]);
  });
  return d;
}

}  // namespace pointjet
