// The binary cache of compiled programs (include/pointjet/kernel_cache.hpp): a program
// loaded from a file gives the same bits as one built from source, a warm cache builds
// nothing, and a corrupt, truncated, foreign or refused file falls back to the source,
// said once in the log.
#include "opencl/device_context.hpp"
#include "opencl/opencl_backend.hpp"
#include "opencl/program_cache.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/kernel_cache.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

using namespace pointjet;
using namespace pointjet::detail;
namespace fs = std::filesystem;

namespace {

class ProgramCache : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      context_ = DeviceContext::get(select_device(""));
    } catch (const OpenCLError& e) {
      GTEST_SKIP() << "no OpenCL device: " << e.what();
    }
    root_ = fs::temp_directory_path() /
            ("pointjet-program-cache-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    messages_.clear();
    set_kernel_cache_log([this](const std::string& m) { messages_.push_back(m); });
  }
  void TearDown() override {
    set_kernel_cache_log(nullptr);
    unsetenv("POINTJET_KERNEL_CACHE");
    release_opencl_caches();
    if (!root_.empty()) fs::remove_all(root_);
  }

  // Programs are made from `dir` (a folder of binaries) after dropping every program this
  // process holds, so that the next backend makes its programs again.
  void use_cache(const fs::path& dir) {
    fs::create_directories(dir);
    setenv("POINTJET_KERNEL_CACHE", dir.c_str(), 1);
    release_opencl_caches();
  }

  // A small noisy sphere denoised by a new backend: the positions and normals, as bits.
  std::vector<double> denoise_bits() {
    Cloud cloud;
    cloud.positions = make_sphere(1.0)->sample(1500, 3).points;
    add_gaussian_noise(cloud.positions, 0.02, 4);
    OpenCLBackend backend{BackendOptions{}};
    DenoiseParams params;
    params.neighbors.k = 20;
    denoise(cloud, params, backend);
    std::vector<double> out;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        out.push_back(cloud.positions[i][c]);
        out.push_back(cloud.normals[i][c]);
      }
    return out;
  }

  // Cache files written into `dir` (program_files: the binaries of the programs made so far).
  static void write_files(const fs::path& dir,
                          const std::vector<DeviceContext::ProgramFile>& files) {
    fs::create_directories(dir);
    for (const auto& f : files) std::ofstream(dir / f.name, std::ios::binary) << f.contents;
  }

  bool logged(const std::string& part) const {
    for (const auto& m : messages_)
      if (m.find(part) != std::string::npos) return true;
    return false;
  }

  std::shared_ptr<DeviceContext> context_;
  fs::path root_;
  std::vector<std::string> messages_;
};

TEST_F(ProgramCache, BinariesGiveTheSourceBuildsBitsAndAWarmCacheBuildsNothing) {
  use_cache(root_ / "empty");
  int builds = context_->builds();
  const std::vector<double> from_source = denoise_bits();
  EXPECT_EQ(context_->builds(), builds + 2);  // jets.cl and filters.cl
  const auto files = context_->program_files();
  ASSERT_EQ(files.size(), 2u);
  write_files(root_ / "warm", files);

  use_cache(root_ / "warm");
  builds = context_->builds();
  const int loads = context_->binary_loads();
  const std::vector<double> from_binary = denoise_bits();
  EXPECT_EQ(context_->builds(), builds) << "a warm cache built a program from source";
  EXPECT_EQ(context_->binary_loads(), loads + 2);
  EXPECT_TRUE(logged("jets.cl loaded from"));
  ASSERT_EQ(from_binary.size(), from_source.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < from_source.size(); ++i) differ += from_binary[i] != from_source[i];
  EXPECT_EQ(differ, 0u) << "values that differ between the binary and the source programs";

  // A folder with only another build's file (a stale driver, other options): from source,
  // and -v says why.
  const fs::path stale = root_ / "stale";
  fs::create_directories(stale);
  std::ofstream(stale / "jets-0000000000000000.pjbin", std::ios::binary) << files[0].contents;
  use_cache(stale);
  builds = context_->builds();
  EXPECT_EQ(denoise_bits(), from_source);
  EXPECT_EQ(context_->builds(), builds + 2);
  EXPECT_TRUE(logged("holds no jets.cl binary for this device")) << messages_.back();

  // Reading switched off (pointjet kernels --build): the source again, whatever is there.
  set_kernel_cache_reading(false);
  release_opencl_caches();
  builds = context_->builds();
  denoise_bits();
  set_kernel_cache_reading(true);
  EXPECT_EQ(context_->builds(), builds + 2);
}

TEST_F(ProgramCache, ABadFileFallsBackToTheSourceAndSaysSoOnce) {
  use_cache(root_ / "empty");
  const std::vector<double> from_source = denoise_bits();
  const auto files = context_->program_files();
  const auto jets =
      std::find_if(files.begin(), files.end(), [](const auto& f) { return f.family == "jets.cl"; });
  ASSERT_NE(jets, files.end());
  const std::string good = jets->contents;
  // The header: three lines (magic, identity, size and hash); the binary follows.
  const std::size_t line1 = good.find('\n'), line2 = good.find('\n', line1 + 1);
  const std::size_t header = good.find('\n', line2 + 1) + 1;
  const std::string identity = good.substr(line1 + 1, line2 - line1 - 1);
  ASSERT_GT(good.size(), header + 1000);

  struct Bad {
    std::string what, contents, said;
  };
  std::string flipped = good;
  flipped[header + (good.size() - header) / 2] ^= 0x5a;  // a byte of the binary
  std::string foreign = good;
  foreign.replace(foreign.find("device="), 7, "device=X");
  // A file that passes every check of ours: the runtime itself must refuse the binary.
  const std::string garbage_binary(4096, '\x7f');
  const std::vector<Bad> bad = {
      {"flipped byte", flipped, "checksum mismatch"},
      {"truncated", good.substr(0, good.size() - 1000), "truncated"},
      {"header only", good.substr(0, header - 5), "truncated header"},
      {"foreign", foreign, "built for another device"},
      {"not ours", "hello\n", "not a pointjet program binary"},
      {"refused", encode_program_file(identity, garbage_binary), "the runtime refused it"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.what);
    const fs::path dir = root_ / ("bad-" + std::to_string(&b - bad.data()));
    write_files(dir, files);
    std::ofstream(dir / jets->name, std::ios::binary | std::ios::trunc) << b.contents;
    for (int run = 0; run < 2; ++run) {
      use_cache(dir);
      messages_.clear();
      const int builds = context_->builds(), loads = context_->binary_loads();
      EXPECT_EQ(denoise_bits(), from_source);
      EXPECT_EQ(context_->builds(), builds + 1);       // jets.cl from source
      EXPECT_EQ(context_->binary_loads(), loads + 1);  // filters.cl from its good file
      // Said once per process: the second run is silent about it.
      EXPECT_EQ(logged(b.said), run == 0) << (messages_.empty() ? "" : messages_.front());
    }
  }
}

TEST_F(ProgramCache, IdentityFileNameAndFormat) {
  const std::vector<std::string> sources = {"a", "b"};
  const std::string id = program_identity("dev", "OpenCL 3.0", "3.1", "pocl", sources, "-DX=1");
  EXPECT_NE(id, program_identity("dev", "OpenCL 3.0", "3.1", "pocl", {"ab", ""}, "-DX=1"));
  EXPECT_NE(id, program_identity("dev", "OpenCL 3.0", "3.2", "pocl", sources, "-DX=1"));
  EXPECT_NE(id, program_identity("dev", "OpenCL 3.0", "3.1", "pocl", sources, "-DX=2"));
  EXPECT_NE(id, program_identity("dev2", "OpenCL 3.0", "3.1", "pocl", sources, "-DX=1"));
  EXPECT_EQ(id.find('\n'), std::string::npos);
  EXPECT_EQ(program_file_name("jets.cl", id).rfind("jets-", 0), 0u);
  EXPECT_NE(program_file_name("jets.cl", id), program_file_name("jets.cl", id + " "));

  const std::string binary("\0\n\1binary\n", 10);
  std::string why;
  EXPECT_EQ(decode_program_file(encode_program_file(id, binary), id, &why), binary) << why;
  EXPECT_EQ(decode_program_file(encode_program_file(id, binary) + "x", id, &why), "");
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;
  EXPECT_EQ(decode_program_file("", id, &why), "");

  // "off": no folder at all; a folder: the only one.
  setenv("POINTJET_KERNEL_CACHE", "off", 1);
  EXPECT_TRUE(kernel_cache_dirs().empty());
  EXPECT_EQ(user_kernel_cache_dir(), "");
  setenv("POINTJET_KERNEL_CACHE", "/some/dir", 1);
  EXPECT_EQ(kernel_cache_dirs(), std::vector<std::string>{"/some/dir"});
  EXPECT_EQ(user_kernel_cache_dir(), "/some/dir");
  unsetenv("POINTJET_KERNEL_CACHE");
  setenv("XDG_CACHE_HOME", "/xdg", 1);
  EXPECT_EQ(user_kernel_cache_dir(), "/xdg/pointjet/kernels");
  EXPECT_EQ(kernel_cache_dirs().back(), installed_kernel_cache_dir());
  unsetenv("XDG_CACHE_HOME");
}

}  // namespace
