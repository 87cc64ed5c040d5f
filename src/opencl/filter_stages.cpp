// Host side of kernels/filters.cl: the curvature, normal and point filters and the jet
// update (SPEC 3-6, R5-R7), each a gather kernel over the neighbour table. The host only
// turns FilterParams / PassScales into the kernels' coefficients (as the reference's
// WeightModel and RangeKernel do) and keeps the double buffers straight.
#include "opencl/kernel_call.hpp"
#include "opencl/opencl_backend.hpp"

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

namespace pointjet::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require_positive(double v, const char* what, const char* stage) {
  if (!(v > 0) || !std::isfinite(v))
    throw InputError(std::string(stage) + ": " + what + " must be positive and finite (got " +
                     std::to_string(v) + ")");
}

// The weight arguments shared by every filter kernel (WEIGHT_ARGS in filters.cl).
struct WeightArgs {
  float spatial_scale = 0;
  int spatial_by_ri = 0;
  float shock_scale = 0;
  int use_quality = 1;
};

WeightArgs weight_args(int k, const FilterParams& params, const PassScales& scales,
                       const char* stage) {
  require_positive(scales.sd, "the sampling distance s_d", stage);
  require_positive(params.sigma_f, "sigma_f", stage);
  if (scales.s0 < 0) throw InputError(std::string(stage) + ": s0 must not be negative");
  WeightArgs w;
  if (params.profile == Profile::Paper) {
    w.spatial_scale = float(1.0 / (double(k) * params.sigma_f * scales.sd * scales.sd));  // eq. 5
  } else {
    w.spatial_scale = float(1.0 / (2.0 * params.sigma_f * params.sigma_f));  // R6, over r_i^2
    w.spatial_by_ri = 1;
  }
  w.shock_scale = float(scales.s0 * scales.sd * scales.sd);
  w.use_quality = params.use_quality ? 1 : 0;
  return w;
}

// A range term's coefficient on raw^2: paper (raw scale)^2 / sigma_g, robust
// (raw / width)^2 / 2. Clamped to float's range (a zero width means "infinitely far").
float range_coef(Profile profile, double scale, double width) {
  const double c = profile == Profile::Paper ? scale * scale / width : 0.5 / (width * width);
  return float(std::min(c, double(FLT_MAX)));
}

// Both point filters' and the less-noisy normal filter's position range.
float position_coef(const FilterParams& params, const PassScales& scales, double sigma_g,
                    double robust_width, const char* stage) {
  if (params.profile == Profile::Paper) {
    require_positive(sigma_g, "sigma_g", stage);
    return range_coef(Profile::Paper, 1.0 / scales.sd, sigma_g);
  }
  require_positive(scales.sigma_n, "the noise level sigma_n", stage);
  require_positive(robust_width, "sigma_position", stage);
  return range_coef(Profile::Robust, 1.0, robust_width * scales.sigma_n);
}

KernelCall& add_weights(KernelCall& call, const WeightArgs& w) {
  return call.arg(w.spatial_scale).arg(w.spatial_by_ri).arg(w.shock_scale).arg(w.use_quality);
}

}  // namespace

double OpenCLBackend::median_gamma_difference() {
  // The reference's sample: every stride-th row, all neighbours but the point itself.
  const std::size_t per_row = std::size_t(std::max(0, k_ - 1));
  if (per_row == 0 || n_ == 0) return 0;
  const std::size_t stride = std::max<std::size_t>(1, n_ * per_row / 1000000);
  const std::size_t samples = (n_ + stride - 1) / stride;
  DeviceBuffer diffs(device_, "gamma differences");
  diffs.reserve(samples * per_row * sizeof(float));
  KernelHandle k = kernel("filters.cl", "pj_gamma_differences");
  for_rows(
      "curvature",
      [&](int row0, int rows, int table_row0) {
        KernelCall(k, "pj_gamma_differences")
            .arg(table_)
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
  const WeightArgs w = weight_args(k_, params, scales, stage);
  float coef = 0;
  if (params.profile == Profile::Paper) {
    require_positive(params.sigma_g_curvature, "sigma_g_curvature", stage);
    coef = range_coef(Profile::Paper, scales.sd, params.sigma_g_curvature);
  } else {
    require_positive(params.sigma_curvature, "sigma_curvature", stage);
    const double median = median_gamma_difference();
    // A cloud of identical tensors (a plane): any difference is infinitely far.
    coef = median > 0 ? range_coef(Profile::Robust, 1.0, params.sigma_curvature * median) : FLT_MAX;
  }
  const int src = gamma_cur_, dst = 1 - gamma_cur_;
  gamma_[dst].reserve(n_ * sizeof(cl_float8));
  counters_.fill_zero(4 * sizeof(cl_int));
  KernelHandle k = kernel("filters.cl", "pj_filter_curvature");
  for_rows(stage, [&](int row0, int rows, int table_row0) {
    KernelCall call(k, "pj_filter_curvature");
    call.arg(pos_[pos_cur_])
        .arg(table_)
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
        .enqueue_lanes(device_->queue(), std::size_t(rows), device_->info());
  });
  gamma_cur_ = dst;       // origin and normal are unchanged
  gamma_[src].release();  // stale until read_jets or the next curvature filter needs it
  StageReport r;
  r.underflowed = std::size_t(read_counter(1));
  return r;
}

StageReport OpenCLBackend::filter_normals(const FilterParams& params, const PassScales& scales,
                                          NormalFilter variant) {
  const char* stage = "normals";
  require_jets(stage);
  const WeightArgs w = weight_args(k_, params, scales, stage);
  // The range terms, as the reference's NormalRange: paper noisy = 1 - |n.m| alone, paper
  // less noisy = the distance alone; robust = the angle, plus a distance when its width > 0.
  float angle = 0, position = 0;
  const int angle_paper = params.profile == Profile::Paper ? 1 : 0;
  if (params.profile == Profile::Paper) {
    require_positive(params.sigma_g_normal, "sigma_g_normal", stage);
    if (variant == NormalFilter::Noisy)
      angle = range_coef(Profile::Paper, 1.0, params.sigma_g_normal);
    else
      position = position_coef(params, scales, params.sigma_g_normal, 0, stage);
  } else {
    require_positive(params.sigma_theta_deg, "sigma_theta_deg", stage);
    angle = range_coef(Profile::Robust, 1.0, params.sigma_theta_deg * kPi / 180.0);
    const double width =
        variant == NormalFilter::Noisy ? params.sigma_position_normal : params.sigma_position;
    if (width > 0) position = position_coef(params, scales, 0, width, stage);
  }
  // Robust: the first round's range is anchored at each point's robust anchor normal.
  float anchor = 0;
  if (params.profile == Profile::Robust && params.anchor_width > 0) {
    require_positive(scales.sigma_n, "the noise level sigma_n", stage);
    anchor = range_coef(Profile::Robust, 1.0, params.anchor_width * scales.sigma_n);
  }
  const int rounds = params.profile == Profile::Paper ? 1 : std::max(1, params.normal_iterations);
  for (auto& b : filtered_) b.reserve(n_ * sizeof(cl_float4));
  marks_.reserve(n_ * sizeof(cl_int));
  counters_.fill_zero(4 * sizeof(cl_int));
  const double share = 1.0 / double(rounds);

  // Round 1 (R7): predictors from the jets.
  KernelHandle first = kernel("filters.cl", "pj_normals_from_jets");
  nrm_cur_ = 0;
  for_rows(
      stage,
      [&](int row0, int rows, int table_row0) {
        KernelCall call(first, "pj_normals_from_jets");
        call.arg(pos_[pos_cur_])
            .arg(table_)
            .arg(row0)
            .arg(table_row0)
            .arg(rows)
            .arg(origin_[jet_cur_])
            .arg(normal_[jet_cur_])
            .arg(gamma_[gamma_cur_])
            .arg(flags_);
        add_weights(call, w)
            .arg(angle)
            .arg(angle_paper)
            .arg(position)
            .arg(anchor)
            .arg(filtered_[0])
            .arg(marks_)
            .enqueue_lanes(device_->queue(), std::size_t(rows), device_->info());
      },
      0.0, share);

  // R9: every point runs base_rounds rounds; the further ones only the points that each
  // enabled crease rule marks (by spread, then by angle / quality), as the reference.
  const bool by_spread = rounds > 1 && params.crease_spread > 0;
  const bool by_crease = rounds > 1 && (params.crease_angle_deg > 0 || params.crease_quality > 0);
  const bool use_active = by_spread || by_crease;
  active_.reserve(n_ * sizeof(cl_int));
  if (use_active) {
    const cl_int one = 1;
    cl_check(clEnqueueFillBuffer(device_->queue(), active_.get(), &one, sizeof(one), 0,
                                 n_ * sizeof(cl_int), 0, nullptr, nullptr),
             "clEnqueueFillBuffer", "active");
  }
  if (by_spread) {
    KernelHandle spread = kernel("filters.cl", "pj_predictor_spread");
    for_rows(
        stage,
        [&](int row0, int rows, int table_row0) {
          KernelCall(spread, "pj_predictor_spread")
              .arg(pos_[pos_cur_])
              .arg(table_)
              .arg(row0)
              .arg(table_row0)
              .arg(rows)
              .arg(origin_[jet_cur_])
              .arg(normal_[jet_cur_])
              .arg(gamma_[gamma_cur_])
              .arg(w.spatial_scale)
              .arg(w.spatial_by_ri)
              .arg(filtered_[0])
              .arg(scratch_)
              .enqueue_lanes(device_->queue(), std::size_t(rows), device_->info());
        },
        share, 0.0);
    std::vector<float> values(n_);
    scratch_.read(values.data(), n_ * sizeof(float));
    auto mid = values.begin() + std::ptrdiff_t(n_ / 2);
    std::nth_element(values.begin(), mid, values.end());
    const float limit = float(params.crease_spread * double(*mid));
    const float flat = float(params.flat_turn_deg * kPi / 180.0);
    KernelCall(kernel("filters.cl", "pj_spread_active"), "pj_spread_active")
        .arg(int(n_))
        .arg(scratch_)
        .arg(limit)
        .arg(flat)
        .arg(pos_[pos_cur_])
        .arg(normal_[jet_cur_])
        .arg(gamma_[gamma_cur_])
        .arg(active_)
        .enqueue_lanes(device_->queue(), n_, device_->info());
  }
  if (by_crease) {
    KernelHandle mask = kernel("filters.cl", "pj_crease_mask");
    const float limit =
        params.crease_angle_deg > 0 ? float(params.crease_angle_deg * kPi / 180.0) : FLT_MAX;
    const float log_q = params.crease_quality > 0 ? float(std::log(params.crease_quality))
                                                  : -std::numeric_limits<float>::infinity();
    for_rows(
        stage,
        [&](int row0, int rows, int table_row0) {
          KernelCall(mask, "pj_crease_mask")
              .arg(table_)
              .arg(row0)
              .arg(table_row0)
              .arg(rows)
              .arg(filtered_[0])
              .arg(normal_[jet_cur_])
              .arg(limit)
              .arg(log_q)
              .arg(active_)
              .enqueue(device_->queue(), std::size_t(rows));
        },
        share, 0.0);
  }

  // Rounds 2.. (R7): predictors from the previous round's normals. From base_rounds on
  // (R9) only the active points run, as a list: a lane kernel over the rows would compute
  // whole groups of PJ_W points for the few active ones among them. The list is
  // ascending, so each table chunk's points are one range of it.
  KernelHandle later = kernel("filters.cl", "pj_normals_from_normals");
  std::vector<cl_int> listed;
  bool listing = false;
  for (int round = 1; round < rounds; ++round) {
    const int src = nrm_cur_, dst = 1 - nrm_cur_;
    const bool by_list = use_active && round >= params.base_rounds;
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
              .arg(filtered_[dst])
              .arg(marks_)
              .enqueue_lanes(device_->queue(), std::size_t(count), device_->info());
        },
        share * round, share);
    nrm_cur_ = dst;
  }
  KernelCall(kernel("filters.cl", "pj_count_marks"), "pj_count_marks")
      .arg(marks_)
      .arg(int(n_))
      .arg(counters_)
      .enqueue(device_->queue(), n_);
  have_normals_ = true;
  StageReport r;
  r.underflowed = std::size_t(read_counter(1));  // blocking: the queue has drained
  marks_.release();                              // both only serve this stage
  active_.release();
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
      .enqueue_lanes(device_->queue(), n_, device_->info());
  cl_check(clFinish(device_->queue()), "clFinish", "update");
  if (progress_ && !progress_("update", 1.0)) throw Cancelled();
}

StageReport OpenCLBackend::filter_points(const FilterParams& params, const PassScales& scales,
                                         PointFilter variant) {
  const char* stage = "points";
  require_jets(stage);
  WeightArgs w = weight_args(k_, params, scales, stage);
  // Robust: q_j stays out of the point filters unless asked for (as the reference).
  if (params.profile == Profile::Robust && !params.quality_in_point_filters) w.use_quality = 0;
  const float position =
      position_coef(params, scales, params.sigma_g_point, params.sigma_position, stage);
  // Robust: the angle to jet j's normal too, so that the other side of a crease does not pull.
  const float angle =
      params.profile == Profile::Robust && params.sigma_theta_point_deg > 0
          ? range_coef(Profile::Robust, 1.0, params.sigma_theta_point_deg * kPi / 180.0)
          : 0.0f;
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
        .arg(row0)
        .arg(table_row0)
        .arg(rows)
        .arg(origin_[jet_cur_])
        .arg(normal_[jet_cur_])
        .arg(gamma_[gamma_cur_]);
    add_weights(call, w).arg(position).arg(angle).arg(pos_[dst]).arg(counters_).enqueue_lanes(
        device_->queue(), std::size_t(rows), device_->info());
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
