// A mesh as a Shape: what evaluate() and the protocols need from a reference surface.
#include <pointjet/eval.hpp>

#include <algorithm>

namespace pointjet {
namespace {

class MeshSurface final : public Shape {
 public:
  explicit MeshSurface(Mesh mesh) : index_(std::move(mesh)) {}
  std::string name() const override { return "mesh"; }
  double area() const override { return index_.area(); }
  SurfaceSample sample(std::size_t n, std::uint64_t seed) const override {
    return sample_mesh(index_.mesh(), n, seed);
  }
  double distance(const Vec3& p) const override { return index_.distance(p); }
  Vec3 normal_at_closest(const Vec3& p) const override {
    return index_.face_normal(index_.closest(p).face);
  }
  Eigen::AlignedBox3d bounding_box() const override { return index_.bounding_box(); }

  // Around an edge or a vertex several faces are closest: the best of them counts.
  double normal_error_deg(const Vec3& p, const Vec3& n) const override {
    const double tolerance = 1e-9 * index_.bounding_box().diagonal().norm();
    double best = 90.0;
    for (Index f : index_.closest_faces(p, tolerance))
      best = std::min(best, unoriented_angle_deg(n, index_.face_normal(f)));
    return best;
  }

 private:
  MeshDistance index_;
};

}  // namespace

std::unique_ptr<Shape> make_mesh_surface(Mesh mesh) {
  return std::make_unique<MeshSurface>(std::move(mesh));
}

}  // namespace pointjet
