// Helpers for the io tests: temporary folders, file contents, small clouds.
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/errors.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace iotest {

// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("pointjet_io_" + std::string(info ? info->name() : "x") + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }
  // Names of everything in the folder.
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(path_))
      out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::string& data) {
  std::ofstream out(path, std::ios::binary);
  out << data;
}

// n points with every field set to values that are not round in decimal.
inline pointjet::Cloud full_cloud(std::size_t n, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  pointjet::Cloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(u(rng), u(rng), u(rng) * 1e3);
    c.normals.push_back(pointjet::Vec3(u(rng), u(rng), u(rng)).normalized());
    c.k1.push_back(u(rng) * 50);
    c.k2.push_back(u(rng) * 5);
    c.quality.push_back(0.5 + 0.5 * u(rng));
    c.d1.push_back(pointjet::Vec3(u(rng), u(rng), u(rng)).normalized());
  }
  return c;
}

// Runs f, expects InputError, returns its message ("" when none was thrown).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const pointjet::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace iotest
