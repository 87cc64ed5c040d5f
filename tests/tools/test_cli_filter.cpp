// The filter commands end to end: sample -> denoise/jets/smooth/enhance -> eval, checked
// against the exact surface; the summary reports the true scales; threads do not change
// the output; the progress line obeys --quiet; the backend choice is reported.
#include "cli_runner.hpp"
#include "support/test_support.hpp"

#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

using pjtest::number_after;
using pjtest::read_text;
using pjtest::run_cli;
using pjtest::TempDir;

double json_number(const std::string& json, const std::string& key) {
  return number_after(json, "\"" + key + "\":");
}

// Samples `shape` into dir/name and returns the sample's summary.
std::string sample(const TempDir& dir, const std::string& shape, const std::string& name,
                   const std::string& points, const std::string& noise) {
  const auto r =
      run_cli({"sample", shape, "-n", points, "--noise", noise, "-o", dir / name, "-q"}, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  return r.out;
}

std::string eval_json(const TempDir& dir, const std::string& cloud, const std::string& shape) {
  const auto r = run_cli({"eval", dir / cloud, shape, "--json", "-q"}, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  return r.out;
}

TEST(CliFilter, DenoiseReducesTheErrorAndReportsTheTrueScales) {
  TempDir dir;
  const std::string s = sample(dir, "sphere", "noisy.ply", "20000", "0.5");
  const double sd = number_after(s, "s_d =");
  const auto r = run_cli(
      {"denoise", dir / "noisy.ply", "-o", dir / "denoised.ply", "--backend", "cpu", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet must silence the progress line: " << r.err;
  // The summary: points, backend, s_d (§2, within a few % of the clean one), sigma_n / s_d
  // (§2, the noise that was added), counts and the time per stage.
  EXPECT_EQ(number_after(r.out, "denoise:"), 20000) << r.out;
  EXPECT_NE(r.out.find("backend        cpu"), std::string::npos) << r.out;
  EXPECT_NEAR(number_after(r.out, "\n  s_d"), sd, 0.03 * sd) << r.out;
  EXPECT_NEAR(number_after(r.out, "sigma_n / s_d"), 0.5, 0.05) << r.out;
  for (const char* line : {"degenerate", "kept input", "missed rays", "jets", "normals", "total"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;

  const std::string before = eval_json(dir, "noisy.ply", "sphere");
  const std::string after = eval_json(dir, "denoised.ply", "sphere");
  const double rms_before = json_number(before, "rms_sd"), rms_after = json_number(after, "rms_sd");
  EXPECT_LT(rms_after, rms_before / 2) << before << after;
  EXPECT_LT(json_number(after, "normal_p95_deg"), 10.0) << after;
  pjtest::report("cli denoise sphere 0.5 s_d: rms before (s_d)", rms_before);
  pjtest::report("cli denoise sphere 0.5 s_d: rms after (s_d)", rms_after);

  // The output carries the per-point results of §13.
  const auto out = pointjet::read_cloud(dir / "denoised.ply");
  ASSERT_EQ(out.size(), 20000u);
  ASSERT_TRUE(out.has_normals());
  ASSERT_EQ(out.k1.size(), out.size());
  ASSERT_EQ(out.quality.size(), out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_TRUE(out.positions[i].allFinite() && out.normals[i].allFinite()) << i;
    EXPECT_NEAR(out.normals[i].norm(), 1.0, 1e-9) << i;
    EXPECT_GE(out.k1[i], out.k2[i]) << i;
    EXPECT_TRUE(out.quality[i] >= 0 && out.quality[i] <= 1) << i << ": " << out.quality[i];
  }
  // The filtered curvature's accuracy is the filters' to get right (tests/pipeline).
}

TEST(CliFilter, DefaultBackendDenoises) {
  // What a user runs: no backend option (auto: OpenCL when there is a device).
  TempDir dir;
  sample(dir, "sphere", "noisy.ply", "10000", "0.5");
  const auto r = run_cli({"denoise", dir / "noisy.ply", "-o", dir / "denoised.ply", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("backend"), std::string::npos) << r.out;
  const double before = json_number(eval_json(dir, "noisy.ply", "sphere"), "rms_sd");
  const double after = json_number(eval_json(dir, "denoised.ply", "sphere"), "rms_sd");
  EXPECT_LT(after, before / 2) << r.out;
  pjtest::report("cli denoise, default backend, sphere 0.5 s_d: rms after (s_d)", after);
}

TEST(CliFilter, JetsKeepPositionsAndReadTheSphere) {
  TempDir dir;
  sample(dir, "sphere", "clean.ply", "20000", "0");
  const auto r = run_cli(
      {"jets", dir / "clean.ply", "-o", dir / "jets.ply", "--backend", "cpu", "--directions", "-q"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto in = pointjet::read_cloud(dir / "clean.ply");
  const auto out = pointjet::read_cloud(dir / "jets.ply");
  ASSERT_EQ(out.size(), in.size());
  ASSERT_EQ(out.d1.size(), out.size()) << "--directions writes d1";
  std::vector<double> k1, k2;
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out.positions[i], in.positions[i]) << "jets must not move point " << i;
    k1.push_back(std::abs(out.k1[i]));
    k2.push_back(std::abs(out.k2[i]));
  }
  EXPECT_NEAR(pjtest::median(k1), 1.0, 0.01);
  EXPECT_NEAR(pjtest::median(k2), 1.0, 0.01);
  const std::string e = eval_json(dir, "jets.ply", "sphere");
  EXPECT_LT(json_number(e, "normal_p95_deg"), 0.01) << e;
  pjtest::report("cli jets clean sphere: normal p95 (deg)", json_number(e, "normal_p95_deg"));
}

TEST(CliFilter, ThreadCountDoesNotChangeTheOutput) {
  TempDir dir;
  sample(dir, "torus", "noisy.ply", "10000", "0.5");
  for (const char* t : {"1", "2"}) {
    const auto r =
        run_cli({"denoise", dir / "noisy.ply", "-o", dir / (std::string("t") + t + ".ply"),
                 "--backend", "cpu", "--threads", t, "-q"},
                dir);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  EXPECT_EQ(read_text(dir / "t1.ply"), read_text(dir / "t2.ply"));
}

TEST(CliFilter, SmoothAndEnhanceDoWhatTheySay) {
  TempDir dir;
  sample(dir, "sphere", "noisy.ply", "10000", "0.2");
  auto r = run_cli({"smooth", dir / "noisy.ply", "-o", dir / "smooth.ply", "--backend", "cpu",
                    "--passes", "2", "-q"},
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("passes 2"), std::string::npos) << r.out;
  EXPECT_LT(json_number(eval_json(dir, "smooth.ply", "sphere"), "rms"),
            json_number(eval_json(dir, "noisy.ply", "sphere"), "rms"));

  // enhance pulls the rounded edges of a box towards the sharp box.
  sample(dir, "rounded-box", "rounded.ply", "5000", "0");
  r = run_cli({"enhance", dir / "rounded.ply", "-o", dir / "enhanced.ply", "--backend", "cpu",
               "--iterations", "3", "-q"},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("passes 3"), std::string::npos) << r.out;
  const double before = json_number(eval_json(dir, "rounded.ply", "box"), "mean");
  const double after = json_number(eval_json(dir, "enhanced.ply", "box"), "mean");
  EXPECT_LT(after, before);
  pjtest::report("cli enhance 3 passes: mean distance to the sharp box, after / before",
                 after / before);
}

TEST(CliFilter, ProgressLineOnStderrUnlessQuiet) {
  TempDir dir;
  sample(dir, "plane", "plane.xyz", "5000", "0.5");
  const auto r =
      run_cli({"jets", dir / "plane.xyz", "-o", dir / "jets.ply", "--backend", "cpu"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  // stderr is a pipe here: one line per update, no \r (that is for terminals only).
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("jets 100%\n"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("knn"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << "stdout holds only the summary";
  EXPECT_NE(r.out.find("jets: 5000 points"), std::string::npos) << r.out;
}

TEST(CliFilter, ProfileAndBackendAreReported) {
  TempDir dir;
  sample(dir, "sphere", "noisy.ply", "5000", "0.5");
  auto r = run_cli({"denoise", dir / "noisy.ply", "-o", dir / "paper.ply", "--backend", "cpu",
                    "--profile", "paper", "-q"},
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("profile        paper"), std::string::npos) << r.out;

  // No OpenCL platform: asking for OpenCL is an error (exit 1), auto falls back and says so.
  const std::filesystem::path empty = dir.path() / "no_vendors";
  std::filesystem::create_directories(empty);
  const std::vector<std::string> env = {"OCL_ICD_VENDORS=" + empty.string()};
  r = run_cli({"jets", dir / "noisy.ply", "-o", dir / "cl.ply", "--backend", "opencl", "-q"}, dir,
              env);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("OpenCL"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "cl.ply"));
  r = run_cli({"jets", dir / "noisy.ply", "-o", dir / "auto.ply", "--backend", "auto", "-q"}, dir,
              env);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("backend        cpu"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("OpenCL"), std::string::npos) << "the auto note says why: " << r.out;
}

}  // namespace
