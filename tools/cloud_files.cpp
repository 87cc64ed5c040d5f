#include "cloud_files.hpp"

#include <pointjet/io.hpp>

namespace pointjet::cli {

void add_output_options(CLI::App* sub, OutputOptions& options) {
  sub->add_flag("--ascii", options.ascii, "Write PLY/PCD as text (default: binary little endian)")
      ->group("Output");
  sub->add_flag("--directions", options.directions,
                "Also write the principal direction of k1 (d1x d1y d1z)")
      ->group("Output");
  sub->add_option("--precision", options.precision,
                  "Scalar type of written fields: auto (PLY double, PCD float), float, double")
      ->check(CLI::IsMember({"auto", "float", "double"}))
      ->group("Output");
}

Cloud load_cloud(const std::string& path) { return read_cloud(path); }

void save_cloud(const Cloud& cloud, const std::string& path, const OutputOptions& options,
                const std::vector<std::string>& inputs) {
  WriteOptions w;
  w.format = file_format_from_path(path);
  w.ply_encoding = options.ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian;
  w.pcd_encoding = options.ascii ? PcdEncoding::Ascii : PcdEncoding::Binary;
  w.precision = options.precision == "float"    ? Precision::Float
                : options.precision == "double" ? Precision::Double
                                                : Precision::Auto;
  w.principal_directions = options.directions;
  w.protected_paths = inputs;
  write_cloud(cloud, path, w);
}

}  // namespace pointjet::cli
