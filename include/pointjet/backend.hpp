// The stages every backend implements (DESIGN.md): the pipeline talks only to this.
#pragma once
#include <pointjet/filters.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/params.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pointjet {

// Counts of §13 that a stage reports, each a number of points of the stage.
struct StageReport {
  std::size_t degenerate = 0;   // jets that fell back
  std::size_t underflowed = 0;  // points that kept their input: no neighbour's jet had a say
  std::size_t missed_rays = 0;  // points with a non-drifting ray that missed a jet
  // The cloud-wide median the stage used (curvature: §8 ||dGamma||; normals: §9 predictor
  // spread), measured or given in PassScales; -1 when it used none.
  double median = -1;
};

// A backend owns the per-point state of a pass (points, neighbour table, jets, filtered
// values) in its own storage and precision. Each stage reads only the previous stage's
// output (double-buffered), so results never depend on processing order.
class Backend {
 public:
  virtual ~Backend() = default;
  // Human-readable, e.g. "cpu (reference, 2 threads)" or "opencl (pthread-..., PoCL)".
  virtual std::string name() const = 0;

  // Stage 0: the current points and their neighbour table (rebuilt every pass).
  virtual void set_points(const Points& points, const NeighborTable& table) = 0;
  // The same, handing the table over: a backend that keeps it on the host moves it in
  // instead of copying, one that uploads it frees the host copy once uploaded. The
  // pipeline uses this one (docs/benchmarks.md section 3: peak memory).
  virtual void set_points(const Points& points, NeighborTable&& table) {
    set_points(points, static_cast<const NeighborTable&>(table));
  }
  // A backend that computes in float relative to a centre takes, by default, the bounding
  // box centre of each set_points. The pipeline, whose points are already in the working
  // frame (§16), fixes it at that frame's origin: a tile (tiles.hpp) then computes in the
  // same floats as the whole cloud. Default: ignored (the reference backend is double).
  virtual void fix_float_centre(const Vec3& centre) { (void)centre; }
  // What the caller still needs of the state until the next set_points.
  enum class Keep {
    Results,  // read_jets and read_points: the table and every stage's scratch may go
    Nothing,  // nothing: a new set_points follows
  };
  // Lets a backend free the state the caller no longer needs (the pipeline calls it
  // between passes and before reading the results). Afterwards, until the next
  // set_points, only read_jets / read_points (Keep::Results) are valid. Default: keeps all.
  virtual void release(Keep keep) { (void)keep; }
  // §2: per-point noise samples, residual and offset (see jet_noise_samples in jets.hpp).
  virtual NoiseSamples jet_noise_samples(const JetParams& params) = 0;
  // §3, "Scale": where the table's rows are wider than their base neighbourhood, chooses
  // per point the share of the wider row its jet fits (select_jet_scales in jets.hpp),
  // for every later estimate_jets until release_wide_rows or the next set_points; a no-op
  // returning 0 otherwise. sigma_n in the points' units, as estimate_jets takes it.
  // Returns how many points take a share above 0.
  virtual std::size_t select_jet_scales(const JetParams& params, double sigma_n) = 0;
  // §3, "Scale": the pass's scale-chosen jets are fitted; lets a backend free the entries
  // of the rows beyond N_k(i), which no later stage reads. Later estimate_jets calls (the
  // output jets, §10 step 7) fit N_k(i).
  virtual void release_wide_rows() = 0;
  // §3: jets and quality of every point.
  virtual StageReport estimate_jets(const JetParams& params, double sd, double sigma_n) = 0;
  // §8, curvature: every jet gets its filtered Gamma (re-projected on its normal).
  virtual StageReport filter_curvature(const FilterParams& params, const PassScales& scales) = 0;
  // §8, normals (§9: iterated in the robust profile).
  virtual StageReport filter_normals(const FilterParams& params, const PassScales& scales,
                                     NormalFilter variant) = 0;
  // §10, the jet update: normal := filtered normal, Gamma re-projected on it; origin stays.
  virtual void update_jets() = 0;
  // §8, points: the filtered positions.
  virtual StageReport filter_points(const FilterParams& params, const PassScales& scales,
                                    PointFilter variant) = 0;

  // The PointFlag bits of every point of the pass so far, in set_points' order (valid
  // until the next set_points, also after release(Keep::Results)).
  virtual std::vector<std::uint8_t> read_point_flags() = 0;
  // Results, converted to double on the host.
  virtual JetSet read_jets() = 0;
  virtual Points read_points() = 0;
  // The jets of read_jets in chunks of consecutive points, in order: visit(first, jets)
  // with jets[m] the jet of point first + m. A caller that converts them (the pipeline's
  // outputs) then never holds every jet in double at once. Default: one chunk.
  using JetVisitor = std::function<void(std::size_t first, const std::vector<Jet>& jets)>;
  virtual void visit_jets(const JetVisitor& visit) { visit(0, read_jets().jets); }
};

enum class BackendKind { Auto, OpenCL, Reference };
const char* to_string(BackendKind k);
BackendKind backend_from_string(const char* s);  // "auto" | "opencl" | "cpu"; throws InputError

// Options of the OpenCL backend.
struct OpenCLOptions {
  // "" = the first GPU, else the first CPU device; "gpu" / "cpu" = the first of that type;
  // "PLATFORM:DEVICE" = indices (as `pointjet info` lists them).
  std::string device;
  // Points per work-item of the kernels: 2, 4, 8 or 16; 0 = by device (a CPU: as many as
  // its SIMD registers hold, a GPU: 2, which leaves registers for occupancy).
  int lanes = 0;
};

struct BackendOptions {
  BackendKind kind = BackendKind::Auto;
  RunOptions run;  // the reference path's threads; progress and cancellation of every stage
  OpenCLOptions opencl;
};

// The reference backend (double, Eigen, threads). Never fails.
std::unique_ptr<Backend> make_reference_backend(const BackendOptions& options);
// The OpenCL backend; throws OpenCLError when no device or the kernels fail to build,
// InputError for a malformed device selector or lane count.
std::unique_ptr<Backend> make_opencl_backend(const BackendOptions& options);

// A backend and why it was chosen.
struct SelectedBackend {
  std::unique_ptr<Backend> backend;
  // e.g. "requested", or "OpenCL unavailable (no OpenCL platform found (error -1001)):
  // using cpu (reference, 2 threads)"
  std::string note;
};
// Auto: OpenCL when a device exists (and its kernels build), else the reference path.
SelectedBackend select_backend(const BackendOptions& options);
std::unique_ptr<Backend> make_backend(const BackendOptions& options);

// OpenCL backends keep, between calls and after they are destroyed, each device's
// context, its built programs and a pool of device buffers, so that the next preset
// reuses them. A long-lived program frees all of that here (e.g. after a batch): the
// next OpenCL backend creates them again (and builds its programs again, ~1 s). Backends
// still alive keep working; the memory of their own state is theirs to free
// (Backend::release(Keep::Nothing), or destroying them). Thread-safe; a no-op without OpenCL.
void release_opencl_caches();

}  // namespace pointjet
