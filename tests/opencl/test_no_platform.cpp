// A machine without an OpenCL platform (simulated by an empty ICD vendors directory, set
// before any OpenCL call in this process): `auto` falls back to the reference path and
// says why; `opencl` fails with an error that names the call and the code.
#include <pointjet/backend.hpp>
#include <pointjet/errors.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

// Runs before main(), hence before the first OpenCL call of this test program.
const bool kNoVendors = [] {
  const auto dir = std::filesystem::temp_directory_path() / "pointjet-empty-icd-vendors";
  std::filesystem::create_directories(dir);
  for (const auto& e : std::filesystem::directory_iterator(dir)) std::filesystem::remove_all(e);
  setenv("OCL_ICD_VENDORS", dir.c_str(), 1);
  return true;
}();

}  // namespace

using namespace pointjet;

TEST(NoOpenCLPlatform, OpenCLBackendFailsWithClearError) {
  ASSERT_TRUE(kNoVendors);
  BackendOptions o;
  o.kind = BackendKind::OpenCL;
  try {
    make_backend(o);
    FAIL() << "expected OpenCLError";
  } catch (const OpenCLError& e) {
    EXPECT_EQ(e.call, "clGetPlatformIDs");
    EXPECT_EQ(e.code, -1001);
    EXPECT_NE(std::string(e.what()).find("no OpenCL platform"), std::string::npos) << e.what();
  }
}

TEST(NoOpenCLPlatform, AutoFallsBackToReferenceAndSaysWhy) {
  const SelectedBackend selected = select_backend(BackendOptions{});
  ASSERT_TRUE(selected.backend);
  const std::string& note = selected.note;
  EXPECT_NE(selected.backend->name().find("reference"), std::string::npos)
      << selected.backend->name();
  EXPECT_NE(note.find("-1001"), std::string::npos) << note;
  EXPECT_NE(note.find("reference"), std::string::npos) << note;
}

TEST(NoOpenCLPlatform, PresetsStillRunOnAuto) {
  // The whole preset runs (on the reference path) and the report names the fallback.
  Cloud cloud;
  cloud.positions = make_sphere(1.0)->sample(5000, 3).points;
  const Report r = compute_jets(cloud);
  EXPECT_NE(r.backend.find("reference"), std::string::npos) << r.backend;
  EXPECT_NE(r.backend.find("OpenCL unavailable"), std::string::npos) << r.backend;
  ASSERT_EQ(cloud.normals.size(), cloud.positions.size());
  // And the answer is a real one: the mean curvature on the unit sphere is 1 in magnitude.
  std::vector<double> h;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    h.push_back(std::abs(0.5 * (cloud.k1[i] + cloud.k2[i])));
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  EXPECT_NEAR(h[h.size() / 2], 1.0, 0.1);
}
