// The reference backend: the stages of backend.hpp on the CPU in double precision, by
// the functions of jets.hpp and filters.hpp. It is the yardstick the OpenCL path is
// validated against, so it adds no math of its own: it only holds the pass's state.
#include <pointjet/backend.hpp>
#include <pointjet/errors.hpp>

#include "core/parallel.hpp"

#include <string>
#include <utility>

namespace pointjet {
namespace {

class ReferenceBackend final : public Backend {
 public:
  explicit ReferenceBackend(const BackendOptions& options) : run_(options.run) {}

  std::string name() const override {
    return "cpu (reference, " + std::to_string(detail::resolve_threads(run_.threads)) + " threads)";
  }

  void set_points(const Points& points, const NeighborTable& table) override {
    set_points(points, NeighborTable(table));
  }

  void set_points(const Points& points, NeighborTable&& table) override {
    if (table.n != points.size())
      throw InputError("set_points: neighbour table has " + std::to_string(table.n) + " rows for " +
                       std::to_string(points.size()) + " points");
    // The previous pass's state goes first, so that it and the new one never coexist.
    flags_.assign(points.size(), 0);
    jets_ = JetSet{};
    normals_ = Points{};
    points_ = points;
    table_ = std::move(table);
  }

  void release(Keep keep) override {
    table_ = NeighborTable{};
    normals_ = Points{};
    if (keep == Keep::Nothing) {
      jets_ = JetSet{};
      points_ = Points{};
    }
  }

  NoiseSamples jet_noise_samples(const JetParams& params) override {
    return pointjet::jet_noise_samples(points_, table_, params, run_);
  }

  std::size_t select_jet_scales(const JetParams& params, double sigma_n) override {
    table_.jet_wide = pointjet::select_jet_scales(points_, table_, params, sigma_n, run_);
    std::size_t wide = 0;
    for (const float t : table_.jet_wide) wide += t > 0;
    return wide;
  }

  StageReport estimate_jets(const JetParams& params, double sd, double sigma_n) override {
    jets_ = pointjet::estimate_jets(points_, table_, params, sd, sigma_n, run_);
    normals_.clear();
    flags_.assign(jets_.jets.size(), 0);
    for (std::size_t i = 0; i < jets_.jets.size(); ++i)
      if (jets_.jets[i].degenerate) flags_[i] = kFlagDegenerate;
    StageReport r;
    r.degenerate = jets_.degenerate;
    return r;
  }

  StageReport filter_curvature(const FilterParams& params, const PassScales& scales) override {
    require_jets("filter_curvature");
    return to_report(
        pointjet::filter_curvature_in_place(points_, table_, jets_, params, scales, run_));
  }

  StageReport filter_normals(const FilterParams& params, const PassScales& scales,
                             NormalFilter variant) override {
    require_jets("filter_normals");
    Filtered<Points> f =
        pointjet::filter_normals(points_, table_, jets_, params, scales, variant, run_);
    normals_ = std::move(f.value);
    return to_report(f.counts);
  }

  void update_jets() override {
    require_jets("update_jets");
    if (normals_.size() != jets_.jets.size())
      throw InputError("update_jets: filter_normals must run first");
    pointjet::update_jets_in_place(jets_, normals_, run_);
  }

  StageReport filter_points(const FilterParams& params, const PassScales& scales,
                            PointFilter variant) override {
    require_jets("filter_points");
    Filtered<Points> f =
        pointjet::filter_points(points_, table_, jets_, params, scales, variant, run_);
    points_ = std::move(f.value);
    return to_report(f.counts);
  }

  std::vector<std::uint8_t> read_point_flags() override { return flags_; }
  JetSet read_jets() override { return jets_; }
  void visit_jets(const JetVisitor& visit) override { visit(0, jets_.jets); }  // no copy
  Points read_points() override { return points_; }

 private:
  void require_jets(const char* stage) const {
    if (jets_.jets.size() != points_.size() || points_.empty())
      throw InputError(std::string(stage) + ": estimate_jets must run first");
  }
  StageReport to_report(const FilterCounts& c) {
    if (c.flags.size() == flags_.size())
      for (std::size_t i = 0; i < flags_.size(); ++i) flags_[i] |= c.flags[i];
    StageReport r;
    r.underflowed = c.underflowed;
    r.missed_rays = c.missed_rays;
    r.median = c.median;
    return r;
  }

  RunOptions run_;
  Points points_;
  NeighborTable table_;
  JetSet jets_;
  Points normals_;
  std::vector<std::uint8_t> flags_;  // PointFlag bits of the pass
};

}  // namespace

std::unique_ptr<Backend> make_reference_backend(const BackendOptions& options) {
  return std::make_unique<ReferenceBackend>(options);
}

}  // namespace pointjet
