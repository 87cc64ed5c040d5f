// Host side of kernels/jets.cl: jet estimation (SPEC 1, R3-R4) and the noise samples (R2).
#include "opencl/kernel_call.hpp"
#include "opencl/opencl_backend.hpp"

#include <pointjet/errors.hpp>

#include <algorithm>
#include <cmath>

namespace pointjet::detail {
namespace {

// As the reference path (src/reference/jets.cpp): sigma_n below this fraction of s_d is
// rounding error, not noise; the robust scales use this floor instead.
constexpr double kSigmaFloor = 1e-3;

void check_jet_params(const JetParams& params, double sd, double sigma_n) {
  if (params.frame_iterations < 0)
    throw InputError("frame_iterations = " + std::to_string(params.frame_iterations) +
                     " must be >= 0");
  if (!(params.robust_c > 0)) throw InputError("robust_c must be > 0");
  if (!(sd >= 0) || !std::isfinite(sd))
    throw InputError("the sampling distance must be finite and >= 0");
  if (!(sigma_n >= 0) || !std::isfinite(sigma_n))
    throw InputError("sigma_n must be finite and >= 0");
}

}  // namespace

StageReport OpenCLBackend::estimate_jets(const JetParams& params, double sd, double sigma_n) {
  require_points("estimate_jets");
  check_jet_params(params, sd, sigma_n);
  // R3 / R4 scales (world units), exactly as the reference derives them.
  double robust_scale = 0, noise_sigma = 0;
  const bool robust = params.profile == Profile::Robust;
  if (robust) {
    noise_sigma = std::max(sigma_n, kSigmaFloor * sd);
    robust_scale = sigma_n > 0 ? params.robust_c * noise_sigma : 0.0;
  }
  for (auto* b : {&origin_[0], &normal_[0]}) b->reserve(n_ * sizeof(cl_float4));
  gamma_[0].reserve(n_ * sizeof(cl_float8));
  jet_cur_ = gamma_cur_ = 0;
  counters_.fill_zero(4 * sizeof(cl_int));
  KernelHandle k = kernel("jets.cl", "pj_estimate_jets");
  for_rows("jets", [&](int row0, int rows, int table_row0) {
    KernelCall(k, "pj_estimate_jets")
        .arg(pos_[pos_cur_])
        .arg(pos_lo_)
        .arg(table_)
        .arg(row0)
        .arg(table_row0)
        .arg(rows)
        .arg(float(sd))
        .arg(float(robust_scale))
        .arg(robust ? 1 : 0)
        .arg(float(noise_sigma))
        .arg(params.frame_iterations)
        .arg(origin_[0])
        .arg(normal_[0])
        .arg(gamma_[0])
        .arg(flags_)
        .arg(counters_)
        .enqueue_lanes(device_->queue(), std::size_t(rows), device_->info());
  });
  sd_ = sd;
  sigma_n_ = robust_scale > 0 ? noise_sigma : 0.0;
  have_jets_ = true;
  have_normals_ = false;
  StageReport report;
  report.degenerate = std::size_t(read_counter(0));
  return report;
}

NoiseSamples OpenCLBackend::jet_noise_samples(const JetParams& params) {
  require_points("jet_noise_samples");
  check_jet_params(params, 0.0, 0.0);
  scratch_.reserve(2 * n_ * sizeof(cl_float));  // (residual, offset) per point
  KernelHandle k = kernel("jets.cl", "pj_noise_samples");
  for_rows("noise", [&](int row0, int rows, int table_row0) {
    KernelCall(k, "pj_noise_samples")
        .arg(pos_[pos_cur_])
        .arg(pos_lo_)
        .arg(table_)
        .arg(row0)
        .arg(table_row0)
        .arg(rows)
        .arg(params.frame_iterations)
        .arg(scratch_)
        .enqueue_lanes(device_->queue(), std::size_t(rows), device_->info());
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
