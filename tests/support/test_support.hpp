// Small helpers shared by the test programs: statistics and the shared data folder.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace pjtest {

// ../shared/data, or "" when it is absent (tests that need it GTEST_SKIP()).
inline std::string shared_data_dir() {
  const std::string dir = PJ_SHARED_DATA_DIR;
  return std::filesystem::is_directory(dir) ? dir : std::string();
}

// q-quantile (0..1) by nearest rank on a copy.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::size_t i = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i];
}
inline double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }
inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}
inline double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? NAN : std::sqrt(s / v.size());
}

// Prints a measured figure so that it lands in the test log (closing notes quote them).
inline void report(const std::string& what, double value) {
  std::printf("[ MEASURED ] %s = %.6g\n", what.c_str(), value);
}

}  // namespace pjtest
