// Normal orientation (orient.hpp): towards viewpoints, or by a minimum spanning tree of
// the symmetric k-NN graph, one connected component at a time.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/orient.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <string>
#include <tuple>
#include <vector>

namespace pointjet {
namespace {

void require_normals(const Cloud& cloud) {
  if (!cloud.has_normals() || cloud.normals.size() != cloud.size())
    throw InputError("orient: the cloud has no normals (compute them first, e.g. with jets)");
}

// The symmetric k-NN graph in compressed rows: the neighbours of i are
// adjacency[offsets[i] .. offsets[i + 1]), sorted and without repeats.
struct Graph {
  std::vector<std::size_t> offsets;
  std::vector<Index> adjacency;
};

Graph symmetric_graph(const NeighborTable& table) {
  const std::size_t n = table.n;
  const int k = table.k;
  Graph g;
  g.offsets.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int m = 1; m < k; ++m) {
      ++g.offsets[i + 1];
      ++g.offsets[std::size_t(table.row(i)[m]) + 1];
    }
  for (std::size_t i = 0; i < n; ++i) g.offsets[i + 1] += g.offsets[i];
  g.adjacency.resize(g.offsets[n]);
  std::vector<std::size_t> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    for (int m = 1; m < k; ++m) {
      const Index j = table.row(i)[m];
      g.adjacency[fill[i]++] = j;
      g.adjacency[fill[std::size_t(j)]++] = Index(i);
    }
  // Sort and drop repeats (i in j's row and j in i's): the order of the edges no longer
  // depends on how the rows were filled.
  std::vector<std::size_t> compact(n + 1, 0);
  std::size_t out = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = g.adjacency.begin() + std::ptrdiff_t(g.offsets[i]);
    const auto e = g.adjacency.begin() + std::ptrdiff_t(g.offsets[i + 1]);
    std::sort(b, e);
    const auto last = std::unique(b, e);
    for (auto it = b; it != last; ++it) g.adjacency[out++] = *it;
    compact[i + 1] = out;
  }
  g.adjacency.resize(out);
  g.offsets = std::move(compact);
  return g;
}

// Whether a consistently oriented component points inwards: by the vote of all its
// points, sum n . (p - centroid), which a closed or star-shaped surface wins outwards by a
// wide margin where a single seed (the farthest point, a noisy or thin tip) can be wrong.
// A component without an outside (flat: the vote is below 5% of sum |p - centroid|)
// votes for +z instead, then +y, +x.
bool component_points_inwards(const Cloud& cloud, const std::vector<Index>& component,
                              const Vec3& centroid) {
  double vote = 0, scale = 0;
  Vec3 axes = Vec3::Zero();
  for (Index i : component) {
    const Vec3 d = cloud.positions[i] - centroid;
    vote += cloud.normals[i].dot(d);
    scale += d.norm();
    axes += cloud.normals[i];
  }
  if (std::abs(vote) > 0.05 * scale) return vote < 0;
  for (int axis : {2, 1, 0})
    if (std::abs(axes[axis]) > 0.05 * double(component.size())) return axes[axis] < 0;
  return false;
}

}  // namespace

void flip_normal(Cloud& cloud, std::size_t i) {
  const Vec3 n = cloud.normals[i];
  cloud.normals[i] = -n;
  if (cloud.k1.size() == cloud.size() && cloud.k2.size() == cloud.size()) {
    const double k1 = cloud.k1[i];
    cloud.k1[i] = -cloud.k2[i];
    cloud.k2[i] = -k1;
  }
  // The new e_x is the old e_y = e_z x e_x (a right-handed frame, §5).
  if (cloud.d1.size() == cloud.size()) cloud.d1[i] = n.cross(cloud.d1[i]);
}

OrientReport orient_normals_towards(Cloud& cloud, const Points& viewpoints) {
  require_normals(cloud);
  if (viewpoints.size() != cloud.size())
    throw InputError("orient: " + std::to_string(viewpoints.size()) + " viewpoints for " +
                     std::to_string(cloud.size()) + " points");
  OrientReport r;
  r.components = 1;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!viewpoints[i].allFinite())
      throw InputError("orient: viewpoint " + std::to_string(i) + " is not finite");
    if (cloud.normals[i].dot(viewpoints[i] - cloud.positions[i]) < 0) {
      flip_normal(cloud, i);
      ++r.flipped;
    }
  }
  return r;
}

OrientReport orient_normals_towards(Cloud& cloud, const Vec3& viewpoint) {
  return orient_normals_towards(cloud, Points(cloud.size(), viewpoint));
}

Points scanner_positions(const Cloud& cloud) {
  const std::vector<double>* c[3] = {nullptr, nullptr, nullptr};
  const char* names[3] = {"scanner_x", "scanner_y", "scanner_z"};
  for (const ExtraProperty& e : cloud.extras)
    for (int a = 0; a < 3; ++a)
      if (e.name == names[a] && e.values.size() == cloud.size()) c[a] = &e.values;
  if (!c[0] || !c[1] || !c[2]) return {};
  Points out(cloud.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Vec3((*c[0])[i], (*c[1])[i], (*c[2])[i]);
  return out;
}

OrientReport orient_normals_mst(Cloud& cloud, const OrientParams& params, const RunOptions& run) {
  require_normals(cloud);
  if (params.k < 2) throw InputError("orient: k must be at least 2");
  if (!(params.curvature_weight >= 0) || !std::isfinite(params.curvature_weight))
    throw InputError("orient: curvature_weight must be a finite number, 0 or more");
  if (!(params.offset_weight >= 0) || !std::isfinite(params.offset_weight))
    throw InputError("orient: offset_weight must be a finite number, 0 or more");
  validate_points(cloud.positions, params.k);
  const std::size_t n = cloud.size();
  const Points& p = cloud.positions;

  const Graph g = symmetric_graph(build_neighbors(p, params.k, run.threads, run.progress));
  std::vector<double> kappa(n, 0.0);
  if (cloud.k1.size() == n && cloud.k2.size() == n)
    for (std::size_t i = 0; i < n; ++i) {
      const double v = std::max(std::abs(cloud.k1[i]), std::abs(cloud.k2[i]));
      kappa[i] = std::isfinite(v) ? v : 0.0;
    }
  const auto weight = [&](std::size_t i, std::size_t j) {
    const double dot = std::min(1.0, std::abs(cloud.normals[i].dot(cloud.normals[j])));
    const Vec3 e = p[j] - p[i];
    const double len = e.norm();
    // An edge along the normals leaves the tangent plane: it jumps to another sheet (the
    // far side of a thin wall, whose normal is antiparallel and so looks like a perfect
    // match to the first term).
    const double off =
        len > 0
            ? (std::abs(cloud.normals[i].dot(e)) + std::abs(cloud.normals[j].dot(e))) / (2 * len)
            : 0.0;
    return 1.0 - dot + params.offset_weight * off +
           params.curvature_weight * std::max(kappa[i], kappa[j]) * len;
  };

  const Points before = cloud.normals;
  OrientReport r;
  std::vector<std::uint8_t> seen(n, 0), done(n, 0);
  std::vector<Index> component, stack;
  // (weight, child, parent), smallest first; ties by index, so the tree is reproducible.
  using Edge = std::tuple<double, Index, Index>;
  std::priority_queue<Edge, std::vector<Edge>, std::greater<Edge>> heap;
  for (std::size_t start = 0; start < n; ++start) {
    if (seen[start]) continue;
    if (run.progress && !run.progress("orient", double(start) / double(n))) throw Cancelled();
    // The component of `start`, by an explicit stack.
    component.clear();
    stack.assign(1, Index(start));
    seen[start] = 1;
    while (!stack.empty()) {
      const Index i = stack.back();
      stack.pop_back();
      component.push_back(i);
      for (std::size_t e = g.offsets[i]; e < g.offsets[i + 1]; ++e) {
        const Index j = g.adjacency[e];
        if (!seen[j]) {
          seen[j] = 1;
          stack.push_back(j);
        }
      }
    }
    ++r.components;
    Vec3 centroid = Vec3::Zero();
    for (Index i : component) centroid += p[i];
    centroid /= double(component.size());
    Index seed = component.front();
    double far = -1;
    for (Index i : component) {
      const double d = (p[i] - centroid).squaredNorm();
      if (d > far || (d == far && i < seed)) far = d, seed = i;
    }
    heap.push({0.0, seed, seed});
    while (!heap.empty()) {
      const auto [w, child, parent] = heap.top();
      heap.pop();
      if (done[child]) continue;
      done[child] = 1;
      if (child != parent && cloud.normals[child].dot(cloud.normals[parent]) < 0)
        flip_normal(cloud, std::size_t(child));
      for (std::size_t e = g.offsets[child]; e < g.offsets[child + 1]; ++e) {
        const Index j = g.adjacency[e];
        if (!done[j]) heap.push({weight(std::size_t(child), std::size_t(j)), j, child});
      }
    }
    if (component_points_inwards(cloud, component, centroid))
      for (Index i : component) flip_normal(cloud, std::size_t(i));
  }
  for (std::size_t i = 0; i < n; ++i) r.flipped += cloud.normals[i].dot(before[i]) < 0;
  return r;
}

}  // namespace pointjet
