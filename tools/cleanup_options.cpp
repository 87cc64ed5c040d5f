// Binds the outlier and orientation options and runs them (cleanup_options.hpp).
#include "cleanup_options.hpp"

#include "cli_support.hpp"

#include <pointjet/errors.hpp>

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pointjet::cli {

void add_outlier_options(CLI::App* sub, OutlierOptions& o, const std::string& mode_flag,
                         const std::string& default_mode) {
  const char* group = "Outliers";
  o.mode = default_mode;
  if (mode_flag == "--mode")
    sub->add_option("--mode", o.mode, "flag: write `outlier` (0/1) and `outlier_score`; remove")
        ->check(CLI::IsMember({"flag", "remove"}))
        ->group(group);
  else
    sub->add_option(mode_flag, o.mode,
                    "Outliers of the input, before filtering: keep (no test); flag: write "
                    "`outlier` (0/1) and `outlier_score`; remove them and say how many went")
        ->check(CLI::IsMember({"keep", "flag", "remove"}))
        ->group(group);
  sub->add_option("--outlier-k", o.params.k, "Neighbourhood of the outlier test")
      ->check(CLI::Range(7, 1000))
      ->group(group);
  sub->add_option("--outlier-distance", o.params.distance_threshold,
                  "Outlier beyond this median distance to the neighbours' jets, in noise levels "
                  "sigma_n (at least --outlier-noise-floor s_d)")
      ->check(positive())
      ->group(group);
  sub->add_option("--outlier-spacing", o.params.spacing_threshold,
                  "Outlier beyond this mean distance to the 6 nearest others, in s_d")
      ->check(positive())
      ->group(group);
  sub->add_option("--outlier-noise-floor", o.params.noise_floor,
                  "The smallest distance unit of --outlier-distance, in s_d")
      ->check(positive())
      ->group(group);
}

std::string apply_outliers(Cloud& cloud, const OutlierOptions& o, const RunOptions& run) {
  if (o.mode == "keep") return {};
  const OutlierResult r = detect_outliers(cloud.positions, o.params, run);
  const std::size_t n = cloud.size();
  const double share = 100.0 * double(r.outliers) / double(n);
  if (o.mode == "remove") {
    remove_masked(cloud, r.mask);
    return format("%zu of %zu points (%.3g%%) removed (sigma_n / s_d %.3g)", r.outliers, n, share,
                  r.sigma_n / r.sd);
  }
  flag_outliers(cloud, r);
  return format("%zu of %zu points (%.3g%%) flagged in `outlier` (sigma_n / s_d %.3g)", r.outliers,
                n, share, r.sigma_n / r.sd);
}

void add_orient_options(CLI::App* sub, OrientOptions& o) {
  const char* group = "Orientation";
  sub->add_option("--orient", o.mode,
                  "Normal orientation: auto (towards --viewpoint or the scanner positions a "
                  "merged cloud carries, else none); none (each normal as its jet has it); "
                  "mst (propagated over a minimum spanning tree, each component outwards); "
                  "viewpoint")
      ->check(CLI::IsMember({"auto", "none", "mst", "viewpoint"}))
      ->group(group);
  sub->add_option("--viewpoint", o.viewpoint,
                  "x,y,z: orient the normals towards this point (the scanner)")
      ->group(group);
  sub->add_option("--orient-k", o.params.k, "Neighbours per point in the orientation tree")
      ->check(CLI::Range(2, 1000))
      ->group(group);
  sub->add_option("--orient-offset", o.params.offset_weight,
                  "Weight of an edge's offset from the tangent planes in the orientation tree "
                  "(crossing thin walls late)")
      ->check(non_negative())
      ->group(group);
  sub->add_option("--orient-curvature", o.params.curvature_weight,
                  "Weight of the jets' curvature in the tree's edges (crossing creases late)")
      ->check(non_negative())
      ->group(group);
}

namespace {

Vec3 parse_viewpoint(const std::string& s) {
  std::istringstream in(s);
  Vec3 v;
  char c1 = 0, c2 = 0;
  std::string rest;
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || (in >> rest) ||
      !v.allFinite())
    throw UsageError("--viewpoint: expected three finite numbers x,y,z, got '" + s + "'");
  return v;
}

}  // namespace

void check_orient_options(const OrientOptions& o) {
  if (!o.viewpoint.empty() && o.mode != "viewpoint" && o.mode != "auto")
    throw UsageError("--viewpoint goes with --orient viewpoint or auto, not " + o.mode);
  if (!o.viewpoint.empty()) parse_viewpoint(o.viewpoint);
}

std::string apply_orientation(Cloud& cloud, const OrientOptions& o, const RunOptions& run) {
  check_orient_options(o);
  const std::string& mode = o.mode;
  if (mode == "none") return {};
  if (!cloud.has_normals()) {
    if (mode == "auto") return {};
    throw InputError("--orient " + mode + ": the cloud has no normals");
  }
  Points scanners;
  if (mode == "auto" || mode == "viewpoint") {
    if (o.viewpoint.empty()) {
      scanners = scanner_positions(cloud);
      if (scanners.empty()) {
        if (mode == "auto") return {};
        throw UsageError(
            "--orient viewpoint needs --viewpoint x,y,z or a cloud with scanner positions "
            "(scanner_x scanner_y scanner_z, as merge writes them)");
      }
    }
    const OrientReport r = o.viewpoint.empty()
                               ? orient_normals_towards(cloud, scanners)
                               : orient_normals_towards(cloud, parse_viewpoint(o.viewpoint));
    return format("towards %s, %zu normals flipped",
                  o.viewpoint.empty() ? "each point's scanner" : o.viewpoint.c_str(), r.flipped);
  }
  const OrientReport r = orient_normals_mst(cloud, o.params, run);
  return format("minimum spanning tree, %zu components, %zu normals flipped", r.components,
                r.flipped);
}

}  // namespace pointjet::cli
