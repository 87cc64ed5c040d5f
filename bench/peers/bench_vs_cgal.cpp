// pointjet against CGAL on the same points, in one process, with the ratios the speed aim
// is stated in (docs/benchmarks.md, section 2):
//   - `pointjet denoise` (the whole command: read the binary PLY, denoise, write) and the
//     library's denoise() against CGAL jet_smooth_point_set;
//   - `pointjet jets` (the whole command) and compute_jets() against CGAL
//     jet_estimate_normals;
// CGAL's call alone is timed (its input already in memory), at the k pointjet ended up
// with (§12 grows k on noisy scans), with TBB limited to the same thread count.
//
//   bench_vs_cgal --input CLOUD.ply --cli PATH/TO/pointjet [--threads 2] [--k 25]
//                 [--repeats 1] [--skip-cgal]
//
// Each time is the best of --repeats runs. The CPU is named from /proc/cpuinfo.
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>

#include "pipeline/pass_runner.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/jet_smooth_point_set.h>
#include <CGAL/property_map.h>
#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/global_control.h>
#endif

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_3;
using CgalVector = Kernel::Vector_3;
using PointNormal = std::pair<CgalPoint, CgalVector>;
#ifdef CGAL_LINKED_WITH_TBB
using Concurrency = CGAL::Parallel_tag;
#else
using Concurrency = CGAL::Sequential_tag;
#endif

struct Options {
  std::string input, cli;
  int threads = 2, k = 25, repeats = 1;
  bool skip_cgal = false;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "bench_vs_cgal: %s\nusage: bench_vs_cgal --input CLOUD.ply --cli PATH/TO/pointjet "
               "[--threads 2] [--k 25] [--repeats 1] [--skip-cgal]\n",
               why);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    if (a == "--input")
      o.input = value();
    else if (a == "--cli")
      o.cli = value();
    else if (a == "--threads")
      o.threads = std::stoi(value());
    else if (a == "--k")
      o.k = std::stoi(value());
    else if (a == "--repeats")
      o.repeats = std::max(1, std::stoi(value()));
    else if (a == "--skip-cgal")
      o.skip_cgal = true;
    else
      usage(("unknown option " + a).c_str());
  }
  if (o.input.empty() || o.cli.empty()) usage("--input and --cli are required");
  return o;
}

std::string cpu_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

double seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double best_of(int repeats, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) best = std::min(best, seconds_of(f));
  return best;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// The whole command as a user runs it, output to a temporary PLY.
double command_seconds(const Options& o, const char* preset) {
  const std::string out = "/tmp/bench_vs_cgal_" + std::string(preset) + ".ply";
  const std::string cmd = quoted(o.cli) + " " + preset + " " + quoted(o.input) + " -o " +
                          quoted(out) + " -q -k " + std::to_string(o.k) + " --threads " +
                          std::to_string(o.threads);
  double s = best_of(o.repeats, [&] {
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "bench_vs_cgal: failed: %s\n", cmd.c_str());
      std::exit(1);
    }
  });
  std::remove(out.c_str());
  return s;
}

void print_stages(const char* what, const pointjet::Report& r) {
  std::printf("  %s stages:", what);
  for (const auto& t : r.timings) std::printf(" %s %.3f s,", t.stage.c_str(), t.seconds);
  std::printf(" (%s)\n", r.backend.c_str());
}

std::vector<PointNormal> to_cgal(const pointjet::Points& input) {
  std::vector<PointNormal> pts;
  pts.reserve(input.size());
  for (const auto& p : input) pts.emplace_back(CgalPoint(p.x(), p.y(), p.z()), CgalVector(0, 0, 0));
  return pts;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
#ifdef CGAL_LINKED_WITH_TBB
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(o.threads));
  const char* concurrency = "TBB";
#else
  const char* concurrency = "sequential";
#endif
  const pointjet::Cloud input = pointjet::read_cloud(o.input);
  std::printf("bench_vs_cgal: %s, %zu points, k = %d, %d threads\n", o.input.c_str(),
              input.positions.size(), o.k, o.threads);
  std::printf("  CPU: %s\n", cpu_name().c_str());

  // The whole commands (each its own process: PoCL's disk cache is warm after the first).
  const double denoise_cmd = command_seconds(o, "denoise");
  const double jets_cmd = command_seconds(o, "jets");

  // The library calls on a backend made once (as a program that filters many clouds).
  pointjet::BackendOptions bo;
  bo.run.threads = o.threads;
  std::unique_ptr<pointjet::Backend> backend = pointjet::make_backend(bo);
  pointjet::RunOptions run;
  run.threads = o.threads;
  pointjet::DenoiseParams dp;
  dp.neighbors.k = o.k;
  pointjet::JetsParams jp;
  jp.neighbors.k = o.k;
  pointjet::Report denoise_report, jets_report;
  const double denoise_lib = best_of(o.repeats, [&] {
    pointjet::Cloud c = input;
    denoise_report = pointjet::denoise(c, dp, *backend, run);
  });
  const double jets_lib = best_of(o.repeats, [&] {
    pointjet::Cloud c = input;
    jets_report = pointjet::compute_jets(c, jp, *backend, run);
  });
  // CGAL at the k pointjet's noise rule chose (§12).
  const int k = pointjet::detail::adapt_neighbors_to_noise(dp, denoise_report.noise_ratio,
                                                           input.positions.size());
  std::printf("  sigma_n / s_d = %.3f: pointjet ran k = %d, CGAL runs k = %d (%s)\n",
              denoise_report.noise_ratio, k, k, concurrency);
  print_stages("denoise()", denoise_report);
  print_stages("compute_jets()", jets_report);

  double smooth_cgal = 0, normals_cgal = 0;
  if (!o.skip_cgal) {
    double best_smooth = 1e300, best_normals = 1e300;
    for (int r = 0; r < o.repeats; ++r) {
      std::vector<PointNormal> pts = to_cgal(input.positions);
      best_smooth = std::min(
          best_smooth, seconds_of([&] {
            CGAL::jet_smooth_point_set<Concurrency>(
                pts, unsigned(k),
                CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointNormal>()));
          }));
      std::vector<PointNormal> raw = to_cgal(input.positions);
      best_normals = std::min(
          best_normals, seconds_of([&] {
            CGAL::jet_estimate_normals<Concurrency>(
                raw, unsigned(k),
                CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointNormal>())
                    .normal_map(CGAL::Second_of_pair_property_map<PointNormal>()));
          }));
    }
    smooth_cgal = best_smooth;
    normals_cgal = best_normals;
  }

  std::printf(
      "\n| | pointjet command | pointjet library | CGAL (the call) | command / CGAL | "
      "library / CGAL |\n|---|---:|---:|---:|---:|---:|\n");
  auto row = [&](const char* name, double cmd, double lib, double cgal) {
    if (cgal > 0)
      std::printf("| %s | %.2f s | %.2f s | %.2f s | %.3f | %.3f |\n", name, cmd, lib, cgal,
                  cmd / cgal, lib / cgal);
    else
      std::printf("| %s | %.2f s | %.2f s | - | - | - |\n", name, cmd, lib);
  };
  row("`denoise` vs `jet_smooth_point_set`", denoise_cmd, denoise_lib, smooth_cgal);
  row("`jets` vs `jet_estimate_normals`", jets_cmd, jets_lib, normals_cgal);
  std::printf("\naims: denoise / CGAL <= 0.333, jets / CGAL <= 0.167 (the command's ratio)\n");
  return 0;
}
