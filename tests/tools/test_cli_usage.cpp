// The command line itself: --help lists every option with the library's defaults, and
// exit codes separate usage errors (2) from bad input (1).
#include "cli_runner.hpp"

#include <pointjet/pipeline.hpp>

#include <gtest/gtest.h>

#include <sstream>

namespace {

using pjtest::run_cli;
using pjtest::TempDir;

// The help line that declares `option`: "  --name ..." or "  -x,--name ..." (not a
// description that mentions it).
std::string help_line(const std::string& help, const std::string& option) {
  std::istringstream in(help);
  for (std::string line; std::getline(in, line);) {
    const auto start = line.find_first_not_of(' ');
    if (start == std::string::npos || line[start] != '-') continue;
    const std::string names = line.substr(start, line.find(' ', start) - start);
    std::istringstream list(names);
    for (std::string name; std::getline(list, name, ',');)
      if (name == option) return line;
  }
  return {};
}

// CLI11 prints "--name TYPE=DEFAULT": the default follows the first '=' of the line.
bool shows_default(const std::string& line, const std::string& value) {
  const auto eq = line.find('=');
  if (eq == std::string::npos) return false;
  const auto end = line.find(' ', eq);
  return line.substr(eq + 1, end == std::string::npos ? std::string::npos : end - eq - 1) == value;
}

// How CLI11 prints a default: the value streamed, as CLI11's to_string does.
template <class T>
std::string shown(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

TEST(CliUsage, TopLevelHelpListsEveryCommand) {
  TempDir dir;
  const auto r = run_cli({"--help"}, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* cmd :
       {"denoise", "smooth", "enhance", "jets", "merge", "sample", "eval", "info"})
    EXPECT_NE(r.out.find(cmd), std::string::npos) << "missing command " << cmd << "\n" << r.out;
}

TEST(CliUsage, FilterHelpShowsTheLibraryDefaults) {
  TempDir dir;
  const pointjet::PresetParams d;
  const pointjet::BackendOptions b;
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"--neighbors", shown(d.neighbors.k)},
      {"--frame-iterations", shown(d.jets.frame_iterations)},
      {"--robust-c", shown(d.jets.robust_c)},
      {"--sigma-f", shown(d.filters.sigma_f)},
      {"--sigma-theta", shown(d.filters.robust.theta_deg)},
      {"--sigma-position", shown(d.filters.robust.position)},
      {"--sigma-curvature", shown(d.filters.robust.curvature)},
      {"--sigma-position-normal", shown(d.filters.robust.position_normal)},
      {"--sigma-theta-point", shown(d.filters.robust.theta_point_deg)},
      {"--adaptive", d.filters.adaptive ? "true" : "false"},
      {"--crease-spread", shown(d.filters.rounds.crease_spread)},
      {"--base-rounds", shown(d.filters.rounds.base)},
      {"--curved-further-rounds", d.filters.rounds.curved_further ? "true" : "false"},
      {"--quality-in-point-filters", d.filters.quality_in_point_filters ? "true" : "false"},
      {"--normal-iterations", shown(d.filters.rounds.iterations)},
      {"--sigma-g-curvature", shown(d.filters.paper.curvature)},
      {"--sigma-g-normal", shown(d.filters.paper.normal)},
      {"--sigma-g-point", shown(d.filters.paper.point)},
      {"--use-quality", d.filters.use_quality ? "true" : "false"},
      {"--filter-curvature", d.filters.filter_curvature ? "true" : "false"},
      {"--profile", pointjet::to_string(d.jets.profile)},
      {"--backend", pointjet::to_string(b.kind)},
      {"--threads", shown(b.run.threads)},
  };
  const auto r = run_cli({"denoise", "--help"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& [option, value] : expected) {
    const std::string line = help_line(r.out, option);
    ASSERT_FALSE(line.empty()) << option << " not in help:\n" << r.out;
    EXPECT_TRUE(shows_default(line, value))
        << option << " should show default " << value << ": " << line;
  }
  for (const char* flag : {"--quiet", "--ascii", "--directions", "--output"})
    EXPECT_FALSE(help_line(r.out, flag).empty()) << flag;

  const pointjet::SmoothParams sm;
  const auto smooth = run_cli({"smooth", "--help"}, dir);
  EXPECT_TRUE(shows_default(help_line(smooth.out, "--passes"), shown(sm.passes))) << smooth.out;
  const pointjet::EnhanceParams en;
  const auto enhance = run_cli({"enhance", "--help"}, dir);
  EXPECT_TRUE(shows_default(help_line(enhance.out, "--iterations"), shown(en.iterations)))
      << enhance.out;
  EXPECT_TRUE(shows_default(help_line(enhance.out, "--s0-max"), shown(en.s0_max))) << enhance.out;
  EXPECT_TRUE(
      shows_default(help_line(enhance.out, "--paper-kernels"), en.paper_kernels ? "true" : "false"))
      << enhance.out;
  // enhance's jets keep JetParams' Welsch constant: its --robust-c shows that one.
  EXPECT_TRUE(shows_default(help_line(enhance.out, "--robust-c"), shown(en.jets.robust_c)))
      << enhance.out;
  const pointjet::JetsParams jp;
  const auto jets = run_cli({"jets", "--help"}, dir);
  EXPECT_TRUE(shows_default(help_line(jets.out, "--filter-jets"), jp.filter ? "true" : "false"))
      << jets.out;
}

TEST(CliUsage, EveryCommandHasHelp) {
  TempDir dir;
  for (const char* cmd :
       {"denoise", "smooth", "enhance", "jets", "merge", "sample", "eval", "info"}) {
    const auto r = run_cli({cmd, "--help"}, dir);
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.out.find("--quiet"), std::string::npos) << cmd;
  }
}

TEST(CliUsage, UsageErrorsExitWith2) {
  TempDir dir;
  const std::string in = dir / "in.xyz";
  { std::ofstream(in) << "0 0 0\n1 0 0\n0 1 0\n"; }
  const std::vector<std::vector<std::string>> bad = {
      {},                                               // no command
      {"frobnicate"},                                   // unknown command
      {"denoise", in},                                  // no -o
      {"denoise", in, "-o", dir / "o.ply", "--bogus"},  // unknown option
      {"denoise", in, "-o", dir / "o.ply", "--backend", "gpu"},
      {"denoise", in, "-o", dir / "o.ply", "--profile", "fancy"},
      {"denoise", in, "-o", dir / "o.ply", "--threads", "-1"},
      {"denoise", in, "-o", dir / "o.ply", "-k", "two"},
      {"sample", "sphere", "-o", dir / "o.ply", "-n", "-5"},
  };
  for (const auto& args : bad) {
    const auto r = run_cli(args, dir);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_EQ(r.code, 2) << joined << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << joined;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
}

TEST(CliUsage, MissingInputFileExitsWith1AndNamesIt) {
  TempDir dir;
  const std::string missing = dir / "no_such_cloud.ply";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"denoise", missing, "-o", dir / "o.ply"},
        std::vector<std::string>{"info", missing},
        std::vector<std::string>{"eval", missing, "sphere"},
        std::vector<std::string>{"merge", dir / "no_such.conf", "-o", dir / "o.ply"}}) {
    const auto r = run_cli(args, dir);
    EXPECT_EQ(r.code, 1) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("no_such"), std::string::npos) << args[0] << ": " << r.err;
  }
}

}  // namespace
