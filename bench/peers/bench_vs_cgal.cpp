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
// Each time is the best of --repeats runs, as wall seconds and as CPU seconds (user +
// system of every thread, children included for the commands): on a machine others share,
// the CPU seconds still compare the work done. The CPU is named from /proc/cpuinfo.
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>

#include "cgal_points.hpp"

#include <CGAL/jet_estimate_normals.h>
#include <CGAL/jet_smooth_point_set.h>
#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/global_control.h>
#endif

#include <sys/resource.h>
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

using peers::Concurrency;
using peers::PointNormal;
using peers::to_cgal;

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

struct Time {
  double wall = 1e300, cpu = 1e300;
};

double cpu_seconds() {
  double s = 0;
  for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    getrusage(who, &u);
    s += double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return s;
}

Time time_of(const std::function<void()>& f) {
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  f();
  Time t;
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu = cpu_seconds() - c0;
  return t;
}

Time best_of(int repeats, const std::function<void()>& f) {
  Time best;
  for (int r = 0; r < repeats; ++r) {
    const Time t = time_of(f);
    best.wall = std::min(best.wall, t.wall);
    best.cpu = std::min(best.cpu, t.cpu);
  }
  return best;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// The whole command as a user runs it, output to a temporary PLY.
Time command_time(const Options& o, const char* preset) {
  const std::string out = "/tmp/bench_vs_cgal_" + std::string(preset) + ".ply";
  const std::string cmd = quoted(o.cli) + " " + preset + " " + quoted(o.input) + " -o " +
                          quoted(out) + " -q -k " + std::to_string(o.k) + " --threads " +
                          std::to_string(o.threads);
  const Time s = best_of(o.repeats, [&] {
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
  const Time denoise_cmd = command_time(o, "denoise");
  const Time jets_cmd = command_time(o, "jets");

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
  const Time denoise_lib = best_of(o.repeats, [&] {
    pointjet::Cloud c = input;
    denoise_report = pointjet::denoise(c, dp, *backend, run);
  });
  const Time jets_lib = best_of(o.repeats, [&] {
    pointjet::Cloud c = input;
    jets_report = pointjet::compute_jets(c, jp, *backend, run);
  });
  // CGAL at the k pointjet's denoise ended with (§12: the noise and residual rules).
  // Recomputing it from the reported noise ratio is not the same: that ratio is measured
  // again at the grown k, so it can round to another k.
  const int k = denoise_report.k;
  std::printf("  sigma_n / s_d = %.3f: pointjet ran k = %d, CGAL runs k = %d (%s)\n",
              denoise_report.noise_ratio, k, k, concurrency);
  print_stages("denoise()", denoise_report);
  print_stages("compute_jets()", jets_report);

  Time smooth_cgal, normals_cgal;
  if (!o.skip_cgal) {
    for (int r = 0; r < o.repeats; ++r) {
      // The conversion to CGAL's points is not timed: only the call.
      std::vector<PointNormal> pts = to_cgal(input.positions);
      const Time s = time_of([&] {
        CGAL::jet_smooth_point_set<Concurrency>(pts, unsigned(k), peers::cgal_points_only());
      });
      std::vector<PointNormal> raw = to_cgal(input.positions);
      const Time n = time_of([&] {
        CGAL::jet_estimate_normals<Concurrency>(raw, unsigned(k), peers::cgal_with_normals());
      });
      smooth_cgal.wall = std::min(smooth_cgal.wall, s.wall);
      smooth_cgal.cpu = std::min(smooth_cgal.cpu, s.cpu);
      normals_cgal.wall = std::min(normals_cgal.wall, n.wall);
      normals_cgal.cpu = std::min(normals_cgal.cpu, n.cpu);
    }
  }

  std::printf(
      "\nwall seconds (CPU seconds)\n\n| | pointjet command | pointjet library | CGAL (the call) | "
      "command / CGAL | library / CGAL |\n|---|---:|---:|---:|---:|---:|\n");
  auto row = [&](const char* name, Time cmd, Time lib, Time cgal) {
    std::printf("| %s | %.2f (%.2f) | %.2f (%.2f) |", name, cmd.wall, cmd.cpu, lib.wall, lib.cpu);
    if (o.skip_cgal)
      std::printf(" - | - | - |\n");
    else
      std::printf(" %.2f (%.2f) | %.3f (%.3f) | %.3f (%.3f) |\n", cgal.wall, cgal.cpu,
                  cmd.wall / cgal.wall, cmd.cpu / cgal.cpu, lib.wall / cgal.wall,
                  lib.cpu / cgal.cpu);
  };
  row("`denoise` vs `jet_smooth_point_set`", denoise_cmd, denoise_lib, smooth_cgal);
  row("`jets` vs `jet_estimate_normals`", jets_cmd, jets_lib, normals_cgal);
  std::printf("\naims: denoise / CGAL <= 0.333, jets / CGAL <= 0.167 (the command's ratio)\n");
  return 0;
}
