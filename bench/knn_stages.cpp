// The host k-NN stages of one pass, timed alone in process CPU seconds (user + system of
// every thread, getrusage; docs/benchmarks.md §7, "Host k-NN"): the sheet-aware table of
// the robust profile, the tangent-plane spacing on it, and the plain table, on the cloud
// sorted along the Hilbert curve and in the pipeline's frame (centred, divided by the
// half extent), as PassRunner runs them. DUMP, when given, receives both tables of the
// first repeat (n, k, then the sheet table's indices and radii, then the plain table's;
// little-endian uint64, int32, uint32[n k], float[n], ...), to compare two builds' rows.
//
//   knn_stages CLOUD [THREADS [REPEATS [K [DUMP]]]]
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/neighbors.hpp>

#include "core/sheet_neighbors.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>

using namespace pointjet;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void dump(const std::string& path, const NeighborTable& sheet, const NeighborTable& plain) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw InputError("cannot write " + path);
  const std::uint64_t n = sheet.n;
  const std::int32_t k = sheet.k;
  bool ok = std::fwrite(&n, sizeof n, 1, f) == 1 && std::fwrite(&k, sizeof k, 1, f) == 1;
  for (const NeighborTable* t : {&sheet, &plain}) {
    ok = ok && std::fwrite(t->index.data(), sizeof(Index), t->index.size(), f) == t->index.size();
    ok =
        ok && std::fwrite(t->radius.data(), sizeof(float), t->radius.size(), f) == t->radius.size();
  }
  if (std::fclose(f) != 0 || !ok) throw InputError("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: knn_stages CLOUD [THREADS [REPEATS [K [DUMP]]]]\n");
    return 2;
  }
  try {
    const int threads = argc > 2 ? std::stoi(argv[2]) : 2;
    const int repeats = argc > 3 ? std::max(1, std::stoi(argv[3])) : 1;
    const int k = argc > 4 ? std::stoi(argv[4]) : 25;
    const std::string dump_path = argc > 5 ? argv[5] : "";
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

    std::printf("%zu points, k = %d, sheet separation 3, %d threads; process CPU seconds\n",
                work.size(), k, threads);
    std::printf("| sheet table | tangent spacing | plain table |\n|---:|---:|---:|\n");
    for (int rep = 0; rep < repeats; ++rep) {
      double t0 = cpu_seconds();
      const detail::SheetNeighbors sheet =
          detail::build_sheet_neighbors(work, k, 3.0, threads, {}, true);
      const double t_sheet = cpu_seconds() - t0;
      t0 = cpu_seconds();
      const double sd = tangent_sampling_distance(work, sheet.table, threads);
      const double t_tangent = cpu_seconds() - t0;
      t0 = cpu_seconds();
      const NeighborTable plain = build_neighbors(work, k, threads, {}, true);
      const double t_plain = cpu_seconds() - t0;
      std::printf("| %.3f | %.3f | %.3f |\n", t_sheet, t_tangent, t_plain);
      std::fflush(stdout);
      if (rep == 0) {
        std::fprintf(stderr, "separated %zu, tangent s_d %.17g, 3D s_d %.17g\n", sheet.separated,
                     sd, plain.spacing);
        if (!dump_path.empty()) dump(dump_path, sheet.table, plain);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "knn_stages: %s\n", e.what());
    return 1;
  }
  return 0;
}
