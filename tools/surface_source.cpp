#include "surface_source.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

#include <filesystem>

namespace pointjet::cli {

SurfaceSource open_surface(const std::string& source) {
  SurfaceSource s;
  std::error_code ec;
  if (std::filesystem::is_regular_file(source, ec)) {
    s.mesh = read_mesh(source);
    if (s.mesh->faces.empty())
      throw InputError(source + ": no faces: a reference surface must be a triangle mesh");
    s.shape = make_mesh_surface(*s.mesh);
    s.label = source;
    return s;
  }
  // A word with a slash or a dot is meant as a file: say that it is missing.
  if (source.find_first_of("/.") != std::string::npos) throw InputError(source + ": no such file");
  s.shape = make_shape(source);  // throws InputError listing the shapes
  s.label = source + " (built-in, exact surface)";
  return s;
}

const char* surface_source_help() {
  return "A mesh file (.off, .ply with faces) or a built-in shape: plane, sphere, cylinder, "
         "torus, box (unit cube, sharp edges), rounded-box, paraboloid";
}

}  // namespace pointjet::cli
