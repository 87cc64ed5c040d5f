// Internal: one pass of §10 over the Backend interface, and the state between passes.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/cloud.hpp>
#include <pointjet/pipeline.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pointjet::detail {

// What one pass does after the jets (§10).
struct PassPlan {
  bool filter = true;       // curvature (if enabled), normals, jet update
  bool move_points = true;  // the point filter
  NormalFilter normals = NormalFilter::LessNoisy;
  PointFilter points = PointFilter::NonDrifting;
  double s0 = 0;  // shock formation control (§11)
  // §10 output jets: after the point filter, fit the jets again on the filtered points
  // (with the pass's scales), so that the normals, curvatures and quality returned
  // describe the points returned.
  bool refit_outputs = false;
  // §12, residual coherence, growth: the output jets' k where it is not the pass's (the k
  // the noise and detail rules chose, for a pass that runs at a grown k); 0: the pass's.
  int output_k = 0;
  // §12, fine detail: this pass, on a raw scan, may start again with a smaller k. Only a
  // raw scan's noise is white, which the rule's noise share assumes: after a filtering
  // pass the residuals are correlated, and 20 smooth passes after denoise drifted 8%.
  bool adapt_to_detail = false;
};

// Holds the working copy of the points in spatial (Hilbert) order, runs passes on the
// backend, and writes the results back in the caller's order. The caller's cloud is only
// touched by finish(), after all work succeeded.
class PassRunner {
 public:
  // `points` is read here only (the caller's memory, not copied beyond the working set).
  PassRunner(const PointsView& points, const PresetParams& params, Backend& backend,
             const RunOptions& run);
  void run(const PassPlan& plan);
  // Writes positions (the filtered ones, or the input's when no pass moved them) and
  // normals, k1, k2, d1, quality into `out`. `out` may be the cloud whose positions the
  // constructor viewed: they are then overwritten in place (or kept, unmoved).
  Report finish(Cloud& out);
  // §12, residual coherence (residual_coherence.hpp) of the passes run so far: the
  // caller's points against the current ones along the jets' normals. Before finish().
  // A non-empty `measured` (by the caller's index) restricts it to the points it flags.
  double residual_coherence(const std::vector<std::uint8_t>& measured = {});
  int k() const { return k_; }
  double noise_ratio() const { return report_.noise_ratio; }  // of the first pass
  int base_rounds() const { return report_.base_rounds; }     // §12, of the first pass
  const std::vector<StageTime>& timings() const { return report_.timings; }

 private:
  void add_time(const char* stage, std::chrono::steady_clock::time_point since);
  void read_flags();
  // The backend's jets in spatial order, each with its rank; InputError when the backend
  // returns them out of order or not all of them.
  void visit_jets_in_order(const std::function<void(std::size_t rank, const Jet&)>& visit);
  void refit_jets(double sd, double sigma_n);
  bool robust_scales() const;
  void load_input();  // work_ = the caller's points in the working frame and spatial order
  // The neighbour table of the current points: sheet-aware in the robust profile (§1),
  // rows of jet_row_size(k) entries with N_k(i) first (§3, "Scale").
  NeighborTable neighbors(int k);
  // The table of the current points with rows of `row` entries (sheet-aware in the robust
  // profile), nothing else set.
  NeighborTable table_of_rows(int row);
  // §3, "Scale": the entries per row when the jets choose their scale per point, else k.
  int jet_row_size(int k) const;

  // A copy: a runner outlives the parameters it was made with (presets.cpp's at_k makes a
  // temporary one per k, and finish() reads them after that is gone).
  const PresetParams params_;
  Backend& backend_;
  RunOptions run_;
  PointsView input_;
  WorkingFrame frame_;
  std::vector<Index> order_;  // order_[r] = caller's index of the point at rank r
  Points work_;
  bool moved_ = false;
  int k_ = 0;                // the passes' neighbourhood size (§12: set by the first pass)
  int row_k_ = 0;            // entries per row of the pass's table (§3, "Scale": more than k_)
  int detail_k_ = 0;         // §12, fine detail: the smaller k the first pass started again with
  double detail_ratio_ = 0;  // §12, fine detail: the first pass's detail_ratio (0: none)
  Report report_;
  // §10 step 7, plain normals where the surface is smooth: the plain output jets' normals
  // and residual energies E (§4), by rank; empty where the output normals are the robust
  // jets' alone.
  std::vector<Eigen::Vector3f> plain_normal_;
  std::vector<float> plain_energy_;
  std::vector<std::uint8_t> flags_;  // PointFlag bits OR-ed over the passes, work_'s order
};

void validate_preset(const PointsView& points, const PresetParams& params);

// §12: the neighbourhood size for a scan whose first pass measured scan_noise_ratio =
// sigma_n / s_d with params.neighbors.k: k x max(1, ratio / 0.65), at most n - 1 points
// (robust profile with params.filters.adaptive; else params.neighbors.k). docs/sweep.md.
int adapt_neighbors_to_noise(const PresetParams& params, double scan_noise_ratio, std::size_t n);

// §12, fine detail: the robust curvature filter's median tensor difference x s_d
// (tensor_spread) over the share that noise alone gives at k and noise_ratio = sigma_n /
// s_d (0.12 noise_ratio (25 / k)^1.75): about 1 on smooth surfaces, more with detail. 0
// where either input is not a positive finite number.
double detail_ratio(double noise_ratio, double tensor_spread, int k);

// §12, fine detail: the neighbourhood size for a scan whose first pass at k measured
// noise_ratio = sigma_n / s_d and tensor_spread = the robust curvature filter's median
// tensor difference x s_d: between round(k / 2) and k, k where the curvature changes no
// faster than noise explains (robust profile with params.filters.adaptive and
// params.neighbors.adapt_to_detail; else k). docs/sweep.md, "Fine detail and the size of k".
int adapt_neighbors_to_detail(const PresetParams& params, double noise_ratio, double tensor_spread,
                              int k);

// §12, fine detail: the base rounds (§9) of a scan whose first pass at k read `ratio`
// (detail_ratio): base less one round per 0.06 above 1.12, at least 2; base itself where k
// grew past the preset's, where the ratio is at most 1.12, or where the rule is off (robust
// profile with params.filters.adaptive and params.neighbors.adapt_to_detail).
int adapt_rounds_to_detail(const PresetParams& params, double ratio, int k, int base);

// §12, residual coherence: the most coherence (residual_coherence.hpp) that counts as
// white for a scan of this sigma_n / s_d: 1 up to 0.5, then 0.1 more per 0.5.
double residual_coherence_limit(double noise_ratio);

// §12, residual coherence: the k of the next run of a preset that ran with k on a scan of
// noise_ratio and whose residuals measured `coherence`: k x 0.8^s with s steps of 0.1
// above the limit, at least round(preset_k / 2) and below k; k itself when the residuals
// are white (coherence at most the limit, or not measured) or k is at that floor.
int shrink_for_residuals(int k, int preset_k, double coherence, double noise_ratio);

// §12, residual coherence, growth: the k a growth trial runs after k (round(1.4 k)).
int grown_k(int k);

// §12, residual coherence, growth: whether a run at k whose residuals read c may try a
// larger k: c below 1 (white) and at least 1 - 5 / k (what white residuals of an average
// over k read; below it the measure reads something else, such as interleaved scans).
bool may_grow(int k, double c);

// §12, residual coherence, growth: whether the residuals of a run at k1 > k0 (coherence
// c1) are still as white as those at k0 (c0) predict. White residuals read 1 - a / k
// (each point's own share of its output falls as 1 / k), so c1 is kept when 1 - c1 is at
// least 0.82 of (1 - c0) k0 / k1. False when may_grow(k0, c0) is false, or c1 is not in (0, 1).
bool keeps_white(int k0, double c0, int k1, double c1);

// §12, residual coherence, growth: the points a growth trial on a large scan runs on,
// patches of the scan at its own density, and which of them are measured (the inner
// half of each patch, away from the cut, where a patch's output is the scan's).
struct GrowthTrialSample {
  Points points;
  std::vector<std::uint8_t> measured;
};
// 8 patches of the 8,000 points nearest to seeds spread through the caller's order, in
// that order (each point once). O(N log N) for the tree; 28 bytes per scan point meanwhile.
GrowthTrialSample growth_trial_sample(const PointsView& points, int threads = 1);

}  // namespace pointjet::detail
