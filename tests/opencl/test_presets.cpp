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
  for (std::size_t i = 0; i < ref.size(); ++i) close += angle_deg(ref.normals[i], got.normals[i]) <= 0.01;
  report("jets preset: normals within 0.01 deg (fraction)", double(close) / ref.size());
  EXPECT_GE(double(close) / ref.size(), 0.999);
}
