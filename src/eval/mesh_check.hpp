// Internal: the checks every mesh consumer of src/eval makes first.
#pragma once
#include <pointjet/types.hpp>

namespace pointjet::detail {

// Throws InputError (naming `who`) for a mesh without faces, an index out of range or a
// non-finite vertex.
void check_mesh(const Mesh& mesh, const char* who);

// Twice the area vector of a face: its direction is the face normal.
inline Vec3 face_cross(const Mesh& mesh, std::size_t f) {
  const auto& t = mesh.faces[f];
  const Vec3& a = mesh.vertices[std::size_t(t[0])];
  return (mesh.vertices[std::size_t(t[1])] - a).cross(mesh.vertices[std::size_t(t[2])] - a);
}

}  // namespace pointjet::detail
