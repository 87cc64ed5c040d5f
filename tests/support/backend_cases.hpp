// Running one suite on every backend: the invariant suites are TEST_P over
// {reference, opencl}; an OpenCL case skips, saying why, when the machine has no OpenCL
// platform or device. Also: the jets of a cloud fitted through a Backend, with the
// profile's own scales, as the pipeline measures them.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/errors.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <tuple>

namespace pjtest {

inline const char* backend_name(pointjet::BackendKind kind) {
  return kind == pointjet::BackendKind::OpenCL ? "opencl" : "reference";
}

// The backend of `kind`, or null with the reason when it cannot be made (OpenCL without
// a platform or device).
struct MadeBackend {
  std::unique_ptr<pointjet::Backend> backend;
  std::string why_not;
};
inline MadeBackend try_backend(pointjet::BackendKind kind, int threads = 2) {
  pointjet::BackendOptions o;
  o.kind = kind;
  o.run.threads = threads;
  try {
    return {kind == pointjet::BackendKind::OpenCL ? pointjet::make_opencl_backend(o)
                                                  : pointjet::make_reference_backend(o),
            {}};
  } catch (const pointjet::OpenCLError& e) {
    return {nullptr, e.what()};
  }
}

// Declares `var` (a std::unique_ptr<Backend>) or skips the test when there is none.
#define PJ_BACKEND_OR_SKIP(var, kind)                                                      \
  pjtest::MadeBackend var##_made = pjtest::try_backend(kind);                              \
  if (!var##_made.backend)                                                                 \
    GTEST_SKIP() << "no OpenCL platform or device on this machine (" << var##_made.why_not \
                 << "): the OpenCL case cannot run";                                       \
  std::unique_ptr<pointjet::Backend> var = std::move(var##_made.backend)

// Every suite's parameter list and test-name suffix.
inline auto every_backend() {
  return ::testing::Values(pointjet::BackendKind::Reference, pointjet::BackendKind::OpenCL);
}
struct BackendParamName {
  template <class Info>
  std::string operator()(const Info& info) const {
    return backend_name(info.param);
  }
};

// The suites that run on every backend under both profiles: parameters and names
// ("reference_paper", ...).
inline auto every_backend_and_profile() {
  return ::testing::Combine(every_backend(),
                            ::testing::Values(pointjet::Profile::Paper, pointjet::Profile::Robust));
}
struct BackendProfileParamName {
  template <class Info>
  std::string operator()(const Info& info) const {
    return std::string(backend_name(std::get<0>(info.param))) + "_" +
           pointjet::to_string(std::get<1>(info.param));
  }
};

// Jets of `pts` on `backend` with the profile's scales: s_d (§1) for paper; tangent s_d
// (§2) and the backend's own sigma_n (§2), floored at 1e-2 s_d as the pipeline floors
// it, for robust.
struct BackendFit {
  pointjet::JetSet jets;
  double sd = 0, sigma_n = 0;
};
inline BackendFit fit_on(pointjet::Backend& backend, const pointjet::Points& pts,
                         pointjet::Profile profile, int k = 25) {
  using namespace pointjet;
  BackendFit f;
  const NeighborTable table = build_neighbors(pts, k, 2);
  JetParams params;
  params.profile = profile;
  f.sd = profile == Profile::Paper ? sampling_distance(table)
                                   : tangent_sampling_distance(pts, table, 2);
  backend.set_points(pts, table);
  if (profile == Profile::Robust)
    f.sigma_n = std::max(noise_level(backend.jet_noise_samples(params)), 1e-2 * f.sd);
  backend.estimate_jets(params, f.sd, f.sigma_n);
  f.jets = backend.read_jets();
  return f;
}

}  // namespace pjtest
