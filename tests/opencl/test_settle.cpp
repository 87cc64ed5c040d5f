// §9 settling (NormalRounds::settle_deg): a round runs only the points of which some
// neighbour (or the point itself) turned by the tolerance or more in the round before.
// The normals must stay within twice the tolerance of the full rounds' (measured: 1.2-1.3
// times it at the worst point of a noisy box, about 1 time at the 99.9th percentile), on
// both backends, and the two backends must still agree.
#include "opencl_test_support.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/filters.hpp>

#include <algorithm>
#include <cmath>

using namespace pointjet;
using namespace pjtest;

namespace {

struct StageInput {
  Case c;
  JetSet jets;
  PassScales scales;
};

// A noisy box: creases (the feature-aware rounds run to 20 there) and flat faces.
const StageInput& input() {
  static const StageInput in = [] {
    StageInput s{noisy_shape("box noise 0.5 sd", *make_box(Vec3(1, 1, 1)), 20000, 0.5), {}, {}};
    s.scales.k = 25;
    s.scales.sd = s.c.sd;
    s.scales.sigma_n = s.c.sigma_n;
    s.jets = estimate_jets(s.c.points, s.c.table, {}, s.c.sd, s.c.sigma_n);
    return s;
  }();
  return in;
}

struct Deviation {
  double p999_deg = 0, max_deg = 0;
};

Deviation deviation(const Points& a, const Points& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = angle_deg(a[i], b[i]);
  return {quantile(d, 0.999), *std::max_element(d.begin(), d.end())};
}

Points opencl_normals(const StageInput& in, const FilterParams& fp, NormalFilter v) {
  auto& b = ocl();
  b.set_points(in.c.points, in.c.table);
  b.set_jets(in.jets);
  b.filter_normals(fp, in.scales, v);
  return b.read_filtered_normals();
}

}  // namespace

TEST(NormalSettling, StaysWithinItsToleranceOfTheFullRounds) {
  const StageInput& in = input();
  for (NormalFilter v : {NormalFilter::Noisy, NormalFilter::LessNoisy}) {
    FilterParams full, settled;
    full.rounds.settle_deg = 0;
    ASSERT_GT(settled.rounds.settle_deg, 0);
    const double tol = settled.rounds.settle_deg;
    const std::string what = v == NormalFilter::Noisy ? "noisy" : "less-noisy";

    const Points ref_full =
        filter_normals(in.c.points, in.c.table, in.jets, full, in.scales, v).value;
    const Points ref_settled =
        filter_normals(in.c.points, in.c.table, in.jets, settled, in.scales, v).value;
    const Deviation r = deviation(ref_full, ref_settled);
    report("reference, " + what + ": settled vs full rounds, 99.9th percentile (deg)", r.p999_deg);
    report("reference, " + what + ": settled vs full rounds, max (deg)", r.max_deg);
    EXPECT_LE(r.max_deg, 2 * tol) << what;

    const Points ocl_full = opencl_normals(in, full, v);
    const Points ocl_settled = opencl_normals(in, settled, v);
    const Deviation o = deviation(ocl_full, ocl_settled);
    report("opencl, " + what + ": settled vs full rounds, 99.9th percentile (deg)", o.p999_deg);
    report("opencl, " + what + ": settled vs full rounds, max (deg)", o.max_deg);
    EXPECT_LE(o.max_deg, 2 * tol) << what;

    // The backends agree with settling as they do without (test_filters: 0.01 deg).
    const Deviation agree = deviation(ref_settled, ocl_settled);
    report("settled: opencl vs reference, 99.9th percentile (deg)", agree.p999_deg);
    EXPECT_LE(agree.p999_deg, 0.01) << what;
  }
}

TEST(NormalSettling, RejectsABadTolerance) {
  const StageInput& in = input();
  FilterParams fp;
  for (double bad : {-1.0, std::nan("")}) {
    fp.rounds.settle_deg = bad;
    EXPECT_THROW(
        filter_normals(in.c.points, in.c.table, in.jets, fp, in.scales, NormalFilter::Noisy),
        InputError);
  }
}
