// Whole presets on both paths: the OpenCL backend against the reference backend through
// the same pipeline, on a generated noisy torus (no data files needed).
#include "opencl_test_support.hpp"

using namespace pointjet;
using namespace pjtest;

namespace {

Points noisy_torus() {
  Points pts = make_torus(1.0, 0.35)->sample(20000, 5).points;
  add_gaussian_noise(pts, 0.5 * sampling_distance(build_neighbors(pts, 25)), 6);
  return pts;
}

}  // namespace

TEST(OpenCLPresets, DenoisePaperAgreesOnNoisyTorus) {
  expect_denoise_agrees("torus 0.5 sd", noisy_torus(), Profile::Paper);
}

TEST(OpenCLPresets, DenoiseRobustAgreesOnNoisyTorus) {
  expect_denoise_agrees("torus 0.5 sd", noisy_torus(), Profile::Robust);
}

TEST(OpenCLPresets, JetsPresetAgreesAndReportsTheBackend) {
  Cloud ref, got;
  ref.positions = got.positions = noisy_torus();
  const Report rr = compute_jets(ref, {}, backend_of(BackendKind::Reference));
  const Report rg = compute_jets(got, {}, backend_of(BackendKind::OpenCL));
  EXPECT_NE(rg.backend.find("opencl"), std::string::npos) << rg.backend;
  EXPECT_NE(rr.backend.find("reference"), std::string::npos) << rr.backend;
  std::size_t close = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
    close += angle_deg(ref.normals[i], got.normals[i]) <= 0.01;
  report("jets preset: normals within 0.01 deg (fraction)", double(close) / ref.size());
  EXPECT_GE(double(close) / ref.size(), 0.999);
}

TEST(OpenCLPresets, EveryLaneCountGivesTheSameDenoise) {
  // The lane count only changes how many points a work-item carries (a GPU gets 2): each
  // lane does the same float operations, so a robust denoise agrees to float rounding.
  const Points input = noisy_torus();
  // At the preset's k: the lanes are the subject, and the growth of k (§12) runs the same
  // kernels again at a larger k (DenoiseRobustAgreesOnNoisyTorus covers it).
  PresetParams params = preset_params(Profile::Robust);
  params.neighbors.adapt_to_residuals = false;
  auto run = [&](int lanes) {
    BackendOptions o = backend_of(BackendKind::OpenCL);
    o.opencl.lanes = lanes;
    Cloud c;
    c.positions = input;
    const Report r = denoise(c, params, o);
    return std::make_pair(c, r);
  };
  const auto [wide, rw] = run(16);
  for (int lanes : {2, 8}) {
    const auto [narrow, rn] = run(lanes);
    const CloudAgreement a = compare_clouds(wide, narrow, rw.sd);
    report("lanes " + std::to_string(lanes) + " vs 16: positions within 1e-3 s_d (fraction)",
           a.positions_ok);
    EXPECT_GE(a.positions_ok, 0.999) << lanes;
    EXPECT_EQ(rn.degenerate, rw.degenerate) << lanes;
    EXPECT_NEAR(rn.sigma_n / rw.sigma_n, 1.0, 1e-5) << lanes;
  }
}
