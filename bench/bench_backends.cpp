// Reference path vs OpenCL (PoCL here), per stage, on points sampled from armadillo.off
// (a torus when ../shared is absent) with noise 0.5 s_d, k = 25; and a full `denoise` of
// the merged bunny scans. Both backends use all cores of the machine.
//
//   bench_backends                                   # everything (minutes on 2 cores)
//   bench_backends --benchmark_filter='/100000/'     # the 100k rows only
//   bench_backends --benchmark_filter=Denoise                # whole presets only
//
// Throughput is reported as points/s (items_per_second). Before the benchmarks run, the
// kernel build time is measured cold (an empty PoCL cache in a fresh directory, unless
// POCL_CACHE_DIR is set) and cached (the same build again, served by PoCL's cache).
//
// Measured (docs/benchmarks.md section 1, idle 2-core machine, PoCL 3.1): OpenCL /
// reference 17x for the jets, 4-5x for the filters; merged bunny denoise 10.1 s -> 1.93 s.
#include "opencl/device_context.hpp"
#include "opencl/opencl_backend.hpp"

#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pointjet.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

using namespace pointjet;

namespace {

std::string shared_data() {
  const std::string dir = PJ_SHARED_DATA_DIR;
  return std::filesystem::is_directory(dir) ? dir : std::string();
}

// One benchmark input: points, table and the scales of a first robust pass, plus the
// reference jets that the filter stages start from (the same input for both paths).
struct Input {
  Points points;
  NeighborTable table;
  PassScales scales;
  JetSet jets;     // estimated (reference)
  Points normals;  // filtered normals (reference), for the update
  JetSet updated;  // updated jets (reference), for the point filters
};

const Input& input(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Input>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  slot = std::make_unique<Input>();
  Input& in = *slot;
  std::unique_ptr<Shape> surface;
  if (!shared_data().empty())
    surface = make_mesh_surface(read_mesh(shared_data() + "/meshes/armadillo.off"));
  else
    surface = make_torus(1.0, 0.35);
  in.points = make_sampled_case(*surface, n, 0.5, 1).noisy;
  // Spatial order, as the pipeline does before any stage.
  const std::vector<Index> order = spatial_order(in.points);
  Points sorted(n);
  for (std::size_t r = 0; r < n; ++r) sorted[r] = in.points[std::size_t(order[r])];
  in.points.swap(sorted);
  in.table = build_neighbors(in.points, 25);
  in.scales.k = 25;
  in.scales.sd = tangent_sampling_distance(in.points, in.table);
  in.scales.sigma_n =
      std::max(noise_level(jet_noise_samples(in.points, in.table, {})), 0.01 * in.scales.sd);
  in.jets = estimate_jets(in.points, in.table, {}, in.scales.sd, in.scales.sigma_n);
  in.normals =
      filter_normals(in.points, in.table, in.jets, {}, in.scales, NormalFilter::Noisy).value;
  in.updated = update_jets(in.jets, in.normals);
  return in;
}

enum class Path { Reference, OpenCL };

std::unique_ptr<Backend> backend(Path p) {
  BackendOptions o;
  o.kind = p == Path::OpenCL ? BackendKind::OpenCL : BackendKind::Reference;
  return make_backend(o);
}

// A backend loaded with the input of the stage (points, table and, where the stage needs
// them, the reference path's jets / normals), so that only the stage is timed.
enum class Load { Points, Jets, Normals, Updated };

std::unique_ptr<Backend> loaded(Path p, const Input& in, Load load) {
  auto b = backend(p);
  b->set_points(in.points, in.table);
  if (load == Load::Points) return b;
  if (auto* ocl = dynamic_cast<detail::OpenCLBackend*>(b.get())) {
    ocl->set_jets(load == Load::Updated ? in.updated : in.jets);
    if (load == Load::Normals) ocl->set_filtered_normals(in.normals);
  } else {
    // The reference backend has no loader: produce the same state by its own stages.
    b->estimate_jets({}, in.scales.sd, in.scales.sigma_n);
    if (load != Load::Jets) {
      b->filter_normals({}, in.scales, NormalFilter::Noisy);
      if (load == Load::Updated) b->update_jets();
    }
  }
  return b;
}

template <class Stage>
void run_stage(benchmark::State& state, Path p, Load load, Stage stage) {
  const Input& in = input(std::size_t(state.range(0)));
  auto b = loaded(p, in, load);
  stage(*b, in);  // warm-up: first enqueue of each kernel, caches
  for (auto _ : state) stage(*b, in);
  state.SetItemsProcessed(state.iterations() * std::int64_t(in.points.size()));
  state.SetLabel(b->name());
}

void BM_Jets(benchmark::State& s, Path p) {
  run_stage(s, p, Load::Points, [](Backend& b, const Input& in) {
    b.estimate_jets({}, in.scales.sd, in.scales.sigma_n);
  });
}
void BM_NoiseSamples(benchmark::State& s, Path p) {
  run_stage(s, p, Load::Points, [](Backend& b, const Input&) {
    benchmark::DoNotOptimize(b.jet_noise_samples({}).residual.data());
  });
}
void BM_Curvature(benchmark::State& s, Path p) {
  run_stage(s, p, Load::Jets,
            [](Backend& b, const Input& in) { b.filter_curvature({}, in.scales); });
}
void BM_Normals(benchmark::State& s, Path p) {
  run_stage(s, p, Load::Jets, [](Backend& b, const Input& in) {
    b.filter_normals({}, in.scales, NormalFilter::Noisy);
  });
}
void BM_Update(benchmark::State& s, Path p) {
  run_stage(s, p, Load::Normals, [](Backend& b, const Input&) { b.update_jets(); });
}
void BM_PointsDrifting(benchmark::State& s, Path p) {
  run_stage(s, p, Load::Updated, [](Backend& b, const Input& in) {
    b.filter_points({}, in.scales, PointFilter::Drifting);
  });
}
void BM_PointsNonDrifting(benchmark::State& s, Path p) {
  run_stage(s, p, Load::Updated, [](Backend& b, const Input& in) {
    b.filter_points({}, in.scales, PointFilter::NonDrifting);
  });
}
void BM_Knn(benchmark::State& state) {
  const Input& in = input(std::size_t(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(build_neighbors(in.points, 25));
  state.SetItemsProcessed(state.iterations() * std::int64_t(in.points.size()));
}

// The whole `denoise` preset (k-NN, scales, two passes) of `cloud`, per-stage seconds as
// counters.
void run_denoise(benchmark::State& state, const Cloud& cloud, Path p) {
  BackendOptions o;
  o.kind = p == Path::OpenCL ? BackendKind::OpenCL : BackendKind::Reference;
  if (p == Path::OpenCL) {
    // Outside the timing: PoCL compiles each kernel at its first launch (this process
    // starts with an empty cache directory, see report_build_times), 1.9 s at 100k.
    Cloud c = cloud;
    denoise(c, {}, o);
  }
  Report last;
  for (auto _ : state) {
    Cloud c = cloud;
    last = denoise(c, {}, o);
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(cloud.size()));
  for (const auto& t : last.timings) state.counters[t.stage + "_s"] = t.seconds;
  state.SetLabel(last.backend);
}

// On the stage benchmarks' input (armadillo 0.5 s_d, 100k and 1M points).
void BM_Denoise(benchmark::State& state, Path p) {
  Cloud c;
  c.positions = input(std::size_t(state.range(0))).points;
  run_denoise(state, c, p);
}

// On the 362,272 merged bunny points.
void BM_DenoiseBunny(benchmark::State& state, Path p) {
  if (shared_data().empty()) {
    state.SkipWithError("../shared/data is absent");
    return;
  }
  static const Cloud merged = merge_stanford_conf(shared_data() + "/stanford-bunny/scans/bun.conf");
  run_denoise(state, merged, p);
}

// Real time is the figure; CPU time is the whole process's (PoCL's worker threads
// included), which is the fairer comparison on a machine shared with other work.
void once(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime()->MeasureProcessCPUTime();
}
void sizes(benchmark::internal::Benchmark* b) {
  once(b);
  b->Arg(100000)->Arg(1000000);
}

#define PJ_STAGE(fn)                                               \
  BENCHMARK_CAPTURE(fn, reference, Path::Reference)->Apply(sizes); \
  BENCHMARK_CAPTURE(fn, opencl, Path::OpenCL)->Apply(sizes);

PJ_STAGE(BM_Jets)
PJ_STAGE(BM_NoiseSamples)
PJ_STAGE(BM_Curvature)
PJ_STAGE(BM_Normals)
PJ_STAGE(BM_Update)
PJ_STAGE(BM_PointsDrifting)
PJ_STAGE(BM_PointsNonDrifting)
BENCHMARK(BM_Knn)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Denoise, reference, Path::Reference)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Denoise, opencl, Path::OpenCL)->Apply(sizes);
BENCHMARK_CAPTURE(BM_DenoiseBunny, reference, Path::Reference)->Apply(once);
BENCHMARK_CAPTURE(BM_DenoiseBunny, opencl, Path::OpenCL)->Apply(once);

// Kernel build time: the first build of each family in this process (cold when the PoCL
// cache directory is empty) and the same build again (served by PoCL's cache).
void report_build_times() {
  try {
    const detail::DeviceInfo info = detail::select_device("");
    auto dev = detail::DeviceContext::get(info);
    const std::string options =
        detail::kernel_options(detail::kernel_k_max(25), detail::jet_lanes(info, 0));
    for (const char* family : {"jets.cl", "filters.cl"}) {
      double seconds[2];
      for (double& s : seconds) {
        const auto t0 = std::chrono::steady_clock::now();
        detail::build_program(
            dev->context(), info.device,
            {detail::embedded_source("common.cl"), detail::embedded_source(family)}, options);
        s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      std::printf("kernel build %-10s first %.3f s, again (PoCL cache) %.3f s  [%s]\n", family,
                  seconds[0], seconds[1], info.device_name.c_str());
    }
  } catch (const std::exception& e) {
    std::printf("kernel build: no OpenCL device (%s)\n", e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  // A fresh PoCL cache makes the first build a cold one (unless the caller chose a cache).
  if (!std::getenv("POCL_CACHE_DIR")) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("pointjet-bench-pocl-" +
                      std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    std::filesystem::create_directories(dir);
    setenv("POCL_CACHE_DIR", dir.c_str(), 1);
  }
  report_build_times();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
