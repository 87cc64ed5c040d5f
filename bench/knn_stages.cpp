// The host k-NN stages of one pass, timed alone in process CPU seconds (user + system of
// every thread, getrusage; docs/benchmarks.md §7, "Host k-NN"): the sheet-aware table of
// the robust profile, the tangent-plane spacing on it, and the plain table, on the cloud
// sorted along the Hilbert curve and in the pipeline's frame (centred, divided by the
// half extent), as PassRunner runs them. DUMP, when given, receives both tables of the
// first repeat (n, k, then the sheet table's indices and radii, then the plain table's;
// little-endian uint64, int32, uint32[n k], float[n], ...), to compare two builds' rows.
// The last column is nanoflann's double KD-tree (leaf size 16) answering the same k + 1
// nearest queries, unsorted and without the rows' rules: what pointjet's own float tree
// (src/core/float_kdtree.hpp) is measured against.
//
//   knn_stages CLOUD [THREADS [REPEATS [K [DUMP]]]]
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/neighbors.hpp>

#include "core/sheet_neighbors.hpp"

#include <sys/resource.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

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

// nanoflann's view of the points.
struct PointsAdaptor {
  const Points& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][int(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

// nanoflann: the tree and the k + 1 nearest of every point on `threads` threads; returns
// a checksum of the indices so that the work is not optimised away.
std::size_t nanoflann_knn(const Points& pts, int k, int threads) {
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                          PointsAdaptor, 3, std::uint32_t>;
  const PointsAdaptor adaptor{pts};
  Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const std::size_t n = pts.size(), q = std::size_t(k) + 1;
  std::vector<std::size_t> sums(std::size_t(std::max(1, threads)), 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t)
    pool.emplace_back([&, t] {
      std::vector<std::uint32_t> idx(q);
      std::vector<double> d2(q);
      for (std::size_t i = std::size_t(t); i < n; i += std::size_t(std::max(1, threads))) {
        const std::size_t got = tree.knnSearch(pts[i].data(), q, idx.data(), d2.data());
        for (std::size_t m = 0; m < got; ++m) sums[std::size_t(t)] += idx[m];
      }
    });
  for (std::thread& th : pool) th.join();
  std::size_t total = 0;
  for (const std::size_t v : sums) total += v;
  return total;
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
    std::printf(
        "| sheet table | tangent spacing | plain table | nanoflann, k + 1 nearest |\n"
        "|---:|---:|---:|---:|\n");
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
      t0 = cpu_seconds();
      const std::size_t checksum = nanoflann_knn(work, k, threads);
      const double t_nanoflann = cpu_seconds() - t0;
      std::printf("| %.3f | %.3f | %.3f | %.3f |\n", t_sheet, t_tangent, t_plain, t_nanoflann);
      if (checksum == 0) std::fprintf(stderr, "(empty nanoflann result)\n");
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
