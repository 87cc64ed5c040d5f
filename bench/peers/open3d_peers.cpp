// Open3D peers: the filtering runs in bench/peers/open3d_peers.py (Open3D has no C++
// package on Debian; its pip wheel is the supported install), files carry the clouds.
#include <pointjet/cloud.hpp>
#include <pointjet/io.hpp>

#include "peer_methods.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace peers {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs a shell command, returns its exit status (-1 when it did not exit normally) and
// its stdout + stderr.
int run(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
    output.append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string last_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  const auto at = s.rfind('\n');
  return at == std::string::npos ? s : s.substr(at + 1);
}

std::vector<NamedResult> failure(const std::string& why) {
  NamedResult r;
  r.name = "o3d";
  r.result.note = "failed: " + why;
  return {r};
}

}  // namespace

std::string open3d_unavailable(const std::string& python) {
  std::string output;
  const int rc = run(quoted(python) + " -c 'import open3d'", output);
  if (rc == 0) return "";
  return python + " cannot import open3d (" + last_line(output) +
         "); install it with scripts/install-peers.sh";
}

std::vector<NamedResult> open3d_smooth(const pointjet::Points& input, double sd, double sigma,
                                       const std::string& python) {
  namespace fs = std::filesystem;
  std::string dir_template = (fs::temp_directory_path() / "pointjet-o3d-XXXXXX").string();
  if (!mkdtemp(dir_template.data())) return failure("cannot make a temporary folder");
  const fs::path dir = dir_template;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};

  pointjet::Cloud cloud;
  cloud.positions = input;
  const std::string in_path = (dir / "input.ply").string();
  pointjet::write_cloud(cloud, in_path);
  char numbers[96];
  std::snprintf(numbers, sizeof numbers, " --sd %.17g --sigma %.17g", sd, sigma);
  std::string output;
  const int rc = run(quoted(python) + " " + quoted(PJ_OPEN3D_SCRIPT) + " " + quoted(in_path) + " " +
                         quoted((dir / "out").string()) + numbers,
                     output);
  if (rc != 0)
    return failure("open3d_peers.py exit status " + std::to_string(rc) + ": " + last_line(output));

  std::ifstream rows(dir / "out" / "rows.tsv");
  if (!rows) return failure("open3d_peers.py wrote no rows.tsv");
  std::vector<NamedResult> out;
  for (std::string line; std::getline(rows, line);) {
    std::istringstream fields(line);
    NamedResult r;
    std::string seconds;
    if (!std::getline(fields, r.name, '\t') || !std::getline(fields, seconds, '\t'))
      return failure("malformed rows.tsv line: " + line);
    std::getline(fields, r.result.note);
    r.result.seconds = std::stod(seconds);
    pointjet::Cloud result = pointjet::read_cloud((dir / "out" / (r.name + ".ply")).string());
    r.result.points = std::move(result.positions);
    r.result.normals = std::move(result.normals);
    out.push_back(std::move(r));
  }
  if (out.empty()) return failure("open3d_peers.py wrote no rows");
  return out;
}

}  // namespace peers
