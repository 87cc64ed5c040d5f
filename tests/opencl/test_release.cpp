// A long-lived program can give device memory back: a backend frees its own state with
// release(Keep::Nothing), and release_opencl_caches() frees what OpenCL backends keep
// between calls (pooled buffers, built programs, unused contexts). Work afterwards gives
// the same results.
#include "opencl_test_support.hpp"

#include <pointjet/backend.hpp>
#include <pointjet/errors.hpp>

using namespace pointjet;
using namespace pjtest;

namespace {

Cloud small_sphere() {
  Cloud c;
  c.positions = make_sphere(1.0)->sample(4000, 5).points;
  add_gaussian_noise(c.positions, 0.005, 6);
  return c;
}

}  // namespace

TEST(OpenCLRelease, ReleaseNothingFreesTheStateAndTheBackendStaysUsable) {
  const Case c = noisy_shape("sphere", *make_sphere(1.0), 4000, 0.5);
  detail::OpenCLBackend b{BackendOptions{}};
  b.set_points(c.points, c.table);
  b.estimate_jets({}, c.sd, c.sigma_n);
  const JetSet first = b.read_jets();
  b.release(Backend::Keep::Nothing);
  // Nothing of the pass is left to read or to run on.
  EXPECT_THROW(b.read_points(), InputError);
  EXPECT_THROW(b.read_jets(), InputError);
  EXPECT_THROW(b.estimate_jets({}, c.sd, c.sigma_n), InputError);
  // A new pass on the same backend gives the same jets, bit for bit.
  b.set_points(c.points, c.table);
  b.estimate_jets({}, c.sd, c.sigma_n);
  const JetSet again = b.read_jets();
  ASSERT_EQ(again.jets.size(), first.jets.size());
  for (std::size_t i = 0; i < first.jets.size(); ++i) {
    ASSERT_EQ(again.jets[i].normal(), first.jets[i].normal()) << i;
    ASSERT_EQ(again.jets[i].k1, first.jets[i].k1) << i;
  }
}

TEST(OpenCLRelease, ReleaseCachesFreesPooledBuffersAndPrograms) {
  BackendOptions o;
  o.kind = BackendKind::OpenCL;
  Cloud before = small_sphere();
  denoise(before, {}, o);  // its backend is gone: its buffers went to the device's pool
  const detail::DeviceInfo device = detail::select_device(o.opencl.device);
  {
    const auto context = detail::DeviceContext::get(device);
    EXPECT_GT(context->pooled_bytes(), 0u);
    EXPECT_GT(context->cached_programs(), 0u);
  }
  release_opencl_caches();
  {
    const auto context = detail::DeviceContext::get(device);
    EXPECT_EQ(context->pooled_bytes(), 0u);
    EXPECT_EQ(context->cached_programs(), 0u);
  }
  // The next preset builds and allocates again, and agrees bit for bit.
  Cloud after = small_sphere();
  denoise(after, {}, o);
  ASSERT_EQ(after.positions.size(), before.positions.size());
  EXPECT_EQ(after.positions, before.positions);
  EXPECT_EQ(after.normals, before.normals);
}
