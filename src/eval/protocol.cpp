// The benchmark's input protocols (docs/peers.md, "Protocol"): sampled + noise in units of s_d, and
// noisy mesh vertices.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/neighbors.hpp>

#include "eval/mesh_check.hpp"
#include "eval/spacing.hpp"

#include <cmath>
#include <string>

namespace pointjet {
namespace {

// The 3D s_d (docs/method.md §2) needs the 6 nearest others of each point.
constexpr int kSpacingK = 7;

// splitmix64: a noise seed that differs from the sampling seed in every bit pattern, so
// that one seed fixes a case and two cases with nearby seeds share nothing.
std::uint64_t derived_seed(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double spec_sampling_distance(const Points& points) {
  return detail::scaled_sampling_distance(points, kSpacingK);
}

}  // namespace

NoisyCase make_sampled_case(const Shape& surface, std::size_t n, double alpha, std::uint64_t seed) {
  if (!(alpha >= 0.0) || !std::isfinite(alpha))
    throw InputError("the noise (in s_d) must be a finite number >= 0");
  if (n < std::size_t(kSpacingK))
    throw InputError("sampling needs at least " + std::to_string(kSpacingK) + " points");
  SurfaceSample s = surface.sample(n, seed);
  NoisyCase c;
  c.sd = spec_sampling_distance(s.points);
  c.sigma = alpha == 0.0 ? 0.0 : alpha * c.sd;
  if (!std::isfinite(c.sigma))
    throw InputError("the noise sigma (" + std::to_string(alpha) +
                     " x s_d) is beyond the double range");
  c.noisy = s.points;
  add_gaussian_noise(c.noisy, c.sigma, derived_seed(seed));
  for (const Vec3& p : c.noisy)
    if (!p.allFinite()) throw InputError("the noise moves points beyond the double range");
  c.clean = std::move(s.points);
  c.clean_normals = std::move(s.normals);
  return c;
}

NoisyCase make_vertex_case(const Mesh& mesh, double fraction, std::uint64_t seed) {
  detail::check_mesh(mesh, "make_vertex_case");
  if (!(fraction >= 0.0) || !std::isfinite(fraction))
    throw InputError("the noise fraction must be a finite number >= 0");
  NoisyCase c;
  c.clean = mesh.vertices;
  // Vertex normals: area-weighted mean of the incident faces (the cross product's length
  // is twice the area), the usual choice; at creases it is the bisector.
  c.clean_normals.assign(mesh.vertices.size(), Vec3::Zero());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Vec3 cross = detail::face_cross(mesh, f);
    for (Index v : mesh.faces[f]) c.clean_normals[std::size_t(v)] += cross;
  }
  for (Vec3& n : c.clean_normals) n = n.norm() > 0.0 ? Vec3(n.normalized()) : Vec3(Vec3::UnitZ());
  c.sd = spec_sampling_distance(c.clean);
  c.sigma = fraction * mean_edge_length(mesh);
  c.noisy = c.clean;
  add_gaussian_noise(c.noisy, c.sigma, derived_seed(seed));
  return c;
}

}  // namespace pointjet
