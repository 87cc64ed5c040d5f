// `merge`: the scans of a Stanford .conf file, posed into one frame, as one cloud.
#include "cli_support.hpp"
#include "cloud_files.hpp"
#include "commands.hpp"

#include <pointjet/io.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace pointjet::cli {

namespace {
struct MergeOptions {
  std::string conf, output;
  bool scanners = true;
  OutputOptions write;
};

// Where each scan's scanner looked from, in the merged frame: the posed point of the
// scan's own frame 1 unit along its +z axis (the range scans of the Stanford repository
// look down their -z axis; docs/outliers.md, "Orientation"). One position per point,
// as extras scanner_x scanner_y scanner_z, so that a later filter can orient its normals
// (orient.hpp scanner_positions, --orient auto).
void add_scanner_positions(Cloud& cloud, const std::vector<StanfordScan>& scans,
                           const std::filesystem::path& folder) {
  std::vector<double> c[3];
  for (const StanfordScan& scan : scans) {
    const std::size_t count = read_cloud((folder / scan.file).string()).size();
    const Vec3 eye = apply_pose(scan, Vec3(0, 0, 1));
    for (int a = 0; a < 3; ++a) c[a].insert(c[a].end(), count, eye[a]);
  }
  if (c[0].size() != cloud.size()) return;  // cannot happen: the same files, read again
  const char* names[3] = {"scanner_x", "scanner_y", "scanner_z"};
  for (int a = 0; a < 3; ++a) cloud.extras.push_back({names[a], "float", std::move(c[a])});
}

int run_merge(const MergeOptions& o, const GlobalOptions& global) {
  refuse_overwrite(o.conf, o.output);
  check_output_path(o.output);
  ProgressLine progress(global.quiet);
  progress.step("reading " + o.conf);
  const auto t0 = std::chrono::steady_clock::now();
  // The .conf and every scan it names are inputs: none may be overwritten.
  const auto scans = read_stanford_conf(o.conf);
  std::vector<std::string> inputs = {o.conf};
  const std::filesystem::path folder = std::filesystem::path(o.conf).parent_path();
  for (const StanfordScan& scan : scans) {
    inputs.push_back((folder / scan.file).string());
    refuse_overwrite(inputs.back(), o.output);
  }
  Cloud cloud = merge_stanford_conf(o.conf);
  if (o.scanners) add_scanner_positions(cloud, scans, folder);
  const double read_s = seconds_since(t0);
  throw_if_interrupted();
  progress.step("writing " + o.output);
  const auto t1 = std::chrono::steady_clock::now();
  save_cloud(cloud, o.output, o.write, inputs);
  const double write_s = seconds_since(t1);
  progress.finish();
  std::printf("merge: %zu scans, %zu points -> %s\n", scans.size(), cloud.size(), o.output.c_str());
  std::printf("  time           read + pose %.3g s, write %.3g s\n", read_s, write_s);
  return kExitOk;
}
}  // namespace

void register_merge_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* sub = app.add_subcommand(
      "merge",
      "Merge the range scans of a Stanford .conf file (bmesh FILE tx ty tz qx qy qz qw) into "
      "one cloud, each scan posed as p' = R(q)^T p + t (the convention that puts the bunny "
      "scans on bun_zipper.ply)");
  sub->add_option("conf", o->conf, "The .conf file; scan paths are relative to its folder")
      ->required();
  sub->add_option("-o,--output", o->output, "Output point cloud")->required();
  sub->add_option("--scanners", o->scanners,
                  "Write each point's scanner position (scanner_x scanner_y scanner_z), which "
                  "the filters' --orient auto turns the normals towards")
      ->default_str("true");
  add_output_options(sub, o->write);
  add_quiet_flag(sub, global);
  registry.add(sub, [o, &global] { return run_merge(*o, global); });
}

}  // namespace pointjet::cli
