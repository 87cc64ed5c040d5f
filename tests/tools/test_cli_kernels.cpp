// `pointjet kernels --build` writes the program binaries a later run loads (-v says so),
// and a folder it cannot write is an error that names it, after which runs still work.
#include "cli_runner.hpp"

#include <pointjet/io.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

using pjtest::run_cli;
using pjtest::TempDir;

std::size_t binaries_in(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    n += e.path().extension() == ".pjbin";
  return n;
}

TEST(CliKernels, BuildWritesTheBinariesARunLoads) {
  TempDir dir;
  // --build needs an OpenCL device: skip without one.
  const std::string bin = dir / "bin";
  const auto built = run_cli({"kernels", "--build", "-q", "-k", "25", "--dir", bin}, dir);
  if (built.code != 0 && built.err.find("OpenCL") != std::string::npos)
    GTEST_SKIP() << "no OpenCL device: " << built.err;
  ASSERT_EQ(built.code, 0) << built.err;
  EXPECT_EQ(binaries_in(bin), 2u) << built.out;  // jets.cl and filters.cl of one bucket

  pointjet::Cloud c;
  c.positions = pointjet::make_sphere()->sample(2000, 3).points;
  pointjet::add_gaussian_noise(c.positions, 0.01, 4);
  pointjet::write_cloud(c, dir / "in.ply");
  const auto run = run_cli({"denoise", dir / "in.ply", "-o", dir / "out.ply", "-q", "-v"}, dir,
                           {"POINTJET_KERNEL_CACHE=" + bin});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("jets.cl loaded from " + bin), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("filters.cl loaded from " + bin), std::string::npos) << run.err;
  // Without -v the cache says nothing.
  const auto quiet = run_cli({"denoise", dir / "in.ply", "-o", dir / "out2.ply", "-q"}, dir,
                             {"POINTJET_KERNEL_CACHE=" + bin});
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("kernel cache"), std::string::npos) << quiet.err;

  // The listing names the folder and its two programs.
  const auto list = run_cli({"kernels"}, dir, {"POINTJET_KERNEL_CACHE=" + bin});
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_NE(list.out.find(bin + ": 2 program(s)"), std::string::npos) << list.out;

  // A folder that cannot be written (below a file: root could write a read-only one):
  // exit 1 naming it.
  { std::ofstream(dir / "file") << "x"; }
  const std::string blocked = dir / "file/kernels";
  const auto refused = run_cli({"kernels", "--build", "-q", "-k", "25", "--dir", blocked}, dir);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("error: cannot write the kernel cache in " + blocked),
            std::string::npos)
      << refused.err;
  const auto cleared = run_cli({"kernels", "--clear", "--dir", bin}, dir);
  ASSERT_EQ(cleared.code, 0) << cleared.err;
  EXPECT_EQ(binaries_in(bin), 0u);
}

}  // namespace
