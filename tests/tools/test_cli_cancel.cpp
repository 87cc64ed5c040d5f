// Ctrl-C: the CLI stops the library through its progress callback, exits with 130,
// says so, and leaves no output and no temporary file behind.
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>

namespace {

using pjtest::CliProcess;
using pjtest::run_cli;
using pjtest::TempDir;

TEST(CliCancel, CtrlCStopsAndWritesNothing) {
  TempDir dir;
  const std::string in = dir / "big.ply";
  ASSERT_EQ(
      run_cli({"sample", "sphere", "-n", "200000", "--noise", "0.5", "-o", in, "-q"}, dir).code, 0);
  const std::string out = dir / "denoised.ply";
  { std::ofstream(out) << "an older result"; }  // must survive the cancelled run

  CliProcess p({"denoise", in, "-o", out, "--backend", "cpu"}, dir.path());
  // Wait until the filter is at work (its progress line shows the jets stage), then Ctrl-C.
  ASSERT_TRUE(p.wait_for_stderr("jets", 60)) << p.stderr_so_far();
  ::kill(p.pid(), SIGINT);
  const auto r = p.wait_for(30);
  EXPECT_EQ(r.code, 130) << r.err;
  EXPECT_NE(r.err.find("cancelled"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "no summary for a cancelled run: " << r.out;
  EXPECT_EQ(pjtest::read_text(out), "an older result");
  auto files = dir.files();
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"big.ply", "denoised.ply"}));
}

}  // namespace
