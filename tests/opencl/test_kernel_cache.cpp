// k is a kernel argument: one program per device serves every neighbourhood size of its
// bucket (kernel_k_max), so a run whose noise grows k, or a second cloud with another k,
// builds nothing (issue: a new k cost 9 s of compilation on PoCL).
#include "opencl/device_context.hpp"
#include "opencl_test_support.hpp"

#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

using namespace pointjet;
using namespace pointjet::detail;

namespace {

// Mean angle (degrees) between the jets' normals and the sphere's radial normals.
double sphere_normal_error(OpenCLBackend& backend, const Points& pts, int k) {
  const NeighborTable table = build_neighbors(pts, k);
  backend.set_points(pts, table);
  backend.estimate_jets(JetParams{}, sampling_distance(table), 0.0);
  const JetSet jets = backend.read_jets();
  double sum = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    sum += pjtest::angle_deg(jets.jets[i].normal(), pts[i]);
  return sum / double(pts.size());
}

}  // namespace

TEST(OpenCLKernelCache, BucketsOfNeighbourhoodSizes) {
  EXPECT_EQ(kernel_k_max(3), 128);
  EXPECT_EQ(kernel_k_max(25), 128);
  EXPECT_EQ(kernel_k_max(128), 128);
  EXPECT_EQ(kernel_k_max(129), 256);
  EXPECT_EQ(kernel_k_max(1000), 1024);
  EXPECT_EQ(kernel_k_max(25, false), 64);
  EXPECT_EQ(kernel_k_max(65, false), 128);
}

TEST(OpenCLKernelCache, ANewNeighbourhoodSizeBuildsNothing) {
  const Points pts = make_sphere(1.0)->sample(3000, 11).points;
  OpenCLBackend& backend = pjtest::ocl();
  auto context = DeviceContext::get(select_device(""));
  // k = 25 builds (or finds) the bucket's programs; every other k of the bucket reuses them.
  EXPECT_LT(sphere_normal_error(backend, pts, 25), 0.5);
  // Programs made, from source or from the binary cache (an installed pointjet may hold
  // the binaries of these buckets).
  auto made = [&] { return context->builds() + context->binary_loads(); };
  const int builds = made();
  const int last = kernel_k_max(25, (select_device("").type & CL_DEVICE_TYPE_CPU) != 0);
  for (int k : {10, 40, last}) {
    // A clean sphere: every k's normals are within a fraction of a degree of the truth,
    // so the kernels read k entries per row whatever their private arrays hold.
    EXPECT_LT(sphere_normal_error(backend, pts, k), 0.5) << "k = " << k;
    EXPECT_EQ(made(), builds) << "k = " << k << " built a program";
  }
  // The next bucket builds its own program once for the jets.
  EXPECT_LT(sphere_normal_error(backend, pts, last + 1), 0.5);
  const int after = made();
  EXPECT_EQ(after, builds + 1);
  EXPECT_LT(sphere_normal_error(backend, pts, last + 20), 0.5);
  EXPECT_EQ(made(), after);
}
