// The outlier and orientation options that `outliers`, the filter commands and `merge`
// share (docs/cli.md): one place binds them to OutlierParams / OrientParams and runs them.
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/orient.hpp>
#include <pointjet/outliers.hpp>

#include <CLI/CLI.hpp>

#include <string>

namespace pointjet::cli {

struct OutlierOptions {
  std::string mode = "keep";  // keep | flag | remove
  OutlierParams params;
};
// --outliers (when `with_mode`; `outliers` names it --mode), -k is the filter's own, so
// the neighbourhood of the outlier test is --outlier-k.
void add_outlier_options(CLI::App* sub, OutlierOptions& o, const std::string& mode_flag,
                         const std::string& default_mode);
// Runs the test unless the mode is keep; flags or removes. Returns the summary line ("" for
// keep).
std::string apply_outliers(Cloud& cloud, const OutlierOptions& o, const RunOptions& run);

struct OrientOptions {
  std::string mode = "auto";  // auto | none | mst | viewpoint (see add_orient_options)
  std::string viewpoint;      // "x,y,z"
  OrientParams params;
};
void add_orient_options(CLI::App* sub, OrientOptions& o);
// Throws UsageError for a malformed --viewpoint or one given with --orient none / mst:
// called before any work, so that a typo costs nothing.
void check_orient_options(const OrientOptions& o);
// Orients cloud's normals as the options say. auto: towards --viewpoint, else towards the
// scanner positions the cloud carries (merge), else nothing. Returns the summary line
// ("" when nothing ran).
std::string apply_orientation(Cloud& cloud, const OrientOptions& o, const RunOptions& run);

}  // namespace pointjet::cli
