// Host side of kernels/jets.cl: jet estimation (docs/method.md §3-§5) and the noise
// samples (§2).
#include "opencl/kernel_call.hpp"
#include "opencl/opencl_backend.hpp"

#include "core/method_constants.hpp"
#include "core/stage_setup.hpp"

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cmath>

namespace pointjet::detail {

KernelCall& OpenCLBackend::wide_row_args(KernelCall& call, int row0, int rows, int table_row0) {
  // Rows of base_k_ entries in table_ and wide_k_ more in table_wide_ (table_ again, never
  // read, when there are none).
  return call.arg(pos_[pos_cur_])
      .arg(pos_lo_)
      .arg(table_)
      .arg(base_k_ + wide_k_)
      .arg(base_k_)
      .arg(row0)
      .arg(table_row0)
      .arg(rows)
      .arg(wide_k_ > 0 ? table_wide_ : table_)
      .arg(wide_k_);
}

StageReport OpenCLBackend::estimate_jets(const JetParams& params, double sd, double sigma_n) {
  require_points("estimate_jets");
  // The robust weights' and the quality's scales (world units), as the reference's.
  const JetSetup setup = jet_setup(params, sd, sigma_n);
  const double robust_scale = setup.robust_scale, noise_sigma = setup.noise_sigma;
  const bool robust = setup.robust;
  // The jets go into the current buffers (they read only the points and the table): the
  // stale second buffers and the filtered normals go first, so that the output jets of a
  // pass (§10 step 7) need no memory beside the jets they replace.
  cl_check(clFinish(device_->queue()), "clFinish", "jets");
  for (DeviceBuffer* b : {&origin_[1 - jet_cur_], &normal_[1 - jet_cur_], &gamma_[1 - gamma_cur_],
                          &filtered_[0], &filtered_[1]})
    b->release();
  for (auto* b : {&origin_[jet_cur_], &normal_[jet_cur_]}) b->reserve(n_ * sizeof(cl_float4));
  gamma_[gamma_cur_].reserve(n_ * sizeof(cl_float8));
  counters_.fill_zero(4 * sizeof(cl_int));
  KernelHandle k = kernel("jets.cl", "pj_estimate_jets");
  for_rows("jets", [&](int row0, int rows, int table_row0) {
    KernelCall call(k, "pj_estimate_jets");
    wide_row_args(call, row0, rows, table_row0)
        .arg(wide_k_ > 0 ? jet_wide_ : table_)
        .arg(wide_k_ > 0 ? 1 : 0)
        .arg(float(sd))
        .arg(float(robust_scale))
        .arg(robust ? 1 : 0)
        .arg(float(noise_sigma))
        .arg(params.frame_iterations)
        .arg(origin_[jet_cur_])
        .arg(normal_[jet_cur_])
        .arg(gamma_[gamma_cur_])
        .arg(flags_)
        .arg(counters_)
        .enqueue_lanes(device_->queue(), std::size_t(rows), lanes_, device_->info());
  });
  sd_ = sd;
  sigma_n_ = setup.reported_sigma();
  have_jets_ = true;
  have_normals_ = false;
  StageReport report;
  report.degenerate = std::size_t(read_counter(0));
  return report;
}

std::size_t OpenCLBackend::select_jet_scales(const JetParams& params, double sigma_n) {
  require_points("select_jet_scales");
  jet_setup(params, 0.0, 0.0);  // the same checks as the reference
  if (wide_k_ == 0) return 0;
  if (!(sigma_n > 0) || !std::isfinite(sigma_n))
    throw InputError("select_jet_scales: sigma_n must be a finite number > 0");
  counters_.fill_zero(4 * sizeof(cl_int));
  const float variance = float(sigma_n * sigma_n);
  KernelHandle k = kernel("jets.cl", "pj_select_scales");
  for_rows("scales", [&](int row0, int rows, int table_row0) {
    KernelCall call(k, "pj_select_scales");
    wide_row_args(call, row0, rows, table_row0)
        .arg(params.frame_iterations)
        .arg(variance)
        .arg(jet_wide_)
        .arg(counters_)
        .enqueue_lanes(device_->queue(), std::size_t(rows), lanes_, device_->info());
  });
  return std::size_t(read_counter(0));
}

NoiseSamples OpenCLBackend::jet_noise_samples(const JetParams& params) {
  require_points("jet_noise_samples");
  jet_setup(params, 0.0, 0.0);                  // the same checks as the reference
  scratch_.reserve(2 * n_ * sizeof(cl_float));  // (residual, offset) per point
  KernelHandle k = kernel("jets.cl", "pj_noise_samples");
  for_rows("noise", [&](int row0, int rows, int table_row0) {
    KernelCall(k, "pj_noise_samples")
        .arg(pos_[pos_cur_])
        .arg(pos_lo_)
        .arg(table_)
        .arg(base_k_)
        .arg(row0)
        .arg(table_row0)
        .arg(rows)
        .arg(params.frame_iterations)
        .arg(scratch_)
        .enqueue_lanes(device_->queue(), std::size_t(rows), lanes_, device_->info());
  });
  std::vector<float> host(2 * n_);
  scratch_.read(host.data(), 2 * n_ * sizeof(float));
  NoiseSamples out;
  out.residual.resize(n_);
  out.offset.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    out.residual[i] = host[2 * i];
    out.offset[i] = host[2 * i + 1];
  }
  return out;
}

}  // namespace pointjet::detail
