// kernels/jets.cl against the reference jets (src/reference/jets.cpp) on the same input,
// both profiles, with the tolerances of opencl_test_support.hpp; and against ground truth.
#include "opencl_test_support.hpp"

#include <pointjet/errors.hpp>

using namespace pointjet;
using namespace pjtest;

namespace {

// The agreement of the two paths' jets, and the OpenCL jets.
struct BothRun {
  JetAgreement agreement;
  JetSet ocl;
};
BothRun run_both(const Case& c, Profile profile) {
  JetParams params;
  params.profile = profile;
  const double sigma_n = profile == Profile::Robust ? c.sigma_n : 0.0;
  const JetSet ref = estimate_jets(c.points, c.table, params, c.sd, sigma_n);
  auto& b = ocl();
  b.set_points(c.points, c.table);
  const StageReport rep = b.estimate_jets(params, c.sd, sigma_n);
  JetSet got = b.read_jets();
  EXPECT_EQ(rep.degenerate, ref.degenerate);
  const JetAgreement a = compare_jets(ref, got, c.sd);
  report_agreement(c.name + (profile == Profile::Robust ? " robust" : " paper"), a);
  return {a, std::move(got)};
}

}  // namespace

TEST(OpenCLJets, SphereMatchesReferenceBothProfiles) {
  const Case c = noisy_shape("sphere", *make_sphere(1.0), 20000, 0.0);
  for (Profile p : {Profile::Paper, Profile::Robust}) {
    const BothRun run = run_both(c, p);
    expect_agreement(run.agreement);
    const JetSet& got = run.ocl;
    // Ground truth too: |k1| = |k2| = 1 on the unit sphere.
    std::vector<double> err;
    for (const Jet& j : got.jets) err.push_back(std::abs(std::abs(j.k1) - 1.0));
    report("sphere opencl median |k1| error", median(err));
    EXPECT_LT(median(err), 0.01);
  }
}

TEST(OpenCLJets, CylinderAndParaboloidMatchReference) {
  const Case cyl = noisy_shape("cylinder", *make_cylinder(1.0, 2.0), 20000, 0.0);
  const Case par = noisy_shape("paraboloid", *make_paraboloid(0.5, -0.25, 1.0), 20000, 0.0);
  for (const Case* c : {&cyl, &par})
    for (Profile p : {Profile::Paper, Profile::Robust}) expect_agreement(run_both(*c, p).agreement);
}

TEST(OpenCLJets, NoisyTorusMatchesReference) {
  const Case c = noisy_shape("torus noise 0.5 sd", *make_torus(1.0, 0.35), 30000, 0.5);
  for (Profile p : {Profile::Paper, Profile::Robust}) expect_agreement(run_both(c, p).agreement);
}

TEST(OpenCLJets, NoiseSamplesMatchReference) {
  const Case c = noisy_shape("sphere noise 0.5 sd", *make_sphere(1.0), 20000, 0.5);
  const NoiseSamples ref = jet_noise_samples(c.points, c.table, {});
  auto& b = ocl();
  b.set_points(c.points, c.table);
  const NoiseSamples got = b.jet_noise_samples({});
  ASSERT_EQ(got.residual.size(), ref.residual.size());
  ASSERT_EQ(got.offset.size(), ref.offset.size());
  const double sref = noise_level(ref.residual), sgot = noise_level(got.residual);
  const double cref = offset_level(ref.offset), cgot = offset_level(got.offset);
  report("sigma_n reference / s_d", sref / c.sd);
  report("sigma_n opencl / s_d", sgot / c.sd);
  report("offset level reference / s_d", cref / c.sd);
  report("offset level opencl / s_d", cgot / c.sd);
  EXPECT_NEAR(sgot / sref, 1.0, 1e-3);
  EXPECT_NEAR(cgot / cref, 1.0, 1e-3);
  for (auto kind : {&NoiseSamples::residual, &NoiseSamples::offset}) {
    const std::vector<double>& r = ref.*kind;
    const std::vector<double>& g = got.*kind;
    std::size_t close = 0;
    for (std::size_t i = 0; i < r.size(); ++i)
      close += std::abs(g[i] - r[i]) <= 1e-3 * std::max(std::abs(r[i]), 1e-3 * c.sd);
    const bool residual = kind == &NoiseSamples::residual;
    report(
        std::string(residual ? "residual" : "offset") + " samples within 1e-3 relative (fraction)",
        double(close) / r.size());
    EXPECT_GE(double(close) / r.size(), 0.999) << (residual ? "residual" : "offset");
  }
}

TEST(OpenCLJets, StreamedTableGivesTheSameJets) {
  // A table larger than device memory is streamed in chunks: force that with a tiny cap.
  const Case c = noisy_shape("torus", *make_torus(1.0, 0.35), 20000, 0.5);
  detail::OpenCLBackend streamed{BackendOptions{}};
  streamed.set_max_table_rows(3001);
  streamed.set_points(c.points, c.table);
  ASSERT_TRUE(streamed.table_streamed());
  streamed.estimate_jets({}, c.sd, c.sigma_n);
  auto& whole = ocl();
  whole.set_points(c.points, c.table);
  ASSERT_FALSE(whole.table_streamed());
  whole.estimate_jets({}, c.sd, c.sigma_n);
  const JetSet a = streamed.read_jets();
  const JetSet b = whole.read_jets();
  for (std::size_t i = 0; i < a.jets.size(); ++i) {
    ASSERT_EQ(a.jets[i].normal(), b.jets[i].normal()) << i;
    ASSERT_EQ(a.jets[i].k1, b.jets[i].k1) << i;
  }
}

TEST(OpenCLJets, PerPointScaleMatchesReference) {
  // §3, "Scale": rows of 35 with N_25(i) first, on a box at 0.2 s_d (faces fit 35, edges
  // 25). The kernels choose as the reference does, and fit the same jets on the same
  // shares.
  Case c = noisy_shape("box noise 0.2 sd", *make_box(Vec3(1, 1, 1)), 20000, 0.2);
  c.table = build_neighbors(c.points, 35);
  set_base_neighborhood(c.table, c.points, 25);
  const double sigma = std::max(noise_level(jet_noise_samples(c.points, c.table, {})), 1e-2 * c.sd);
  const std::vector<float> chosen = select_jet_scales(c.points, c.table, {}, sigma);
  const auto wide_ref =
      std::size_t(std::count_if(chosen.begin(), chosen.end(), [](float t) { return t > 0.0f; }));
  auto& b = ocl();
  b.set_points(c.points, c.table);
  const std::size_t wide_ocl = b.select_jet_scales({}, sigma);
  report("rows with a share of the 35, reference", double(wide_ref) / double(c.points.size()));
  report("rows with a share of the 35, opencl", double(wide_ocl) / double(c.points.size()));
  EXPECT_GT(wide_ref, c.points.size() / 2);
  EXPECT_LT(wide_ref, c.points.size());
  EXPECT_NEAR(double(wide_ocl), double(wide_ref), 0.002 * double(c.points.size()));

  c.table.jet_wide = chosen;
  const BothRun run = run_both(c, Profile::Robust);
  expect_agreement(run.agreement);
}
