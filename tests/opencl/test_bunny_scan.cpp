// The OpenCL path against the reference on one raw bunny scan (skipped when ../shared is
// absent): jets of both profiles and a full robust `denoise`.
#include "opencl_test_support.hpp"

#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>

using namespace pointjet;
using namespace pjtest;

TEST(OpenCLBunnyScan, BunnyScan) {
  if (shared_data_dir().empty()) GTEST_SKIP() << "../shared/data is absent";
  const Points pts = read_cloud(shared_data_dir() + "/stanford-bunny/scans/bun045.ply").positions;
  report("bun045 points", double(pts.size()));
  expect_jets_agree("bun045", pts);
  expect_denoise_agrees("bun045", pts, Profile::Robust);
}
