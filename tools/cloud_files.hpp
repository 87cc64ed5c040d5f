// Reading and writing clouds for the commands: a thin layer over pointjet/io.hpp that
// adds the output options every writing command shares.
#pragma once
#include <pointjet/cloud.hpp>

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace pointjet::cli {

// How a command writes its output cloud.
struct OutputOptions {
  bool ascii = false;              // PLY/PCD: ascii instead of binary
  bool directions = false;         // PLY: also write the principal direction d1x d1y d1z
  std::string precision = "auto";  // auto | float | double
};
void add_output_options(CLI::App* sub, OutputOptions& options);

// Reads any supported format (by extension); throws InputError naming the file.
Cloud load_cloud(const std::string& path);
// Writes atomically (temp file + rename): on failure nothing is left under `path`.
// The format follows the extension; `inputs` are never overwritten (InputError).
void save_cloud(const Cloud& cloud, const std::string& path, const OutputOptions& options,
                const std::vector<std::string>& inputs = {});

}  // namespace pointjet::cli
