// The OpenCL path against the reference on a noisy fandisk sample (skipped when ../shared
// is absent): jets of both profiles and a full robust `denoise`.
#include "opencl_test_support.hpp"

#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

using namespace pointjet;
using namespace pjtest;

TEST(OpenCLFandisk, NoisyFandisk) {
  if (shared_data_dir().empty()) GTEST_SKIP() << "../shared/data is absent";
  const Mesh mesh = read_mesh(shared_data_dir() + "/meshes/fandisk.off");
  const Points pts = make_sampled_case(*make_mesh_surface(mesh), 20000, 0.5, 11).noisy;
  expect_jets_agree("fandisk 0.5 sd", pts);
  expect_denoise_agrees("fandisk 0.5 sd", pts, Profile::Robust);
}
