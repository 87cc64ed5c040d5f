// A consistent orientation of the normals (docs/outliers.md, "Orientation"). The jets'
// normals have an arbitrary sign (docs/method.md §5); these calls choose it, either
// towards a known scanner position or by propagation over the neighbour graph.
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/params.hpp>
#include <pointjet/types.hpp>

#include <cstddef>

namespace pointjet {

struct OrientParams {
  int k = 25;  // neighbours per point in the graph (made symmetric), the point included
  // Edge weight 1 - |n_i . n_j| + curvature_weight x max(kappa_i, kappa_j) x |p_i - p_j|,
  // kappa = max(|k1|, |k2|) of the point's jet (when the cloud has curvatures): the tree
  // prefers to cross a crease, where the normal's sign is ambiguous, last. Off by default:
  // on the development meshes it lost 0.02-2.3 points of outward share (docs/outliers.md).
  double curvature_weight = 0.0;
  // + offset_weight x (|n_i . e| + |n_j . e|) / (2 |e|), e = p_j - p_i: how far the edge
  // leaves the tangent planes, which an edge across a thin wall does. Off by default, as
  // the development meshes chose (fandisk lost 2.3 points of outward share with it, bull
  // and armadillo were level); on the held-out couplingdown, thin-walled, it took the
  // share from 82.5% to 99.7% (docs/outliers.md).
  double offset_weight = 0.0;
};

struct OrientReport {
  std::size_t components = 0;  // connected components of the graph, each oriented alone
  std::size_t flipped = 0;     // normals whose sign was changed
};

// Orients every normal by a minimum spanning tree of the symmetric k-NN graph (Prim's
// algorithm, a heap, no recursion): each tree edge gives the child the sign that agrees
// with its parent. Each connected component is oriented on its own: the tree grows from
// its point farthest from its centroid, then the whole component is turned outwards by
// the vote of its points, sum n . (p - centroid) (+z for a flat component). A flip also
// turns the curvatures and the principal direction with the normal (docs/method.md §5).
// Throws InputError when the cloud has no normals, fewer than k points or a non-finite
// coordinate, or k < 2. Deterministic for any thread count.
OrientReport orient_normals_mst(Cloud& cloud, const OrientParams& params = {},
                                const RunOptions& run = {});

// Orients every normal towards `viewpoint` (n . (viewpoint - p) >= 0).
OrientReport orient_normals_towards(Cloud& cloud, const Vec3& viewpoint);
// The same with one viewpoint per point (a merged scan's scanner positions).
OrientReport orient_normals_towards(Cloud& cloud, const Points& viewpoints);

// The per-point scanner positions that `merge` writes (extra properties scanner_x,
// scanner_y, scanner_z); empty when the cloud has none.
Points scanner_positions(const Cloud& cloud);

// Flips point i's normal, with its curvatures and principal direction (§5).
void flip_normal(Cloud& cloud, std::size_t i);

}  // namespace pointjet
