// Shared by the OpenCL validation tests: building a case (points, table, scales) and
// measuring how far the OpenCL results are from the reference path's.
#pragma once
#include "opencl/opencl_backend.hpp"
#include "support/test_support.hpp"

#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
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
  double sd = 0;       // SPEC 0 sampling distance
  double sigma_n = 0;  // R2 noise level (reference path)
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

// Issue 4's tolerances, as fractions of points that meet them.
struct JetAgreement {
  double normals_ok = 0;     // unoriented angle <= 0.01 degree
  double curvatures_ok = 0;  // k1 and k2 within 1e-3 relative, or 1e-3 / s_d absolute
  double quality_ok = 0;     // |dq| <= 1e-4
  double max_quality_diff = 0;
  std::size_t flag_mismatches = 0;
  double p999_angle = 0;     // 99.9th percentile of the angle, degrees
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
    // The sign of e_z is arbitrary (SPEC 1): compare the OpenCL jet aligned to the reference.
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

}  // namespace pjtest
