// `info`: what a file holds: points, properties, bounding box, sampling distance.
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/params.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

namespace pointjet::cli {

namespace {
struct InfoOptions {
  std::string input;
  NeighborParams neighbors;
  int threads = 0;
};

std::string property_list(const Cloud& c) {
  std::string s = "x y z";
  if (c.has_normals()) s += ", nx ny nz";
  if (!c.k1.empty()) s += ", k1";
  if (!c.k2.empty()) s += c.k1.empty() ? ", k2" : " k2";
  if (!c.d1.empty()) s += ", d1x d1y d1z";
  if (!c.quality.empty()) s += ", quality";
  for (const ExtraProperty& e : c.extras) s += ", " + e.name + " (" + e.type + ")";
  return s;
}

// The format as detected from the file's first bytes (what the reader goes by).
std::string detected_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return to_string(detect_file_format(head));
}

// Faces, when the file is a mesh (OFF, or PLY with a face element); 0 otherwise.
std::size_t face_count(const std::string& path) {
  const FileFormat f = file_format_from_path(path);
  if (f != FileFormat::Off && f != FileFormat::Ply) return 0;
  try {
    return read_mesh(path).faces.size();
  } catch (const InputError&) {
    return 0;  // a cloud without faces
  }
}

int run_info(const InfoOptions& o, const GlobalOptions& global) {
  ProgressLine progress(global.quiet);
  progress.step("reading " + o.input);
  Cloud cloud = load_cloud(o.input);
  const std::size_t faces = face_count(o.input);
  throw_if_interrupted();

  std::printf("%s\n", o.input.c_str());
  std::printf("  format         %s\n", detected_format(o.input).c_str());
  std::printf("  points         %zu\n", cloud.size());
  if (faces) std::printf("  faces          %zu\n", faces);
  std::printf("  properties     %s\n", property_list(cloud).c_str());

  const std::size_t non_finite = drop_non_finite(cloud.positions);
  if (non_finite) std::printf("  non-finite     %zu points (ignored below)\n", non_finite);
  if (cloud.empty()) {
    progress.finish();
    return kExitOk;
  }
  Vec3 lo = cloud.positions[0], hi = lo;
  for (const Vec3& p : cloud.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int k = o.neighbors.k;
  double sd = NAN, tangent_sd = NAN;
  if (cloud.size() >= std::size_t(k)) {
    // Measured centred and in units of the largest half extent, then scaled back: squared
    // distances of coordinates near 1e155 overflow, and the table's radii are float.
    const Vec3 centre = 0.5 * lo + 0.5 * hi;
    double scale = (0.5 * hi - 0.5 * lo).maxCoeff();
    if (!(scale > 0) || !std::isfinite(scale)) scale = 1;
    Points unit(cloud.size());
    for (std::size_t i = 0; i < unit.size(); ++i) unit[i] = (cloud.positions[i] - centre) / scale;
    const NeighborTable table = build_neighbors(unit, k, o.threads, progress.callback());
    progress.step("sampling distance");
    sd = sampling_distance(table) * scale;
    tangent_sd = tangent_sampling_distance(unit, table, o.threads) * scale;
  }
  progress.finish();
  std::printf("  bbox min       %.6g %.6g %.6g\n", lo.x(), lo.y(), lo.z());
  std::printf("  bbox max       %.6g %.6g %.6g\n", hi.x(), hi.y(), hi.z());
  std::printf("  bbox diagonal  %.6g\n", 2.0 * (0.5 * hi - 0.5 * lo).stableNorm());
  if (std::isfinite(sd)) {
    std::printf(
        "  s_d            %.6g (3D: mean distance to the 6 nearest others; docs/method.md section "
        "2)\n",
        sd);
    std::printf("  s_d tangent    %.6g (in the tangent plane, median; barely grows with noise)\n",
                tangent_sd);
  } else {
    std::printf("  s_d            n/a (fewer than k = %d points)\n", k);
  }
  return kExitOk;
}
}  // namespace

void register_info_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* sub = app.add_subcommand(
      "info", "Show what a file holds: point and face counts, properties, bounding box, s_d");
  sub->add_option("input", o->input, "Point cloud or mesh (.ply, .xyz, .off, .pcd, .las)")
      ->required();
  sub->add_option("-k,--neighbors", o->neighbors.k, "Neighbourhood size for s_d")
      ->check(CLI::Range(7, 1000));
  sub->add_option("--threads", o->threads, "Threads of the k-NN (0 = all cores)")
      ->check(non_negative());
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_info(*o, global); });
}

}  // namespace pointjet::cli
