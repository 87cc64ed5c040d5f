// The OpenCL backend (float, kernels/*.cl): the Backend stages as kernels over the
// neighbour table. The table lives on the device (no host copy once uploaded) unless a
// cloud's table does not fit it: then the host keeps it and streams it in chunks.
#pragma once
#include "opencl/device_buffer.hpp"
#include "opencl/device_context.hpp"

#include <pointjet/backend.hpp>

#include <functional>
#include <memory>
#include <string_view>

namespace pointjet::detail {

class KernelCall;

class OpenCLBackend final : public Backend {
 public:
  explicit OpenCLBackend(const BackendOptions& options);
  ~OpenCLBackend() override;

  std::string name() const override;
  void set_points(const Points& points, const NeighborTable& table) override;
  void set_points(const Points& points, NeighborTable&& table) override;
  void release(Keep keep) override;
  void fix_float_centre(const Vec3& centre) override {
    fixed_center_ = true;
    center_ = centre;
  }
  NoiseSamples jet_noise_samples(const JetParams& params) override;
  std::size_t select_jet_scales(const JetParams& params, double sigma_n) override;
  void release_wide_rows() override;
  StageReport estimate_jets(const JetParams& params, double sd, double sigma_n) override;
  StageReport filter_curvature(const FilterParams& params, const PassScales& scales) override;
  StageReport filter_normals(const FilterParams& params, const PassScales& scales,
                             NormalFilter variant) override;
  void update_jets() override;
  StageReport filter_points(const FilterParams& params, const PassScales& scales,
                            PointFilter variant) override;
  std::vector<std::uint8_t> read_point_flags() override;
  JetSet read_jets() override;
  Points read_points() override;
  void visit_jets(const JetVisitor& visit) override;

  // Beyond the interface, for tests and callers that mix paths:
  // replace the device jets (e.g. by the reference path's jets, to test one stage alone);
  void set_jets(const JetSet& jets);
  // the normals of the last filter_normals (before update_jets), and replacing them;
  Points read_filtered_normals();
  void set_filtered_normals(const Points& normals);
  // cap the table rows held on the device (0 = as many as memory allows): forces the
  // chunked path that clouds larger than device memory take.
  void set_max_table_rows(std::size_t rows) { max_table_rows_override_ = rows; }
  bool table_streamed() const { return !table_resident_; }
  DeviceContext& device() { return *device_; }
  int lanes() const { return lanes_; }

 private:
  // The program of a family for the current k, and one of its kernels.
  KernelHandle kernel(const std::string& family, const char* name);
  // set_points; `owned` is the same table when the caller handed it over.
  void load_points(const Points& points, const NeighborTable& table, NeighborTable* owned);
  // Writes `rows` rows of a host table (k_ entries each) to the device tables from row
  // `first` on: their base_k_ entries to table_, the rest to table_wide_ (while held).
  void upload_rows(const Index* host, std::size_t rows, std::size_t first);
  // The arguments the jets kernels share: points, the rows (base and wider part) of the
  // chunk starting at row0.
  KernelCall& wide_row_args(KernelCall& call, int row0, int rows, int table_row0);
  // Runs launch(row0, rows, table_row0) over all points in chunks; the table rows of each
  // chunk are on the device when it runs. Drains the queue and reports progress (as
  // fraction offset + scale x done) after each chunk; throws Cancelled when told to stop.
  void for_rows(std::string_view stage, const std::function<void(int, int, int)>& launch,
                double offset = 0.0, double scale = 1.0);
  int read_counter(int slot);
  void require_points(const char* stage) const;
  void require_jets(const char* stage) const;
  // The median over sampled rows of ||Gamma_j' - Gamma_i||_F (core/stage_setup.hpp's plan).
  double median_gamma_difference();

  std::shared_ptr<DeviceContext> device_;
  ProgressCallback progress_;
  int lanes_ = 2;  // points per work-item (PJ_W)
  std::size_t n_ = 0;
  int k_ = 0;       // entries per table row
  int base_k_ = 0;  // N_k(i): the first base_k_ entries (the noise samples, the filters)
  int wide_k_ = 0;  // entries per row beyond base_k_ the device holds (table_wide_); 0: none
  Vec3 center_ = Vec3::Zero();  // float coordinates are relative to it
  bool fixed_center_ = false;   // fix_float_centre: not the bounding box centre
  bool have_jets_ = false, have_normals_ = false;
  double sd_ = 0, sigma_n_ = 0;

  // The table: resident when it fits, else a host copy streamed chunk by chunk.
  // Released (release(Keep::Results)): gone until the next set_points.
  bool table_resident_ = true, table_released_ = false;
  std::size_t table_rows_ = 0;  // rows the device buffer holds
  std::size_t max_table_rows_override_ = 0;
  std::vector<Index> table_host_;

  // Double-buffered state: [cur] is the input of the next stage. Only the gather stages
  // need a second buffer, and only while they run: the curvature filter (gamma), the
  // normal rounds (filtered) and the point filter (pos). The jet update works in place
  // (origin_[1] and normal_[1] stay empty) and a stale second buffer is freed after its
  // stage; read_jets computes the principal frames into gamma's free second buffer.
  int pos_cur_ = 0, jet_cur_ = 0, gamma_cur_ = 0, nrm_cur_ = 0;
  // The table on the device: N_k(i) (base_k_ per row) in table_, the rest of each row in
  // table_wide_ (wide_k_ per row), freed once the pass's jets are fitted.
  DeviceBuffer table_, table_wide_, jet_wide_, counters_, flags_, scratch_, marks_, active_, bent_;
  // The part of each position that float dropped (jets read p = pos + pos_lo); zero once
  // a point filter has moved the points on the device.
  DeviceBuffer pos_lo_;
  DeviceBuffer pos_[2], origin_[2], normal_[2], gamma_[2], filtered_[2];
  std::map<std::string, KernelHandle> kernels_;
};

}  // namespace pointjet::detail
