// Each kernel of kernels/filters.cl against its reference stage (src/reference/filters.cpp)
// on the same input: the reference jets are loaded into the OpenCL backend, so that only
// the stage under test differs. The tolerances of opencl_test_support.hpp; §8's exact properties
// too.
#include "opencl_test_support.hpp"

#include <pointjet/filters.hpp>

using namespace pointjet;
using namespace pjtest;

namespace {

struct StageInput {
  Case c;
  JetSet jets;
  PassScales scales;
};

// A noisy torus (curvature of both signs) with the reference's robust jets.
const StageInput& input() {
  static const StageInput in = [] {
    StageInput s{noisy_shape("torus noise 0.5 sd", *make_torus(1.0, 0.35), 20000, 0.5), {}, {}};
    s.scales.k = 25;
    s.scales.sd = s.c.sd;
    s.scales.sigma_n = s.c.sigma_n;
    s.jets = estimate_jets(s.c.points, s.c.table, {}, s.c.sd, s.c.sigma_n);
    return s;
  }();
  return in;
}

detail::OpenCLBackend& loaded(const StageInput& in, const JetSet& jets) {
  auto& b = ocl();
  b.set_points(in.c.points, in.c.table);
  b.set_jets(jets);
  return b;
}

FilterParams params_for(Profile p) {
  FilterParams f;
  f.profile = p;
  return f;
}

// The fraction of normals within `deg` of the reference's, and the 99.9th percentile.
struct NormalsClose {
  double fraction = 0;
  double p999_deg = 0;
};
NormalsClose normals_close(const Points& ref, const Points& got, double deg) {
  std::vector<double> a(ref.size());
  std::size_t ok = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    a[i] = angle_deg(ref[i], got[i]);
    ok += a[i] <= deg;
  }
  return {double(ok) / ref.size(), quantile(a, 0.999)};
}

}  // namespace

TEST(OpenCLFilters, CurvatureFilterMatchesReference) {
  const StageInput& in = input();
  for (Profile p : {Profile::Paper, Profile::Robust}) {
    for (double s0 : {0.0, 400.0}) {
      PassScales scales = in.scales;
      scales.s0 = s0;
      const Filtered<JetSet> filtered =
          filter_curvature(in.c.points, in.c.table, in.jets, params_for(p), scales);
      const JetSet& ref = filtered.value;
      const FilterCounts& counts = filtered.counts;
      auto& b = loaded(in, in.jets);
      const StageReport rep = b.filter_curvature(params_for(p), scales);
      const JetSet got = b.read_jets();
      const JetAgreement a = compare_jets(ref, got, in.c.sd);
      const std::string what =
          std::string("curvature filter ") + to_string(p) + " s0=" + std::to_string(int(s0));
      report_agreement(what, a);
      EXPECT_GE(a.curvatures_ok, 0.999) << what;
      EXPECT_GE(a.normals_ok, 0.999) << what;  // untouched by this stage
      EXPECT_EQ(rep.underflowed, counts.underflowed) << what;
    }
  }
}

TEST(OpenCLFilters, NormalFiltersMatchReference) {
  const StageInput& in = input();
  for (Profile p : {Profile::Paper, Profile::Robust}) {
    for (NormalFilter v : {NormalFilter::Noisy, NormalFilter::LessNoisy}) {
      FilterParams fp = params_for(p);
      const Filtered<Points> filtered =
          filter_normals(in.c.points, in.c.table, in.jets, fp, in.scales, v);
      const Points& ref = filtered.value;
      const FilterCounts& counts = filtered.counts;
      auto& b = loaded(in, in.jets);
      const StageReport rep = b.filter_normals(fp, in.scales, v);
      const Points got = b.read_filtered_normals();
      const NormalsClose close = normals_close(ref, got, 0.01);
      const double ok = close.fraction, p999 = close.p999_deg;
      const std::string what = std::string("normal filter ") + to_string(p) +
                               (v == NormalFilter::Noisy ? " noisy" : " less-noisy");
      report(what + ": normals within 0.01 deg (fraction)", ok);
      report(what + ": 99.9th percentile angle (deg)", p999);
      EXPECT_GE(ok, 0.999) << what;
      EXPECT_EQ(rep.underflowed, counts.underflowed) << what;
    }
  }
}

TEST(OpenCLFilters, FeatureAwareRoundsMatchReference) {
  // The feature-aware rounds (predictor spread), with and without base rounds, and off;
  // the further rounds with the bent family blended in (curved_further) and first-order.
  const StageInput& in = input();
  struct Rule {
    const char* name;
    double spread;
    int base;
    bool curved;
  };
  const Rule rules[] = {{"every round everywhere", 0, 1, true},
                        {"spread", 1.5, 5, true},
                        {"spread, base 2", 1.2, 2, true},
                        {"spread, first-order further rounds", 1.5, 5, false},
                        {"every round everywhere, first-order", 0, 1, false}};
  for (const Rule& r : rules) {
    FilterParams fp;
    fp.rounds.crease_spread = r.spread;
    fp.rounds.base = r.base;
    fp.rounds.curved_further = r.curved;
    const Points ref =
        filter_normals(in.c.points, in.c.table, in.jets, fp, in.scales, NormalFilter::LessNoisy)
            .value;
    auto& b = loaded(in, in.jets);
    b.filter_normals(fp, in.scales, NormalFilter::LessNoisy);
    const Points got = b.read_filtered_normals();
    const double ok = normals_close(ref, got, 0.01).fraction;
    report(std::string("feature-aware rounds (") + r.name + "): normals within 0.01 deg (fraction)",
           ok);
    EXPECT_GE(ok, 0.999) << r.name;
  }
}

TEST(OpenCLFilters, StreamedTableGivesTheSameFilters) {
  // Clouds whose table does not fit the device stream it in chunks: every gather stage
  // must give the same result as with the resident table.
  const StageInput& in = input();
  detail::OpenCLBackend streamed{BackendOptions{}};
  streamed.set_max_table_rows(4093);
  streamed.set_points(in.c.points, in.c.table);
  ASSERT_TRUE(streamed.table_streamed());
  auto& whole = loaded(in, in.jets);
  streamed.set_jets(in.jets);
  const FilterParams fp;
  for (auto* b : {static_cast<detail::OpenCLBackend*>(&streamed), &whole}) {
    b->filter_curvature(fp, in.scales);
    b->filter_normals(fp, in.scales, NormalFilter::Noisy);
    b->update_jets();
    b->filter_points(fp, in.scales, PointFilter::NonDrifting);
  }
  const Points a = streamed.read_points();
  const Points c = whole.read_points();
  std::size_t same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a[i] == c[i];
  report("streamed vs resident table: identical positions (fraction)", double(same) / a.size());
  EXPECT_EQ(same, a.size());
}

TEST(OpenCLFilters, JetUpdateMatchesReference) {
  const StageInput& in = input();
  const Points normals =
      filter_normals(in.c.points, in.c.table, in.jets, {}, in.scales, NormalFilter::Noisy).value;
  const JetSet ref = update_jets(in.jets, normals);
  auto& b = loaded(in, in.jets);
  b.set_filtered_normals(normals);
  b.update_jets();
  const JetSet got = b.read_jets();
  const JetAgreement a = compare_jets(ref, got, in.c.sd);
  report_agreement("jet update", a);
  expect_agreement(a);
}

TEST(OpenCLFilters, PointFiltersMatchReference) {
  const StageInput& in = input();
  // The point filters read updated jets (§10): use the reference's.
  const Points normals =
      filter_normals(in.c.points, in.c.table, in.jets, {}, in.scales, NormalFilter::Noisy).value;
  const JetSet jets = update_jets(in.jets, normals);
  for (Profile p : {Profile::Paper, Profile::Robust}) {
    for (PointFilter v : {PointFilter::Drifting, PointFilter::NonDrifting}) {
      for (double s0 : {0.0, 400.0}) {
        PassScales scales = in.scales;
        scales.s0 = s0;
        const Filtered<Points> filtered =
            filter_points(in.c.points, in.c.table, jets, params_for(p), scales, v);
        const Points& ref = filtered.value;
        const FilterCounts& counts = filtered.counts;
        auto& b = loaded(in, jets);
        const StageReport rep = b.filter_points(params_for(p), scales, v);
        const Points got = b.read_points();
        std::size_t ok = 0;
        double worst_tangential = 0;
        for (std::size_t i = 0; i < ref.size(); ++i) {
          ok += (got[i] - ref[i]).norm() <= 1e-3 * in.c.sd;
          if (v == PointFilter::NonDrifting) {
            // §8: only the normal component moves (float: to its rounding).
            const Vec3 d = got[i] - in.c.points[i];
            const Vec3 n = jets.jets[i].normal();
            worst_tangential = std::max(worst_tangential, (d - n * n.dot(d)).norm() / in.c.sd);
          }
        }
        const std::string what = std::string("point filter ") + to_string(p) +
                                 (v == PointFilter::Drifting ? " drifting" : " non-drifting") +
                                 " s0=" + std::to_string(int(s0));
        report(what + ": positions within 1e-3 s_d (fraction)", double(ok) / ref.size());
        EXPECT_GE(double(ok) / ref.size(), 0.999) << what;
        EXPECT_EQ(rep.underflowed, counts.underflowed) << what;
        EXPECT_NEAR(double(rep.missed_rays), double(counts.missed_rays),
                    1 + 1e-3 * double(counts.missed_rays))
            << what;
        if (v == PointFilter::NonDrifting) {
          report(what + ": max tangential displacement / s_d", worst_tangential);
          EXPECT_LT(worst_tangential, 1e-4) << what;
        }
      }
    }
  }
}
