// Analytic surfaces with exact distance: test data, demos and ground truth.
// Implemented in src/eval/shapes.cpp.
#pragma once
#include <pointjet/types.hpp>

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>

namespace pointjet {

struct SurfaceSample {
  Points points;
  Points normals;  // exact unit normals of the surface at each sample
};

// A surface that can be sampled uniformly by area and measured against exactly.
class Shape {
 public:
  virtual ~Shape() = default;
  virtual std::string name() const = 0;
  virtual double area() const = 0;
  // n points uniform by area, deterministic for a seed.
  virtual SurfaceSample sample(std::size_t n, std::uint64_t seed) const = 0;
  // Exact unsigned distance from p to the surface.
  virtual double distance(const Vec3& p) const = 0;
  // Unit normal of the surface at the point closest to p (sign arbitrary but fixed).
  virtual Vec3 normal_at_closest(const Vec3& p) const = 0;
  // Axis-aligned bounds of the surface (evaluation reports distances in units of its
  // diagonal). The default takes the bounds of a fixed sample; the built-in shapes and
  // meshes override it with the exact box.
  virtual Eigen::AlignedBox3d bounding_box() const;
  // Unoriented angle in degrees between n and the surface normal at the point closest
  // to p. Where several closest points tie (sharp edges of a box, a mesh's faces around
  // an edge) it is the smallest angle over them: every one of them is a right answer.
  virtual double normal_error_deg(const Vec3& p, const Vec3& n) const;
};

// Unoriented angle in degrees between two directions (0..90); 90 for a zero vector.
double unoriented_angle_deg(const Vec3& a, const Vec3& b);

std::unique_ptr<Shape> make_plane(double width = 1.0);  // z = 0, |x|,|y| <= width/2
std::unique_ptr<Shape> make_sphere(double radius = 1.0);
std::unique_ptr<Shape> make_cylinder(double radius = 1.0, double height = 2.0);  // axis z, open
std::unique_ptr<Shape> make_torus(double major = 1.0, double minor = 0.35);      // axis z
std::unique_ptr<Shape> make_paraboloid(double a, double b, double half_width);  // z = a x^2 + b y^2
std::unique_ptr<Shape> make_box(const Vec3& size);                         // sharp edges, centred
std::unique_ptr<Shape> make_rounded_box(const Vec3& size, double radius);  // edges rounded
// By name for the CLI: "plane", "sphere", "cylinder", "torus", "box", "rounded-box",
// "paraboloid"; throws InputError for others.
std::unique_ptr<Shape> make_shape(const std::string& name);

// Adds isotropic Gaussian noise of standard deviation sigma, deterministic for a seed.
void add_gaussian_noise(Points& points, double sigma, std::uint64_t seed);

}  // namespace pointjet
