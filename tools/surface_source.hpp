// Where `sample` draws from and what `eval` measures against: a mesh file or one of the
// library's built-in analytic shapes (whose distance is exact).
#pragma once
#include <pointjet/shapes.hpp>
#include <pointjet/types.hpp>

#include <memory>
#include <optional>
#include <string>

namespace pointjet::cli {

struct SurfaceSource {
  std::string label;             // for summaries: "box (built-in, exact surface)" or the path
  std::unique_ptr<Shape> shape;  // the surface: a built-in shape or the mesh as a Shape
  std::optional<Mesh> mesh;      // the mesh itself when read from a file
};

// An existing file is read as a mesh (it must have faces); any other word must name a
// built-in shape. Throws InputError naming the file or listing the shapes.
SurfaceSource open_surface(const std::string& source);

// The help text that lists the built-in shapes.
const char* surface_source_help();

}  // namespace pointjet::cli
