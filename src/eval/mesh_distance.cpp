// MeshDistance: a bounding volume hierarchy over the faces, queried for the exact closest
// point. Build O(F log F); a query visits the nodes nearer than the best face so far,
// nearest child first.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>

#include "eval/mesh_check.hpp"
#include "eval/triangle_distance.hpp"

#include <algorithm>
#include <numeric>

namespace pointjet {

struct MeshDistance::Impl {
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children; -1 for a leaf
    int first = 0, count = 0;   // leaf: faces order[first, first + count)
  };
  static constexpr int kLeafSize = 4;

  Mesh mesh;
  std::vector<Node> nodes;
  std::vector<Index> order;      // faces in leaf order
  std::vector<Vec3> normals;     // unit face normals (+z for zero area)
  std::vector<bool> degenerate;  // zero area
  double area = 0;
  Eigen::AlignedBox3d bounds;

  explicit Impl(Mesh m) : mesh(std::move(m)) {
    detail::check_mesh(mesh, "MeshDistance");
    const std::size_t nf = mesh.faces.size();
    normals.resize(nf);
    degenerate.resize(nf);
    std::vector<Vec3> centroid(nf);
    for (std::size_t f = 0; f < nf; ++f) {
      const Vec3 cross = detail::face_cross(mesh, f);
      const double len = cross.norm();
      area += 0.5 * len;
      degenerate[f] = !(len > 0.0);
      normals[f] = degenerate[f] ? Vec3::UnitZ() : Vec3(cross / len);
      centroid[f] = Vec3::Zero();
      for (Index v : mesh.faces[f]) centroid[f] += mesh.vertices[std::size_t(v)] / 3.0;
    }
    for (const auto& t : mesh.faces)
      for (Index v : t) bounds.extend(mesh.vertices[std::size_t(v)]);
    order.resize(nf);
    std::iota(order.begin(), order.end(), Index(0));
    nodes.reserve(2 * nf / kLeafSize + 2);
    build(0, int(nf), centroid);
  }

  Eigen::AlignedBox3d face_box(Index f) const {
    Eigen::AlignedBox3d b;
    for (Index v : mesh.faces[std::size_t(f)]) b.extend(mesh.vertices[std::size_t(v)]);
    return b;
  }

  // Median split of the centroids along the longest axis of their bounds.
  int build(int first, int count, const std::vector<Vec3>& centroid) {
    const int id = int(nodes.size());
    nodes.emplace_back();
    Eigen::AlignedBox3d box, cbox;
    for (int i = first; i < first + count; ++i) {
      box.extend(face_box(order[std::size_t(i)]));
      cbox.extend(centroid[std::size_t(order[std::size_t(i)])]);
    }
    nodes[std::size_t(id)].box = box;
    if (count <= kLeafSize) {
      nodes[std::size_t(id)].first = first;
      nodes[std::size_t(id)].count = count;
      return id;
    }
    int axis = 0;
    cbox.diagonal().maxCoeff(&axis);
    const int half = count / 2;
    std::nth_element(order.begin() + first, order.begin() + first + half,
                     order.begin() + first + count, [&](Index a, Index b) {
                       const double ca = centroid[std::size_t(a)][axis],
                                    cb = centroid[std::size_t(b)][axis];
                       return ca < cb || (ca == cb && a < b);
                     });
    const int left = build(first, half, centroid);
    const int right = build(first + half, count - half, centroid);
    nodes[std::size_t(id)].left = left;
    nodes[std::size_t(id)].right = right;
    return id;
  }

  Vec3 closest_on_face(const Vec3& p, Index f) const {
    const auto& t = mesh.faces[std::size_t(f)];
    return detail::closest_on_triangle(p, mesh.vertices[std::size_t(t[0])],
                                       mesh.vertices[std::size_t(t[1])],
                                       mesh.vertices[std::size_t(t[2])]);
  }

  // Visits every face whose node box is nearer than limit2() (squared), nearest first;
  // visit(face) may lower the limit.
  template <class Limit, class Visit>
  void traverse(const Vec3& p, Limit limit2, Visit visit) const {
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes[std::size_t(stack[--top])];
      if (node.box.squaredExteriorDistance(p) > limit2()) continue;
      if (node.left < 0) {
        for (int i = node.first; i < node.first + node.count; ++i) visit(order[std::size_t(i)]);
        continue;
      }
      const double dl = nodes[std::size_t(node.left)].box.squaredExteriorDistance(p);
      const double dr = nodes[std::size_t(node.right)].box.squaredExteriorDistance(p);
      // Push the farther child first so that the nearer one is visited first.
      if (dl <= dr) {
        stack[top++] = node.right;
        stack[top++] = node.left;
      } else {
        stack[top++] = node.left;
        stack[top++] = node.right;
      }
    }
  }
};

MeshDistance::MeshDistance(Mesh mesh) : impl_(std::make_unique<Impl>(std::move(mesh))) {}
MeshDistance::~MeshDistance() = default;
MeshDistance::MeshDistance(MeshDistance&&) noexcept = default;
MeshDistance& MeshDistance::operator=(MeshDistance&&) noexcept = default;

MeshDistance::Closest MeshDistance::closest(const Vec3& p) const {
  Closest best;
  double best2 = INFINITY;
  impl_->traverse(
      p, [&] { return best2; },
      [&](Index f) {
        const Vec3 q = impl_->closest_on_face(p, f);
        const double d2 = (q - p).squaredNorm();
        // Among equal distances a face with area wins, then the lower index: the answer
        // does not depend on the traversal order.
        const bool better =
            d2 < best2 ||
            (d2 == best2 && best.face >= 0 &&
             (impl_->degenerate[std::size_t(best.face)] > impl_->degenerate[std::size_t(f)] ||
              (impl_->degenerate[std::size_t(best.face)] == impl_->degenerate[std::size_t(f)] &&
               f < best.face)));
        if (better) {
          best2 = d2;
          best.point = q;
          best.face = f;
        }
      });
  best.distance = std::sqrt(best2);
  return best;
}

std::vector<Index> MeshDistance::closest_faces(const Vec3& p, double tolerance) const {
  const double limit = closest(p).distance + std::max(tolerance, 0.0);
  const double limit2 = limit * limit;
  std::vector<std::pair<double, Index>> found;
  impl_->traverse(
      p, [&] { return limit2; },
      [&](Index f) {
        const double d2 = (impl_->closest_on_face(p, f) - p).squaredNorm();
        if (d2 <= limit2) found.emplace_back(d2, f);
      });
  std::sort(found.begin(), found.end());
  // Faces of zero area have no normal of their own: drop them when others tie.
  const bool any_with_area = std::any_of(found.begin(), found.end(), [&](const auto& e) {
    return !impl_->degenerate[std::size_t(e.second)];
  });
  std::vector<Index> faces;
  for (const auto& [d2, f] : found)
    if (!any_with_area || !impl_->degenerate[std::size_t(f)]) faces.push_back(f);
  return faces;
}

const Mesh& MeshDistance::mesh() const { return impl_->mesh; }
Vec3 MeshDistance::face_normal(Index face) const { return impl_->normals.at(std::size_t(face)); }
double MeshDistance::area() const { return impl_->area; }
Eigen::AlignedBox3d MeshDistance::bounding_box() const { return impl_->bounds; }

}  // namespace pointjet
