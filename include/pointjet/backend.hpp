// The stages every backend implements (DESIGN.md): the pipeline talks only to this.
#pragma once
#include <pointjet/filters.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/params.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pointjet {

// Counts of SPEC 7 that a stage reports.
struct StageReport {
  std::size_t degenerate = 0;   // jets that fell back
  std::size_t underflowed = 0;  // points whose weight sum underflowed (kept their input)
  std::size_t missed_rays = 0;  // non-drifting rays that missed a jet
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
  // What the caller still needs of the state until the next set_points.
  enum class Keep {
    Results,  // read_jets and read_points: the table and every stage's scratch may go
    Nothing,  // nothing: a new set_points follows
  };
  // Lets a backend free the state the caller no longer needs (the pipeline calls it
  // between passes and before reading the results). Afterwards, until the next
  // set_points, only read_jets / read_points (Keep::Results) are valid. Default: keeps all.
  virtual void release(Keep keep) { (void)keep; }
  // R2: per-point noise samples, residual and offset (see jet_noise_samples in jets.hpp).
  virtual NoiseSamples jet_noise_samples(const JetParams& params) = 0;
  // SPEC 1: jets and quality of every point.
  virtual StageReport estimate_jets(const JetParams& params, double sd, double sigma_n) = 0;
  // SPEC 4, curvature: every jet gets its filtered Gamma (re-projected on its normal).
  virtual StageReport filter_curvature(const FilterParams& params, const PassScales& scales) = 0;
  // SPEC 4, normals (R7: iterated in the robust profile).
  virtual StageReport filter_normals(const FilterParams& params, const PassScales& scales,
                                     NormalFilter variant) = 0;
  // SPEC 5 step 5: normal := filtered normal, Gamma re-projected on it; origin stays.
  virtual void update_jets() = 0;
  // SPEC 4, points: the filtered positions.
  virtual StageReport filter_points(const FilterParams& params, const PassScales& scales,
                                    PointFilter variant) = 0;

  // Results, converted to double on the host.
  virtual void read_jets(JetSet& out) = 0;
  virtual void read_points(Points& out) = 0;
  // The jets of read_jets in chunks of consecutive points, in order: visit(first, jets)
  // with jets[m] the jet of point first + m. A caller that converts them (the pipeline's
  // outputs) then never holds every jet in double at once. Default: one chunk.
  using JetVisitor = std::function<void(std::size_t first, const std::vector<Jet>& jets)>;
  virtual void visit_jets(const JetVisitor& visit) {
    JetSet all;
    read_jets(all);
    visit(0, all.jets);
  }
};

enum class BackendKind { Auto, OpenCL, Reference };
const char* to_string(BackendKind k);
BackendKind backend_from_string(const char* s);  // "auto" | "opencl" | "cpu"; throws InputError

struct BackendOptions {
  BackendKind kind = BackendKind::Auto;
  int threads = 0;            // reference path threads (0 = all cores)
  std::string opencl_device;  // "" = first GPU, else first CPU; or "PLATFORM:DEVICE" indices.
                              // Environment POINTJET_OPENCL_DEVICE overrides when empty.
  ProgressCallback progress;
};

// The reference backend (double, Eigen, threads). Never fails.
std::unique_ptr<Backend> make_reference_backend(const BackendOptions& options);
// The OpenCL backend; throws OpenCLError when no device or the kernels fail to build.
std::unique_ptr<Backend> make_opencl_backend(const BackendOptions& options);
// Auto: OpenCL when a device exists, else the reference path. `note` says which was used
// and why (e.g. "no OpenCL platform found (error -1001): using the CPU reference path").
std::unique_ptr<Backend> make_backend(const BackendOptions& options, std::string* note = nullptr);

}  // namespace pointjet
