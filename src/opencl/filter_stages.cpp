// Host side of kernels/filters.cl: the curvature, normal and point filters and the jet
// update (docs/method.md §7-§10), each a gather kernel over the neighbour table. The host
// only folds the stages' setups (core/stage_setup.hpp, shared with the reference path)
// into the kernels' float coefficients and keeps the double buffers straight.
#include "opencl/kernel_call.hpp"
#include "opencl/opencl_backend.hpp"

#include "core/method_constants.hpp"
#include "core/stage_setup.hpp"

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace pointjet::detail {
namespace {

// The weight arguments shared by every filter kernel (WEIGHT_ARGS in filters.cl).
struct WeightArgs {
  float spatial_scale = 0;
  int spatial_by_ri = 0;
  float shock_scale = 0;
  int use_quality = 1;
};

WeightArgs weight_args(const WeightSetup& s) {
  WeightArgs w;
  w.spatial_scale = float(s.spatial_coef());
  w.spatial_by_ri = s.profile == Profile::Robust ? 1 : 0;
  w.shock_scale = float(s.shock_coef());
  w.use_quality = s.use_quality ? 1 : 0;
  return w;
}

// A range term's coefficient on raw^2, clamped to float's range (a zero width means
// "infinitely far"); 0 when the term is off.
float range_coef(const RangeSetup& r) { return float(std::min(r.coef(), double(FLT_MAX))); }

KernelCall& add_weights(KernelCall& call, const WeightArgs& w) {
  return call.arg(w.spatial_scale).arg(w.spatial_by_ri).arg(w.shock_scale).arg(w.use_quality);
}

}  // namespace

double OpenCLBackend::median_gamma_difference() {
  // The reference's sample: every stride-th row, all neighbours but the point itself.
  const MedianSampling plan = gamma_difference_sampling(n_, base_k_);
  if (plan.samples() == 0) return 0;
  const std::size_t per_row = plan.per_row, stride = plan.stride, samples = plan.rows;
  DeviceBuffer diffs(device_, "gamma differences");
  diffs.reserve(samples * per_row * sizeof(float));
  KernelHandle k = kernel("filters.cl", "pj_gamma_differences");
  for_rows(
      "curvature",
      [&](int row0, int rows, int table_row0) {
        KernelCall(k, "pj_gamma_differences")
            .arg(table_)
            .arg(base_k_)
            .arg(row0)
            .arg(table_row0)
            .arg(rows)
            .arg(int(stride))
            .arg(normal_[jet_cur_])
            .arg(gamma_[gamma_cur_])
            .arg(diffs)
            .enqueue(device_->queue(), std::size_t(rows));
      },
      0.0, 0.1);
  std::vector<float> d(samples * per_row);
  diffs.read(d.data(), d.size() * sizeof(float));
  auto mid = d.begin() + std::ptrdiff_t(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return double(*mid);
}

StageReport OpenCLBackend::filter_curvature(const FilterParams& params, const PassScales& scales) {
  const char* stage = "curvature";
  require_jets(stage);
  const CurvatureSetup setup = curvature_setup(params, scales, base_k_);
  const WeightArgs w = weight_args(setup.weights);
  const double median = !setup.needs_median            ? -1.0
                        : scales.curvature_median >= 0 ? scales.curvature_median
                                                       : median_gamma_difference();
  const float coef = range_coef(setup.range_for(median));
  const int src = gamma_cur_, dst = 1 - gamma_cur_;
  gamma_[dst].reserve(n_ * sizeof(cl_float8));
  counters_.fill_zero(4 * sizeof(cl_int));
  KernelHandle k = kernel("filters.cl", "pj_filter_curvature");
  for_rows(stage, [&](int row0, int rows, int table_row0) {
    KernelCall call(k, "pj_filter_curvature");
    call.arg(pos_[pos_cur_])
        .arg(table_)
        .arg(base_k_)
        .arg(row0)
        .arg(table_row0)
        .arg(rows)
        .arg(origin_[jet_cur_])
        .arg(normal_[jet_cur_])
        .arg(gamma_[src]);
    add_weights(call, w)
        .arg(coef)
        .arg(gamma_[dst])
        .arg(counters_)
        .arg(flags_)
        .enqueue_lanes(device_->queue(), std::size_t(rows), lanes_, device_->info());
  });
  gamma_cur_ = dst;       // origin and normal are unchanged
  gamma_[src].release();  // stale until read_jets or the next curvature filter needs it
  StageReport r;
  r.underflowed = std::size_t(read_counter(1));
  r.median = median;
  return r;
}

StageReport OpenCLBackend::filter_normals(const FilterParams& params, const PassScales& scales,
                                          NormalFilter variant) {
  const char* stage = "normals";
  require_jets(stage);
  const NormalSetup setup = normal_setup(params, scales, base_k_, variant);
  const WeightArgs w = weight_args(setup.weights);
  const float angle = range_coef(setup.angle), position = range_coef(setup.position);
  const int angle_paper = setup.angle.profile == Profile::Paper ? 1 : 0;
  const int rounds = setup.rounds;
  for (auto& b : filtered_) b.reserve(n_ * sizeof(cl_float4));
  marks_.reserve(n_ * sizeof(cl_int));
  counters_.fill_zero(4 * sizeof(cl_int));
  const double share = 1.0 / double(rounds);

  // Round 1 (§9): predictors from the jets. With the feature-aware rounds it also
  // measures each point's predictor spread (§9), from the same predictors.
  const bool use_active = rounds > 1 && setup.crease_spread > 0;
  double spread_median = -1;
  active_.reserve(n_ * sizeof(cl_int));
  if (use_active) scratch_.reserve(n_ * sizeof(cl_float));
  KernelHandle first = kernel("filters.cl", "pj_normals_from_jets");
  nrm_cur_ = 0;
  for_rows(
      stage,
      [&](int row0, int rows, int table_row0) {
        KernelCall call(first, "pj_normals_from_jets");
        call.arg(pos_[pos_cur_])
            .arg(table_)
            .arg(base_k_)
            .arg(row0)
            .arg(table_row0)
            .arg(rows)
            .arg(origin_[jet_cur_])
            .arg(normal_[jet_cur_])
            .arg(gamma_[gamma_cur_]);
        add_weights(call, w)
            .arg(angle)
            .arg(angle_paper)
            .arg(position)
            .arg(filtered_[0])
            .arg(marks_)
            .arg(use_active ? 1 : 0)
            .arg(use_active ? scratch_ : marks_)  // unwritten without the spread
            .enqueue_lanes(device_->queue(), std::size_t(rows), lanes_, device_->info());
      },
      0.0, share);

  // §9: every point runs base_rounds rounds; the further ones only the points whose
  // predictor spread marks them (as the reference).
  if (use_active) {
    if (scales.spread_median >= 0) {
      spread_median = scales.spread_median;
    } else {
      std::vector<float> values(n_);
      scratch_.read(values.data(), n_ * sizeof(float));
      auto mid = values.begin() + std::ptrdiff_t(n_ / 2);
      std::nth_element(values.begin(), mid, values.end());
      spread_median = double(*mid);
    }
    const float limit = float(setup.crease_spread * spread_median);
    KernelCall(kernel("filters.cl", "pj_spread_active"), "pj_spread_active")
        .arg(int(n_))
        .arg(scratch_)
        .arg(limit)
        .arg(active_)
        .enqueue(device_->queue(), n_);
  }

  // Rounds 2.. (§9): predictors from the previous round's normals. From base_rounds on
  // (§9) only the active points run, as a list: a lane kernel over the rows would compute
  // whole groups of PJ_W points for the few active ones among them. The list is
  // ascending, so each table chunk's points are one range of it.
  KernelHandle later = kernel("filters.cl", "pj_normals_from_normals");
  // §9, curved_further: each point's share of the bent family in the further rounds, set in
  // the first of them.
  const bool choose_family = setup.curved_further && rounds > setup.base_rounds;
  if (choose_family) bent_.reserve(n_ * sizeof(cl_float));
  std::vector<cl_int> listed;
  bool listing = false;
  for (int round = 1; round < rounds; ++round) {
    const int src = nrm_cur_, dst = 1 - nrm_cur_;
    const bool by_list = use_active && round >= setup.base_rounds;
    if (by_list && !listing) {
      std::vector<cl_int> on(n_);
      active_.read(on.data(), n_ * sizeof(cl_int));
      for (std::size_t i = 0; i < n_; ++i)
        if (on[i]) listed.push_back(cl_int(i));
      scratch_.reserve(std::max<std::size_t>(1, listed.size()) * sizeof(cl_int));
      if (!listed.empty()) scratch_.write(listed.data(), listed.size() * sizeof(cl_int));
      // The points off the list keep their normal: make both buffers hold it.
      cl_check(clEnqueueCopyBuffer(device_->queue(), filtered_[src].get(), filtered_[dst].get(), 0,
                                   0, n_ * sizeof(cl_float4), 0, nullptr, nullptr),
               "clEnqueueCopyBuffer", "normals");
      listing = true;
    }
    for_rows(
        stage,
        [&](int row0, int rows, int table_row0) {
          int first = row0, count = rows;
          if (by_list) {
            const auto lo = std::lower_bound(listed.begin(), listed.end(), cl_int(row0));
            const auto hi = std::lower_bound(lo, listed.end(), cl_int(row0 + rows));
            first = int(lo - listed.begin());
            count = int(hi - lo);
          }
          KernelCall call(later, "pj_normals_from_normals");
          call.arg(pos_[pos_cur_])
              .arg(table_)
              .arg(base_k_)
              .arg(first)
              .arg(table_row0)
              .arg(count)
              .arg(origin_[jet_cur_])
              .arg(normal_[jet_cur_])
              .arg(gamma_[gamma_cur_]);
          add_weights(call, w)
              .arg(angle)
              .arg(angle_paper)
              .arg(position)
              .arg(filtered_[src])
              .arg(by_list ? scratch_ : active_)
              .arg(by_list ? 1 : 0)
              .arg(!choose_family || round < setup.base_rounds ? 0
                   : round == setup.base_rounds                ? 1
                                                               : 2)
              .arg(float(kFamilyRamp))
              .arg(choose_family ? bent_ : active_)  // unread with model 0
              .arg(filtered_[dst])
              .arg(marks_)
              .enqueue_lanes(device_->queue(), std::size_t(count), lanes_, device_->info());
        },
        share * round, share);
    nrm_cur_ = dst;
  }
  KernelCall(kernel("filters.cl", "pj_count_marks"), "pj_count_marks")
      .arg(marks_)
      .arg(int(n_))
      .arg(counters_)
      .arg(flags_)
      .enqueue(device_->queue(), n_);
  have_normals_ = true;
  StageReport r;
  r.underflowed = std::size_t(read_counter(1));  // blocking: the queue has drained
  r.median = spread_median;
  marks_.release();  // these only serve this stage
  active_.release();
  bent_.release();
  return r;
}

void OpenCLBackend::update_jets() {
  require_jets("update_jets");
  if (!have_normals_) throw InputError("update_jets: filter_normals must run first");
  // In place: each point reads and writes only its own jet (no second buffer).
  KernelCall(kernel("filters.cl", "pj_update_jets"), "pj_update_jets")
      .arg(int(n_))
      .arg(origin_[jet_cur_])
      .arg(normal_[jet_cur_])
      .arg(gamma_[gamma_cur_])
      .arg(filtered_[nrm_cur_])
      .enqueue_lanes(device_->queue(), n_, lanes_, device_->info());
  cl_check(clFinish(device_->queue()), "clFinish", "update");
  if (progress_ && !progress_("update", 1.0)) throw Cancelled();
}

StageReport OpenCLBackend::filter_points(const FilterParams& params, const PassScales& scales,
                                         PointFilter variant) {
  const char* stage = "points";
  require_jets(stage);
  const PointSetup setup = point_setup(params, scales, base_k_);
  const WeightArgs w = weight_args(setup.weights);
  const float position = range_coef(setup.position), angle = range_coef(setup.angle);
  const bool drifting = variant == PointFilter::Drifting;
  const char* name = drifting ? "pj_points_drifting" : "pj_points_non_drifting";
  KernelHandle k = kernel("filters.cl", name);
  const int src = pos_cur_, dst = 1 - pos_cur_;
  // The output goes into pos_lo_'s storage (the point kernels do not read it, and the
  // moved points have no low part): the stage holds two position arrays, not three.
  pos_[dst].swap_storage(pos_lo_);
  pos_[dst].reserve(n_ * sizeof(cl_float4));
  counters_.fill_zero(4 * sizeof(cl_int));
  for_rows(stage, [&](int row0, int rows, int table_row0) {
    KernelCall call(k, name);
    call.arg(pos_[src])
        .arg(table_)
        .arg(base_k_)
        .arg(row0)
        .arg(table_row0)
        .arg(rows)
        .arg(origin_[jet_cur_])
        .arg(normal_[jet_cur_])
        .arg(gamma_[gamma_cur_]);
    add_weights(call, w)
        .arg(position)
        .arg(angle)
        .arg(pos_[dst])
        .arg(counters_)
        .arg(flags_)
        .enqueue_lanes(device_->queue(), std::size_t(rows), lanes_, device_->info());
  });
  pos_cur_ = dst;
  pos_[src].release();  // the input points: stale now (for_rows drained the queue)
  pos_lo_.reserve(n_ * sizeof(cl_float4));
  pos_lo_.fill_zero(n_ * sizeof(cl_float4));  // the moved points are exactly their floats
  StageReport r;
  r.underflowed = std::size_t(read_counter(1));
  r.missed_rays = std::size_t(read_counter(2));
  return r;
}

}  // namespace pointjet::detail
