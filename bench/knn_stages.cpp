// The host k-NN stages of one pass, timed alone in process CPU seconds (docs/benchmarks.md
// §6, "Host k-NN"): the sheet-aware table of the robust profile, the tangent-plane
// spacing on it, and the plain table, on the cloud sorted along the Hilbert curve and in
// the pipeline's frame (centred, divided by the half extent), as PassRunner runs them.
//
//   knn_stages CLOUD [THREADS [REPEATS]]
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/neighbors.hpp>

#include "core/sheet_neighbors.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <string>

using namespace pointjet;

namespace {

double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: knn_stages CLOUD [THREADS [REPEATS]]\n");
    return 2;
  }
  try {
    const int threads = argc > 2 ? std::stoi(argv[2]) : 2;
    const int repeats = argc > 3 ? std::max(1, std::stoi(argv[3])) : 1;
    const Points input = read_cloud(argv[1]).positions;
    if (input.empty()) throw InputError("the cloud is empty");
    const std::vector<Index> order = spatial_order(input);
    Vec3 lo = input[0], hi = input[0];
    for (const Vec3& p : input) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Vec3 centre = 0.5 * lo + 0.5 * hi;
    const double scale = std::max((0.5 * hi - 0.5 * lo).maxCoeff(), 1e-300);
    Points work(input.size());
    for (std::size_t r = 0; r < work.size(); ++r)
      work[r] = (input[std::size_t(order[r])] - centre) / scale;

    std::printf("%zu points, k = 25, sheet separation 3, %d threads; process CPU seconds\n",
                work.size(), threads);
    std::printf("| sheet table | tangent spacing | plain table |\n|---:|---:|---:|\n");
    for (int rep = 0; rep < repeats; ++rep) {
      double t0 = cpu_seconds();
      const detail::SheetNeighbors sheet =
          detail::build_sheet_neighbors(work, 25, 3.0, threads, {}, true);
      const double t_sheet = cpu_seconds() - t0;
      t0 = cpu_seconds();
      const double sd = tangent_sampling_distance(work, sheet.table, threads);
      const double t_tangent = cpu_seconds() - t0;
      t0 = cpu_seconds();
      const NeighborTable plain = build_neighbors(work, 25, threads, {}, true);
      const double t_plain = cpu_seconds() - t0;
      std::printf("| %.3f | %.3f | %.3f |\n", t_sheet, t_tangent, t_plain);
      if (rep == 0)
        std::fprintf(stderr, "separated %zu, tangent s_d %.17g, 3D s_d %.17g\n", sheet.separated,
                     sd, plain.spacing);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "knn_stages: %s\n", e.what());
    return 1;
  }
  return 0;
}
