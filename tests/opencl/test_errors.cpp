// Error translation: a failing OpenCL call names the call and the code; a failed build
// carries the compiler's log; bad device selectors are input errors.
#include "opencl/device_context.hpp"
#include "opencl/opencl_backend.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace pointjet;
using namespace pointjet::detail;

TEST(OpenCLErrors, FailedBuildShowsTheLog) {
  const DeviceInfo info = select_device("");
  auto dev = DeviceContext::get(info);
  const std::string broken =
      "__kernel void pj_broken(__global float* x) { x[get_global_id(0)] = undeclared_name; }\n";
  try {
    build_program(dev->context(), info.device, {embedded_source("common.cl"), broken},
                  kernel_options(kernel_k_max(25), jet_lanes(info, 0)));
    FAIL() << "expected OpenCLError";
  } catch (const OpenCLError& e) {
    EXPECT_EQ(e.call, "clBuildProgram");
    EXPECT_EQ(e.code, CL_BUILD_PROGRAM_FAILURE);
    EXPECT_NE(e.build_log.find("undeclared_name"), std::string::npos) << e.build_log;
    EXPECT_NE(std::string(e.what()).find("--- build log ---"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos);
  }
}

TEST(OpenCLErrors, EveryEmbeddedFamilyBuilds) {
  // The sources that ship: each family with common.cl, for two neighbourhood buckets and
  // every lane count of the jet kernels (a GPU gets 2: built here on PoCL too).
  auto dev = DeviceContext::get(select_device(""));
  for (const char* family : {"jets.cl", "filters.cl"})
    for (int k_max : {kernel_k_max(25), kernel_k_max(200)})
      for (int lanes : {2, 4, 8, 16})
        EXPECT_NO_THROW(dev->program(family, kernel_options(k_max, lanes)))
            << family << " k_max=" << k_max << " lanes=" << lanes;
  EXPECT_THROW(embedded_source("no_such_file.cl"), OpenCLError);
}

TEST(OpenCLErrors, CallErrorsNameCallAndCode) {
  try {
    cl_check(CL_INVALID_KERNEL_ARGS, "clEnqueueNDRangeKernel", "pj_estimate_jets");
    FAIL();
  } catch (const OpenCLError& e) {
    EXPECT_EQ(e.code, CL_INVALID_KERNEL_ARGS);
    const std::string w = e.what();
    EXPECT_NE(w.find("clEnqueueNDRangeKernel"), std::string::npos) << w;
    EXPECT_NE(w.find("-52"), std::string::npos) << w;
    EXPECT_NE(w.find("CL_INVALID_KERNEL_ARGS"), std::string::npos) << w;
    EXPECT_NE(w.find("pj_estimate_jets"), std::string::npos) << w;
  }
  EXPECT_STREQ(cl_error_name(-1001), "CL_PLATFORM_NOT_FOUND_KHR");
}

TEST(OpenCLErrors, DeviceSelectors) {
  EXPECT_NO_THROW(select_device("0:0"));
  EXPECT_NO_THROW(select_device("cpu"));
  EXPECT_THROW(select_device("7:3"), InputError);
  EXPECT_THROW(select_device("fast please"), InputError);
  // The library reads no environment variable (the CLI passes POINTJET_OPENCL_DEVICE on
  // as an option): an unknown device there changes nothing.
  setenv("POINTJET_OPENCL_DEVICE", "9:9", 1);
  EXPECT_NO_THROW(select_device(""));
  unsetenv("POINTJET_OPENCL_DEVICE");
}

TEST(OpenCLErrors, LaneCountIsAnOption) {
  for (int lanes : {2, 4, 8, 16}) {
    BackendOptions o;
    o.opencl.lanes = lanes;
    EXPECT_EQ(OpenCLBackend{o}.lanes(), lanes);
  }
  for (int lanes : {-1, 1, 3, 32}) {
    BackendOptions o;
    o.opencl.lanes = lanes;
    EXPECT_THROW(OpenCLBackend{o}, InputError) << lanes;
  }
  // 0: the device's choice, 2 to 16.
  const int chosen = OpenCLBackend{BackendOptions{}}.lanes();
  EXPECT_TRUE(chosen == 2 || chosen == 4 || chosen == 8 || chosen == 16) << chosen;
}

TEST(OpenCLErrors, StagesOutOfOrderAreInputErrors) {
  OpenCLBackend b{BackendOptions{}};
  EXPECT_THROW(b.estimate_jets({}, 1.0, 0.0), InputError);
  EXPECT_THROW(b.read_points(), InputError);
  EXPECT_NE(b.name().find("opencl"), std::string::npos);
}

TEST(OpenCLErrors, ProgressCanCancelAStage) {
  // The table is processed in chunks; the callback runs after each and can stop the work.
  Points pts;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 400; ++j) pts.emplace_back(i * 0.01, j * 0.01, 0.001 * std::sin(i + j));
  const NeighborTable table = build_neighbors(pts, 25);
  int calls = 0;
  BackendOptions o;
  o.run.progress = [&](std::string_view stage, double fraction) {
    ++calls;
    EXPECT_EQ(stage, "jets");
    EXPECT_GT(fraction, 0.0);
    return fraction < 0.5;  // stop half-way
  };
  OpenCLBackend b{o};
  b.set_points(pts, table);
  EXPECT_THROW(b.estimate_jets({}, 0.01, 0.0), Cancelled);
  EXPECT_GE(calls, 1);
  EXPECT_LT(calls, 3);  // 80,000 points in chunks of 65,536: stopped after the first
}

TEST(OpenCLErrors, BackendNamesRoundTrip) {
  for (BackendKind k : {BackendKind::Auto, BackendKind::OpenCL, BackendKind::Reference})
    EXPECT_EQ(backend_from_string(to_string(k)), k);
  EXPECT_THROW(backend_from_string("gpu-please"), InputError);
}
