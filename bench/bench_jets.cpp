// k-NN and reference jets (paper and robust) at 100k and 1M points, 2 threads.
// Items are points: items_per_second = points (or jets) per second.
//   build-*/bench/bench_jets --benchmark_filter=1000000
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/shapes.hpp>

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

using namespace pointjet;

namespace {

constexpr int kK = 25;
constexpr int kThreads = 2;

// A unit sphere sampled uniformly (random order, as a scan file would be), noise 0.2 s_d;
// built once per size and shared by the benchmarks.
struct Input {
  Points points;
  NeighborTable table;
  double sd = 0, sigma_n = 0;
};

const Input& input(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Input>> cache;
  auto& slot = cache[n];
  if (!slot) {
    slot = std::make_unique<Input>();
    slot->points = make_sphere(1.0)->sample(n, 1).points;
    const double sd_clean = sampling_distance(build_neighbors(slot->points, kK, kThreads));
    add_gaussian_noise(slot->points, 0.2 * sd_clean, 2);
    slot->table = build_neighbors(slot->points, kK, kThreads);
    slot->sd = tangent_sampling_distance(slot->points, slot->table, kThreads);
    RunOptions run;
    run.threads = kThreads;
    slot->sigma_n = noise_level(jet_noise_samples(slot->points, slot->table, JetParams{}, run));
  }
  return *slot;
}

void BM_Knn(benchmark::State& state) {
  const Input& in = input(std::size_t(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(build_neighbors(in.points, kK, kThreads).index.data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_Jets(benchmark::State& state, Profile profile) {
  const Input& in = input(std::size_t(state.range(0)));
  JetParams params;
  params.profile = profile;
  RunOptions run;
  run.threads = kThreads;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        estimate_jets(in.points, in.table, params, in.sd, in.sigma_n, run).jets.data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_NoiseSamples(benchmark::State& state) {
  const Input& in = input(std::size_t(state.range(0)));
  RunOptions run;
  run.threads = kThreads;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        jet_noise_samples(in.points, in.table, JetParams{}, run).residual.data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
}

}  // namespace

BENCHMARK(BM_Knn)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Jets, paper, Profile::Paper)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Jets, robust, Profile::Robust)->Apply(sizes);
BENCHMARK(BM_NoiseSamples)->Apply(sizes);

BENCHMARK_MAIN();
