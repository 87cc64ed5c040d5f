// Measuring a result against a clean reference surface: mesh sampling, the noise
// protocols, exact point-to-mesh distance and the metrics.
#pragma once
#include <pointjet/shapes.hpp>
#include <pointjet/types.hpp>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pointjet {

// --- meshes as reference surfaces ------------------------------------------------------

// n points uniform by area on the mesh, deterministic for a seed; `normals` are the unit
// normals of the faces the points lie on. Throws InputError for a mesh without area or
// with an out-of-range index.
SurfaceSample sample_mesh(const Mesh& mesh, std::size_t n, std::uint64_t seed);

// Mean length of the mesh's edges (each edge counted once).
double mean_edge_length(const Mesh& mesh);

// Exact point-to-triangle distance (as Metro) over a bounding volume hierarchy of the
// faces. Queries are const and thread-safe. Faces of zero area are kept for distance
// (they are segments or points) but never chosen for a normal when another face ties.
class MeshDistance {
 public:
  explicit MeshDistance(Mesh mesh);
  ~MeshDistance();
  MeshDistance(MeshDistance&&) noexcept;
  MeshDistance& operator=(MeshDistance&&) noexcept;

  struct Closest {
    double distance = INFINITY;
    Vec3 point = Vec3::Zero();  // the closest point on the mesh
    Index face = -1;            // a face that holds it
  };
  Closest closest(const Vec3& p) const;
  double distance(const Vec3& p) const { return closest(p).distance; }

  // Every face whose distance to p is within `tolerance` of the smallest one (the faces
  // around an edge or vertex that p is closest to), nearest first.
  std::vector<Index> closest_faces(const Vec3& p, double tolerance) const;

  const Mesh& mesh() const;
  Vec3 face_normal(Index face) const;  // unit; +z for a face of zero area
  double area() const;
  Eigen::AlignedBox3d bounding_box() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A mesh seen as a Shape (name "mesh"): uniform sampling, exact distance, and the
// normal of the closest face.
std::unique_ptr<Shape> make_mesh_surface(Mesh mesh);

// --- sharp features of a reference mesh ------------------------------------------------

// Crease edges: edges whose two faces' normals differ by more than `angle_deg`, plus
// boundary and non-manifold edges (one face, or more than two). Each edge once.
std::vector<std::array<Index, 2>> crease_edges(const Mesh& mesh, double angle_deg = 30.0);

// Distance from each point to the nearest crease edge of the mesh (INFINITY for all when
// it has none): to split results into "near a crease" and "on a face".
std::vector<double> crease_distances(const Points& points, const Mesh& mesh,
                                     double angle_deg = 30.0, int threads = 0);

// --- the input protocols ---------------------------------------------------------------

// One test input: clean points with their true normals and the noisy copy the filters get.
struct NoisyCase {
  Points clean;
  Points clean_normals;
  Points noisy;
  double sd = 0;     // §1 sampling distance of the clean points
  double sigma = 0;  // standard deviation of the noise that was added (world units)
};

// n points sampled uniformly (seed), then Gaussian noise of sigma = alpha * s_d with
// s_d from neighbors.hpp's sampling_distance on the clean samples (noise seed derived
// from seed, so one seed fixes the whole case).
NoisyCase make_sampled_case(const Shape& surface, std::size_t n, double alpha, std::uint64_t seed);

// The paper's Figure 1: the mesh's vertices with noise of `fraction` x mean edge length.
NoisyCase make_vertex_case(const Mesh& mesh, double fraction, std::uint64_t seed);

// --- metrics --------------------------------------------------------------------------

struct Metrics {
  std::size_t points = 0;
  // Point-to-surface distance in world units, in s_d and in bounding-box diagonals of the
  // reference surface.
  double rms = 0, mean = 0, max = 0;
  double sd = 0, diagonal = 0;
  double rms_sd = 0, mean_sd = 0, max_sd = 0;
  double rms_diagonal = 0, mean_diagonal = 0, max_diagonal = 0;
  // Unoriented normal error acos|n . n_gt| in degrees against the normal at the closest
  // point (NaN when no normals were given). p95 by nearest rank.
  bool has_normals = false;
  double normal_mean_deg = NAN, normal_p95_deg = NAN;
};

struct EvaluateOptions {
  // The s_d the distances are divided by; 0 = the §1 s_d of as many clean samples of the
  // reference surface as there are points (seed 1), i.e. the protocol's s_d.
  double sd = 0;
  int threads = 0;  // 0 = all cores
};

// `normals` may be empty; otherwise one normal per point. Throws InputError for no
// points, a non-finite point or a count mismatch.
Metrics evaluate(const Points& points, const Points& normals, const Shape& surface,
                 const EvaluateOptions& options = {});
Metrics evaluate(const Points& points, const Points& normals, const Mesh& surface,
                 const EvaluateOptions& options = {});

// The per-point figures behind the metrics.
std::vector<double> point_distances(const Points& points, const Shape& surface, int threads = 0);
std::vector<double> normal_errors_deg(const Points& points, const Points& normals,
                                      const Shape& surface, int threads = 0);

// One line for logs and tables: "rms 0.123 sd, max 1.2 sd, normals 3.1 / 11.4 deg".
std::string to_string(const Metrics& m);

}  // namespace pointjet
