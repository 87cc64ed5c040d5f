// The adversarial sweep as a permanent table: malformed and truncated files of every
// format, huge declared counts, extreme geometry (exact duplicates, 1e155, 1e-20), bad
// option values, unwritable outputs, signals and parallel runs. For every case: the exact
// input, the exit code, no output file after a failure, no temporary file ever, and no
// NaN or infinity in any output. Clouds are small: the whole table runs in seconds (it
// also runs under the sanitizers).
#include "cli_runner.hpp"

#include <pointjet/io.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using pjtest::CliProcess;
using pjtest::CliResult;
using pjtest::run_cli;
using pjtest::TempDir;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A small noisy sphere, written by the CLI itself.
void make_sphere(const TempDir& dir, const std::string& name, int n = 400) {
  ASSERT_EQ(run_cli({"sample", "sphere", "-n", std::to_string(n), "--noise", "0.3", "-o",
                     dir / name, "-q"},
                    dir)
                .code,
            0);
}

pointjet::Cloud scaled(const pointjet::Cloud& c, double s, const pointjet::Vec3& offset) {
  pointjet::Cloud out;
  out.positions = c.positions;
  for (auto& p : out.positions) p = p * s + offset;
  return out;
}

// Every number of every field of a written cloud is finite.
void expect_all_finite(const std::string& path) {
  const pointjet::Cloud c = pointjet::read_cloud(path);
  auto finite3 = [](const pointjet::Points& p) {
    return std::all_of(p.begin(), p.end(), [](const pointjet::Vec3& v) { return v.allFinite(); });
  };
  auto finite1 = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  EXPECT_TRUE(finite3(c.positions)) << path;
  EXPECT_TRUE(finite3(c.normals)) << path;
  EXPECT_TRUE(finite3(c.d1)) << path;
  EXPECT_TRUE(finite1(c.k1) && finite1(c.k2) && finite1(c.quality)) << path;
  for (const auto& e : c.extras) EXPECT_TRUE(finite1(e.values)) << path << " " << e.name;
}

// No file of the folder is a temporary output (".NAME.tmp-PID-N").
void expect_no_temp(const TempDir& dir) {
  for (const std::string& f : dir.files())
    EXPECT_EQ(f.find(".tmp-"), std::string::npos) << "temporary file left: " << f;
}

struct Case {
  const char* what;
  std::vector<std::string> files;  // "NAME=CONTENT" written to the folder first
  std::vector<std::string> args;   // "@" prefixes a name in the folder
  int code;
  const char* message;  // a substring of stderr (failures) or stdout ("" = any)
  const char* output;   // the output the command names ("" = none)
};

const std::string kPlyHead =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\n";
const std::string kPcdHead =
    "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
    "POINTS 2\n";

const std::vector<Case>& cases() {
  static const std::vector<Case> table = {
      // Malformed and truncated files of each format: exit 1, the file named.
      {"ply truncated body",
       {"a.ply=" + kPlyHead + "end_header\n0 0 0\n1 0 0\n"},
       {"info", "@a.ply"},
       1,
       "a.ply",
       ""},
      {"ply no end_header", {"a.ply=" + kPlyHead}, {"info", "@a.ply"}, 1, "a.ply", ""},
      {"ply huge count",
       {"a.ply=ply\nformat binary_little_endian 1.0\nelement vertex 99999999999999\nproperty "
        "float x\nproperty float y\nproperty float z\nend_header\n\x01\x02"},
       {"info", "@a.ply"},
       1,
       "a.ply",
       ""},
      {"ply float face index",
       {"m.ply=ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
        "y\nproperty float z\nelement face 1\nproperty list uchar float vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n"},
       {"sample", "@m.ply", "-n", "50", "-o", "@o.xyz"},
       1,
       "not an integer type",
       "o.xyz"},
      {"off truncated",
       {"m.off=OFF\n3 1 0\n0 0 0\n1 0 0\n"},
       {"sample", "@m.off", "-n", "50", "-o", "@o.xyz"},
       1,
       "m.off",
       "o.xyz"},
      {"off huge counts",
       {"m.off=OFF\n999999999999 999999999999 0\n0 0 0\n"},
       {"sample", "@m.off", "-n", "50", "-o", "@o.xyz"},
       1,
       "m.off",
       "o.xyz"},
      {"off face out of range",
       {"m.off=OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"},
       {"sample", "@m.off", "-n", "50", "-o", "@o.xyz"},
       1,
       "m.off",
       "o.xyz"},
      {"off zero-area mesh (eval)",
       {"m.off=OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n", "c.xyz=0 0 0\n1 0 0\n0 1 0\n"},
       {"eval", "@c.xyz", "@m.off", "-q"},
       1,
       "zero area",
       ""},
      {"pcd VERSION 9",
       {"a.pcd=" + std::string("VERSION 9") + kPcdHead.substr(10) + "DATA ascii\n0 0 0\n1 1 1\n"},
       {"info", "@a.pcd"},
       1,
       "VERSION",
       ""},
      {"pcd truncated binary",
       {"a.pcd=" + kPcdHead + "DATA binary\n\x01\x02\x03"},
       {"info", "@a.pcd"},
       1,
       "a.pcd",
       ""},
      {"pcd huge count",
       {"a.pcd=VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH "
        "999999999999\nHEIGHT 1\nPOINTS 999999999999\nDATA binary\n\x01"},
       {"info", "@a.pcd"},
       1,
       "a.pcd",
       ""},
      {"xyz garbage", {"a.xyz=0 0 0\n1 x 0\n"}, {"info", "@a.xyz"}, 1, "a.xyz", ""},
      {"xyz nan normal",
       {"a.xyz=0 0 0 nan 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n"},
       {"info", "@a.xyz"},
       1,
       "NaN or infinite normal",
       ""},
      {"conf is a directory",
       {},
       {"merge", "@scans.conf", "-o", "@o.ply"},
       1,
       "directory",
       "o.ply"},
      {"conf scan with nan",
       {"c.conf=bmesh s.xyz 0 0 0 0 0 0 1\n", "s.xyz=0 0 0\nnan 1 0\n"},
       {"merge", "@c.conf", "-o", "@o.ply"},
       1,
       "NaN or infinite coordinate",
       "o.ply"},
      {"conf pose overflows",
       {"c.conf=bmesh s.xyz 1e308 0 0 0 0 0 1\n", "s.xyz=1e308 0 0\n"},
       {"merge", "@c.conf", "-o", "@o.ply"},
       1,
       "double range",
       "o.ply"},
      {"conf bad quaternion",
       {"c.conf=bmesh s.xyz 0 0 0 0 0 0 2\n", "s.xyz=0 0 0\n"},
       {"merge", "@c.conf", "-o", "@o.ply"},
       1,
       "quaternion",
       "o.ply"},
      {"device input", {}, {"info", "/dev/zero"}, 1, "not a regular file", ""},
      {"missing input", {}, {"info", "@none.ply"}, 1, "none.ply", ""},
      // Bad option values are usage errors (2), messages in plain words.
      {"nan crease spread",
       {"a.xyz=0 0 0\n"},
       {"denoise", "@a.xyz", "-o", "@o.ply", "--crease-spread", "nan"},
       2,
       "finite",
       "o.ply"},
      {"nan sigma theta point",
       {"a.xyz=0 0 0\n"},
       {"denoise", "@a.xyz", "-o", "@o.ply", "--sigma-theta-point", "nan"},
       2,
       "finite",
       "o.ply"},
      {"nan enhance robust c",
       {"a.xyz=0 0 0\n"},
       {"enhance", "@a.xyz", "-o", "@o.ply", "--robust-c", "nan"},
       2,
       "finite",
       "o.ply"},
      {"eval --sd nan",
       {"a.xyz=0 0 0\n"},
       {"eval", "@a.xyz", "sphere", "--sd", "nan"},
       2,
       "must be 0 or more, got nan",
       ""},
      {"eval --sd inf",
       {"a.xyz=0 0 0\n"},
       {"eval", "@a.xyz", "sphere", "--sd", "inf"},
       2,
       "finite",
       ""},
      {"sample --seed -1",
       {},
       {"sample", "sphere", "--seed", "-1", "-o", "@o.xyz"},
       2,
       "must be 0 or more, got -1",
       "o.xyz"},
      {"sample --noise -1",
       {},
       {"sample", "sphere", "--noise", "-1", "-o", "@o.xyz"},
       2,
       "must be 0 or more, got -1",
       "o.xyz"},
      {"-k 2",
       {"a.xyz=0 0 0\n"},
       {"denoise", "@a.xyz", "-o", "@o.ply", "-k", "2"},
       2,
       "must be in 3 to 1000, got 2",
       "o.ply"},
      {"sample -n huge",
       {},
       {"sample", "sphere", "-n", "99999999999999", "-o", "@o.xyz"},
       2,
       "must be in 1 to 2147483647",
       "o.xyz"},
      {"threads -1",
       {"a.xyz=0 0 0\n"},
       {"smooth", "@a.xyz", "-o", "@o.ply", "--threads", "-1"},
       2,
       "must be 0 or more, got -1",
       "o.ply"},
      {"s0-max -1",
       {"a.xyz=0 0 0\n"},
       {"enhance", "@a.xyz", "-o", "@o.ply", "--s0-max", "-1"},
       2,
       "must be 0 or more, got -1",
       "o.ply"},
      {"-k 1001",
       {"a.xyz=0 0 0\n"},
       {"denoise", "@a.xyz", "-o", "@o.ply", "-k", "1001"},
       2,
       "",
       "o.ply"},
      {"unknown command", {}, {"denoize", "a.ply"}, 2, "unknown command 'denoize'", ""},
      // Outputs that cannot be written.
      {"float overflow asked",
       {},
       {"sample", "sphere", "-n", "50", "--noise", "1e42", "--precision", "float", "-o", "@o.ply"},
       1,
       "beyond the float range",
       "o.ply"},
      {"output name too long",
       {},
       {"sample", "sphere", "-n", "50", "-o", "@" + std::string(300, 'n') + ".ply"},
       1,
       "",
       ""},
      {"output folder missing",
       {},
       {"sample", "sphere", "-n", "50", "-o", "@no/o.ply"},
       1,
       "does not exist",
       ""},
      // Extreme but valid: exit 0 and finite outputs.
      {"pcd float default overflows: double written",
       {},
       {"sample", "sphere", "-n", "50", "--noise", "1e42", "-o", "@o.pcd"},
       0,
       "",
       "o.pcd"},
      {"output name of 250 bytes",
       {},
       {"sample", "sphere", "-n", "50", "-o", "@" + std::string(246, 'n') + ".ply"},
       0,
       "",
       ""},
      {"zero noise: no nan sigma",
       {},
       {"sample", "sphere", "-n", "50", "--noise", "0", "-o", "@o.xyz"},
       0,
       "noise",
       "o.xyz"},
  };
  return table;
}

std::string expand(const std::string& arg, const TempDir& dir) {
  if (arg.empty() || arg[0] != '@') return arg;
  const std::string name = arg.substr(1);
  return dir / name;
}

TEST(CliHardening, EveryCaseOfTheTable) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.what);
    TempDir dir;
    for (const std::string& f : c.files) {
      const auto eq = f.find('=');
      write_text(dir / f.substr(0, eq), f.substr(eq + 1));
    }
    std::vector<std::string> args;
    for (const std::string& a : c.args) args.push_back(expand(a, dir));
    if (std::string(c.what) == "conf is a directory")
      std::filesystem::create_directory(dir / "scans.conf");
    const CliResult r = run_cli(args, dir);
    EXPECT_EQ(r.code, c.code) << r.err << r.out;
    const std::string& text = c.code == 0 ? r.out : r.err;
    EXPECT_NE(text.find(c.message), std::string::npos) << text;
    if (c.code != 0) {
      if (*c.output) {
        EXPECT_FALSE(std::filesystem::exists(dir / c.output));
      }
    } else if (*c.output) {
      expect_all_finite(dir / c.output);
    }
    // No internal names in any message.
    for (const char* leak : {"drop_non_finite", "make_sampled_case", "sample_mesh", "basic_filebuf",
                             "evaluate:", "1797693134862315"})
      EXPECT_EQ(r.err.find(leak), std::string::npos) << r.err;
    expect_no_temp(dir);
  }
}

// Exact duplicates (a scan's zero returns at the origin). The k-NN, which every command
// runs on the CPU, costs no more for 40k copies of one point than for distinct points
// (it took 75 s, quadratically). The filters keep each copy as a sample: a copy whose
// neighbours are all copies has no local shape (a plane jet, quality 0) and keeps its
// position; the other points are filtered as usual, on both backends.
TEST(CliHardening, ExactDuplicates) {
  TempDir dir;
  make_sphere(dir, "s.xyz", 2000);
  const std::string sphere = pjtest::read_text(dir / "s.xyz");
  std::string copies;
  for (int i = 0; i < 40000; ++i) copies += "0 0 0\n";
  write_text(dir / "many.xyz", sphere + copies);
  const auto t0 = std::chrono::steady_clock::now();
  CliProcess p({"info", dir / "many.xyz", "-q"}, dir.path());
  const CliResult info = p.wait_for(60);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_LT(seconds, 10.0);
  EXPECT_EQ(pjtest::number_after(info.out, "s_d tangent"), 0.0);  // the median is a copy

  write_text(dir / "some.xyz", sphere + copies.substr(0, 6 * 1000));
  for (const char* backend : {"cpu", "opencl"}) {
    SCOPED_TRACE(backend);
    const CliResult r = run_cli(
        {"denoise", dir / "some.xyz", "-o", dir / "o.ply", "--backend", backend, "-q"}, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    expect_all_finite(dir / "o.ply");
    const pointjet::Cloud c = pointjet::read_cloud(dir / "o.ply");
    ASSERT_EQ(c.size(), 3000u);
    EXPECT_LT(c.positions[2999].norm(), 1e-6);  // kept (up to the float path's rounding)
    EXPECT_EQ(c.quality[2999], 0.0);
    double worst = 0;
    for (std::size_t i = 0; i < 2000; ++i)
      worst = std::max(worst, std::abs(c.positions[i].norm() - 1));
    EXPECT_LT(worst, 0.05);
  }
  // Only copies (no spacing at all): a clear error, no output.
  write_text(dir / "all.xyz", copies.substr(0, 6 * 100));
  const CliResult r = run_cli({"denoise", dir / "all.xyz", "-o", dir / "a.ply", "-q"}, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no spacing"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "a.ply"));
  expect_no_temp(dir);
}

// The result does not depend on the unit or the origin: the same sphere at 1e-20, in
// millimetres, at 1e20, at 1e155 and around (1e6, 1e6, 1e6) gives the unit result mapped
// the same way, on the float path (OpenCL) and the CPU path.
TEST(CliHardening, ResultsFollowTheScaleAndTheOrigin) {
  TempDir dir;
  make_sphere(dir, "unit.ply");
  const pointjet::Cloud unit = pointjet::read_cloud(dir / "unit.ply");
  struct Frame {
    double scale;
    pointjet::Vec3 offset;
    const char* backend;
  };
  const pointjet::Vec3 zero = pointjet::Vec3::Zero(), far(1e6, 1e6, 1e6);
  const std::vector<Frame> frames = {{1e-20, zero, "opencl"},
                                     {1e3, zero, "opencl"},
                                     {1e20, zero, "opencl"},
                                     {1e155, zero, "cpu"},
                                     {1.0, far, "opencl"}};
  std::map<std::string, double> sd_of;  // the s_d each backend's unit-scale run reports
  for (const char* backend : {"cpu", "opencl"}) {
    const CliResult u = run_cli({"denoise", dir / "unit.ply", "-o",
                                 dir / (std::string(backend) + ".ply"), "--backend", backend},
                                dir);
    ASSERT_EQ(u.code, 0) << u.err;
    sd_of[backend] = pjtest::number_after(u.out, "s_d ");
  }
  for (const Frame& f : frames) {
    SCOPED_TRACE(std::to_string(f.scale) + " " + f.backend + " offset " +
                 std::to_string(f.offset.x()));
    pointjet::write_cloud(scaled(unit, f.scale, f.offset), dir / "in.ply");
    const CliResult r =
        run_cli({"denoise", dir / "in.ply", "-o", dir / "out.ply", "--backend", f.backend}, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    expect_all_finite(dir / "out.ply");
    const pointjet::Cloud out = pointjet::read_cloud(dir / "out.ply");
    const pointjet::Cloud ref = pointjet::read_cloud(dir / (std::string(f.backend) + ".ply"));
    ASSERT_EQ(out.size(), ref.size());
    double worst = 0;
    for (std::size_t i = 0; i < out.size(); ++i)
      worst = std::max(worst, ((out.positions[i] - f.offset) / f.scale - ref.positions[i]).norm());
    // s_d is about 0.1 here: 1e-3 s_d is far below any filtering effect.
    EXPECT_LT(worst, 1e-4);
    // The reported s_d follows the scale (the same pipeline at unit scale: its table is
    // sheet-aware, so it is compared with denoise's own figure, not with info's).
    const double sd = pjtest::number_after(r.out, "s_d ");
    EXPECT_NEAR(sd / f.scale, sd_of[f.backend], 1e-3 * sd_of[f.backend]);
    const double sd_unit =
        pjtest::number_after(run_cli({"info", dir / "unit.ply", "-q"}, dir).out, "s_d tangent");
    // info (and jets, which crashed at 1e155) at that scale.
    const CliResult info = run_cli({"info", dir / "in.ply", "-q"}, dir);
    EXPECT_EQ(info.code, 0) << info.err;
    EXPECT_NEAR(pjtest::number_after(info.out, "s_d tangent") / f.scale, sd_unit, 1e-6 * sd_unit);
    if (f.scale < 1e100) continue;
    const CliResult jets =
        run_cli({"jets", dir / "in.ply", "-o", dir / "j.ply", "--backend", f.backend, "-q"}, dir);
    EXPECT_EQ(jets.code, 0) << jets.err;
    expect_all_finite(dir / "j.ply");
  }
  expect_no_temp(dir);
}

// Coordinates past the float-radius range but finite: eval and sample fail or succeed
// with a message, never a crash or inf.
TEST(CliHardening, EvalAtExtremeScales) {
  TempDir dir;
  make_sphere(dir, "unit.ply");
  const pointjet::Cloud unit = pointjet::read_cloud(dir / "unit.ply");
  pointjet::write_cloud(scaled(unit, 1e200, pointjet::Vec3::Zero()), dir / "far.ply");
  const CliResult r = run_cli({"eval", dir / "far.ply", "sphere", "-q"}, dir);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
}

// k = 1000, the top of the documented range, on the default OpenCL backend: 16 work-items
// of private arrays overflowed PoCL's worker stack at k >= 900.
TEST(CliHardening, LargestNeighbourhoodOnOpenCL) {
  TempDir dir;
  make_sphere(dir, "k.ply", 1001);
  const CliResult r =
      run_cli({"denoise", dir / "k.ply", "-o", dir / "o.ply", "-k", "1000", "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  expect_all_finite(dir / "o.ply");
  expect_no_temp(dir);
}

// SIGTERM and SIGHUP during the computation stop the run like Ctrl-C: the old output is
// kept, no temporary file remains, the exit code is 128 + the signal.
TEST(CliHardening, StopSignalsKeepTheOldOutput) {
  TempDir dir;
  make_sphere(dir, "in.ply", 30000);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    SCOPED_TRACE(sig);
    const std::string out = dir / "out.ply";
    write_text(out, "an older result");
    CliProcess p({"denoise", dir / "in.ply", "-o", out, "--backend", "cpu"}, dir.path());
    ASSERT_TRUE(p.wait_for_stderr("jets", 60)) << p.stderr_so_far();
    ::kill(p.pid(), sig);
    const CliResult r = p.wait_for(30);
    EXPECT_EQ(r.code, 128 + sig) << r.err;
    EXPECT_NE(r.err.find("cancelled"), std::string::npos) << r.err;
    EXPECT_EQ(pjtest::read_text(out), "an older result");
    expect_no_temp(dir);
  }
  // Ctrl-C while writing: either the run finished (complete file) or it kept the old one.
  const std::string out = dir / "w.xyz";
  write_text(out, "an older result");
  CliProcess p({"sample", "sphere", "-n", "400000", "-o", out}, dir.path());
  ASSERT_TRUE(p.wait_for_stderr("writing", 60)) << p.stderr_so_far();
  ::kill(p.pid(), SIGINT);
  const CliResult r = p.wait_for(30);
  if (r.code == 0)
    EXPECT_EQ(pointjet::read_cloud(out).size(), 400000u);
  else
    EXPECT_EQ(pjtest::read_text(out), "an older result") << r.code;
  expect_no_temp(dir);
}

// Runs the CLI with a file size limit, or with stdout a pipe nobody reads.
int run_limited(const std::vector<std::string>& args, bool fsize_limit, bool closed_pipe) {
  int fds[2];
  if (closed_pipe && ::pipe(fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (fsize_limit) {
      rlimit lim{20000, 20000};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    if (closed_pipe) {
      ::close(fds[0]);
      ::dup2(fds[1], 1);
    }
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 2);
    pjtest::exec_cli(args);
  }
  if (closed_pipe) {
    ::close(fds[0]);  // the reader goes away before the CLI prints its summary
    ::close(fds[1]);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(CliHardening, FileSizeLimitAndClosedPipe) {
  TempDir dir;
  // SIGXFSZ killed the process with its temporary file left; now the write fails cleanly.
  EXPECT_EQ(
      run_limited({"sample", "sphere", "-n", "20000", "-o", dir / "big.ply", "-q"}, true, false),
      1);
  EXPECT_FALSE(std::filesystem::exists(dir / "big.ply"));
  expect_no_temp(dir);
  // `pointjet ... | true`: the output file is complete, the closed pipe is no error.
  EXPECT_EQ(run_limited({"sample", "sphere", "-n", "2000", "-o", dir / "s.ply", "-q"}, false, true),
            0);
  EXPECT_EQ(pointjet::read_cloud(dir / "s.ply").size(), 2000u);
  // A full stdout is an error.
  CliResult full;
  {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int f = ::open("/dev/full", O_WRONLY);
      ::dup2(f, 1);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 2);
      std::string exe = PJ_CLI_PATH, cmd = "info", in = dir / "s.ply";
      char* argv[] = {exe.data(), cmd.data(), in.data(), nullptr};
      ::execv(exe.c_str(), argv);
      ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    full.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  EXPECT_EQ(full.code, 1);
}

// A read-only folder: refused before any work (root writes anywhere: skipped).
TEST(CliHardening, ReadOnlyFolder) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  TempDir dir;
  std::filesystem::create_directory(dir / "ro");
  std::filesystem::permissions(
      dir / "ro", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  const CliResult r = run_cli({"sample", "sphere", "-n", "50", "-o", dir / "ro/o.ply"}, dir);
  std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_all);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir / "ro"));
}

// Two runs writing one output path at once: both succeed, the file is one run's complete
// result (the same for both: deterministic), and no temporary file is left.
TEST(CliHardening, ParallelRunsOnOneOutput) {
  TempDir dir;
  make_sphere(dir, "in.ply", 3000);
  const std::string out = dir / "o.ply";
  // One run each at the preset's k: the writes are the subject, not the residual rule's
  // further runs (docs/method.md §12).
  const std::vector<std::string> at_k = {"--adapt-to-residuals", "false"};
  auto args = [&](const std::string& to) {
    std::vector<std::string> a = {"denoise", dir / "in.ply", "-o", to, "--backend", "cpu", "-q"};
    a.insert(a.end(), at_k.begin(), at_k.end());
    return a;
  };
  CliProcess a(args(out), dir.path());
  std::filesystem::create_directory(dir / "b");  // the second child's captured output
  CliProcess b(args(out), dir.path() / "b");
  EXPECT_EQ(a.wait().code, 0);
  EXPECT_EQ(b.wait().code, 0);
  ASSERT_EQ(run_cli(args(dir / "single.ply"), dir).code, 0);
  EXPECT_EQ(pjtest::read_text(out), pjtest::read_text(dir / "single.ply"));
  expect_no_temp(dir);
}

}  // namespace
