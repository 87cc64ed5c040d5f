// Shared by the OpenCL validation tests: building a case (points, table, scales) and
// measuring how far the OpenCL results are from the reference path's.
#pragma once
#include "opencl/opencl_backend.hpp"
#include "support/test_support.hpp"

#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

namespace pjtest {

struct Case {
  std::string name;
  pointjet::Points points;
  pointjet::NeighborTable table;
  double sd = 0;       // §1 sampling distance
  double sigma_n = 0;  // §2 noise level (reference path)
};

inline Case make_case(std::string name, pointjet::Points points, int k = 25) {
  Case c;
  c.name = std::move(name);
  c.points = std::move(points);
  c.table = pointjet::build_neighbors(c.points, k);
  c.sd = pointjet::sampling_distance(c.table);
  c.sigma_n = pointjet::noise_level(pointjet::jet_noise_samples(c.points, c.table, {}));
  return c;
}

inline Case noisy_shape(const std::string& name, const pointjet::Shape& shape, std::size_t n,
                        double noise_in_sd, std::uint64_t seed = 7) {
  pointjet::Points pts = shape.sample(n, seed).points;
  if (noise_in_sd > 0) {
    const double sd = pointjet::sampling_distance(pointjet::build_neighbors(pts, 25));
    pointjet::add_gaussian_noise(pts, noise_in_sd * sd, seed + 1);
  }
  return make_case(name, std::move(pts));
}

// One OpenCL backend per test program: programs are built once per process anyway.
inline pointjet::detail::OpenCLBackend& ocl() {
  static std::unique_ptr<pointjet::detail::OpenCLBackend> b =
      std::make_unique<pointjet::detail::OpenCLBackend>(pointjet::BackendOptions{});
  return *b;
}

inline double angle_deg(const pointjet::Vec3& a, const pointjet::Vec3& b) {
  const double c = std::abs(a.normalized().dot(b.normalized()));
  return std::acos(std::min(1.0, c)) * 180.0 / M_PI;
}

// The agreement the OpenCL path must reach, as fractions of points that meet each
// tolerance (float against double: see the tolerances' names below).
struct JetAgreement {
  double normals_ok = 0;     // unoriented angle <= 0.01 degree
  double curvatures_ok = 0;  // k1 and k2 within 1e-3 relative, or 1e-3 / s_d absolute
  double quality_ok = 0;     // |dq| <= 1e-4
  double max_quality_diff = 0;
  std::size_t flag_mismatches = 0;
  double p999_angle = 0;  // 99.9th percentile of the angle, degrees
};

inline bool curvature_close(double a, double ref, double sd) {
  return std::abs(a - ref) <= std::max(1e-3 * std::abs(ref), 1e-3 / sd);
}

inline JetAgreement compare_jets(const pointjet::JetSet& ref, const pointjet::JetSet& got,
                                 double sd) {
  JetAgreement a;
  const std::size_t n = ref.jets.size();
  std::vector<double> angles(n);
  std::size_t nok = 0, kok = 0, qok = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const pointjet::Jet& r = ref.jets[i];
    // The sign of e_z is arbitrary (§3): compare the OpenCL jet aligned to the reference.
    const pointjet::Jet g = got.jets[i].aligned_to(r.normal());
    angles[i] = angle_deg(r.normal(), g.normal());
    nok += angles[i] <= 0.01;
    kok += curvature_close(g.k1, r.k1, sd) && curvature_close(g.k2, r.k2, sd);
    const double dq = std::abs(g.quality - r.quality);
    qok += dq <= 1e-4;
    a.max_quality_diff = std::max(a.max_quality_diff, dq);
    a.flag_mismatches += r.degenerate != g.degenerate;
  }
  a.normals_ok = double(nok) / n;
  a.curvatures_ok = double(kok) / n;
  a.quality_ok = double(qok) / n;
  a.p999_angle = quantile(angles, 0.999);
  return a;
}

inline void report_agreement(const std::string& what, const JetAgreement& a) {
  report(what + ": normals within 0.01 deg (fraction)", a.normals_ok);
  report(what + ": 99.9th percentile normal angle (deg)", a.p999_angle);
  report(what + ": curvatures within tolerance (fraction)", a.curvatures_ok);
  report(what + ": quality within 1e-4 (fraction)", a.quality_ok);
  report(what + ": max quality difference", a.max_quality_diff);
  report(what + ": degenerate flag mismatches", double(a.flag_mismatches));
}

inline void expect_agreement(const JetAgreement& a) {
  EXPECT_GE(a.normals_ok, 0.999);
  EXPECT_GE(a.curvatures_ok, 0.999);
  EXPECT_GE(a.quality_ok, 0.999);
  EXPECT_EQ(a.flag_mismatches, 0u);
}

// How closely two `denoise` results agree (positions within 1e-3 s_d).
struct CloudAgreement {
  double positions_ok = 0;   // fraction within 1e-3 s_d
  double p999_position = 0;  // 99.9th percentile of the difference, in s_d
  double normals_ok = 0;     // fraction within 0.01 degree
};

inline CloudAgreement compare_clouds(const pointjet::Cloud& a, const pointjet::Cloud& b,
                                     double sd) {
  CloudAgreement r;
  std::vector<double> d(a.size());
  std::size_t ok = 0, nok = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d[i] = (a.positions[i] - b.positions[i]).norm() / sd;
    ok += d[i] <= 1e-3;
    nok += angle_deg(a.normals[i], b.normals[i]) <= 0.01;
  }
  r.positions_ok = double(ok) / a.size();
  r.normals_ok = double(nok) / a.size();
  r.p999_position = quantile(d, 0.999);
  return r;
}

inline pointjet::BackendOptions backend_of(pointjet::BackendKind kind) {
  pointjet::BackendOptions o;
  o.kind = kind;
  return o;
}

// Runs `denoise` on both paths and checks their agreement: positions within 1e-3 s_d
// on 99.9% of points, both profiles. For the robust profile it also prints how well the
// reference agrees with itself when its input moves by 1e-6 s_d (about float's rounding
// of the coordinates): the pipeline is not continuous at that level (argmax side
// selection in the jets, sharp Welsch weights, 20 normal rounds, k-NN rebuilt between
// passes), so that figure says how much of any disagreement is the method's own
// sensitivity; the OpenCL path is also held to at most twice its 99.9th percentile.
inline void expect_denoise_agrees(const std::string& name, const pointjet::Points& input,
                                  pointjet::Profile profile) {
  using namespace pointjet;
  const PresetParams params = preset_params(profile);
  Cloud ref, got;
  ref.positions = got.positions = input;
  const Report rr = denoise(ref, params, backend_of(BackendKind::Reference));
  const Report rg = denoise(got, params, backend_of(BackendKind::OpenCL));
  EXPECT_NE(rg.backend.find("opencl"), std::string::npos) << rg.backend;
  const std::string what = name + " denoise " + to_string(profile);
  const CloudAgreement a = compare_clouds(ref, got, rr.sd);
  report(what + ": positions within 1e-3 s_d (fraction)", a.positions_ok);
  report(what + ": 99.9th percentile position difference / s_d", a.p999_position);
  report(what + ": normals within 0.01 deg (fraction)", a.normals_ok);
  EXPECT_EQ(rr.degenerate, rg.degenerate) << what;
  EXPECT_NEAR(rg.sd / rr.sd, 1.0, 1e-6) << what;
  if (profile == Profile::Robust) {
    EXPECT_NEAR(rg.sigma_n / rr.sigma_n, 1.0, 1e-4) << what;
  }
  EXPECT_GE(a.positions_ok, 0.999) << what;
  if (profile == Profile::Paper) return;
  Cloud perturbed;
  perturbed.positions = input;
  add_gaussian_noise(perturbed.positions, 1e-6 * rr.sd, 12345);
  denoise(perturbed, params, backend_of(BackendKind::Reference));
  const CloudAgreement self = compare_clouds(ref, perturbed, rr.sd);
  report(what + ": reference vs itself, input moved 1e-6 s_d: positions within 1e-3 s_d",
         self.positions_ok);
  EXPECT_LE(a.p999_position, std::max(1e-3, 2.0 * self.p999_position)) << what;
}

// Jets of both profiles on one cloud, with the tolerances above.
inline void expect_jets_agree(const std::string& name, const pointjet::Points& input) {
  using namespace pointjet;
  const Case c = make_case(name, input);
  for (Profile p : {Profile::Paper, Profile::Robust}) {
    JetParams params;
    params.profile = p;
    const double sigma_n = p == Profile::Robust ? c.sigma_n : 0.0;
    const JetSet ref = estimate_jets(c.points, c.table, params, c.sd, sigma_n);
    auto& b = ocl();
    b.set_points(c.points, c.table);
    b.estimate_jets(params, c.sd, sigma_n);
    const JetSet got = b.read_jets();
    const JetAgreement a = compare_jets(ref, got, c.sd);
    report_agreement(name + " jets " + to_string(p), a);
    expect_agreement(a);
  }
}

}  // namespace pjtest
