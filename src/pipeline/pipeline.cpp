// One pass (§10) over the Backend interface: k-NN on the current points, the pass's
// scales (s_d, sigma_n), then the backend's stages. Written once for every backend.
#include "pipeline/pass_runner.hpp"

#include "core/sheet_neighbors.hpp"
#include "pipeline/output_normals.hpp"
#include "pipeline/residual_coherence.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

namespace pointjet::detail {
namespace {

// sigma_n is floored at this fraction of s_d: on a noise-free cloud the jets' residuals
// are round-off, and position widths of "4 sigma_n" would then reject every predictor.
constexpr double kMinNoiseRatio = 0.01;

// §12: above this sigma_n / s_d of scan noise the neighbourhoods grow with it (larger
// neighbourhoods pay off only at high noise; docs/sweep.md, "Accuracy round").
constexpr double kNeighborGrowthRatio = 0.65;

// §12, fine detail: the robust curvature filter's median tensor difference (x s_d) that
// noise alone gives at the reference k is kDetailNoiseSpread x sigma_n / s_d (a plane and a
// sphere, 0.2 and 0.5 s_d: 0.116-0.126), and it scales as (25 / k)^1.75 (0.31-0.33 at k 15,
// 0.055-0.057 at 40). The neighbourhood shrinks towards 25 sqrt(kDetailBalance x
// (sigma_n / s_d) / detail), to no less than kDetailMinShare of k. docs/sweep.md, "Fine
// detail and the size of k": kDetailBalance from 0.08 to 0.13 on the 36 development cases
// (0.10-0.13 lose nothing above 0.2%; 0.12 their middle).
constexpr int kDetailReferenceK = 25;
constexpr double kDetailNoiseSpread = 0.12;
constexpr double kDetailBalance = 0.12;
constexpr double kDetailMinShare = 0.5;
// §12, fine detail, the normal rounds: the base rounds (§9) average the neighbours' normals,
// which smooths noise on smooth parts and detail away where the curvature changes faster
// than the noise explains. One base round fewer per kDetailRatioPerRound of the detail
// ratio above kDetailRoundsStart, down to kDetailLeastRounds. docs/sweep.md, "Fine detail
// and the normal rounds": on the 12 development meshes at 0.5 s_d the ratio reads 1.02-1.13
// where 5 rounds are best and 1.18-1.53 where 2-3 are.
constexpr double kDetailRoundsStart = 1.12;
constexpr double kDetailRatioPerRound = 0.06;
constexpr int kDetailLeastRounds = 2;

}  // namespace

int adapt_neighbors_to_noise(const PresetParams& params, double scan_noise_ratio, std::size_t n) {
  const int k = params.neighbors.k;
  if (!params.filters.adaptive || params.filters.profile != Profile::Robust) return k;
  if (!(scan_noise_ratio > kNeighborGrowthRatio) || !std::isfinite(scan_noise_ratio)) return k;
  const double grown = std::round(double(k) * scan_noise_ratio / kNeighborGrowthRatio);
  const double cap = double(n > 1 ? n - 1 : 1);
  return std::max(k, int(std::min(grown, cap)));
}

namespace {

// §12, fine detail: both of its rules (k, the normal rounds) need the robust profile with
// adaptive filters and params.neighbors.adapt_to_detail.
bool detail_rules_on(const PresetParams& params) {
  return params.filters.adaptive && params.filters.profile == Profile::Robust &&
         params.jets.profile == Profile::Robust && params.neighbors.adapt_to_detail;
}

}  // namespace

double detail_ratio(double noise_ratio, double tensor_spread, int k) {
  if (!(noise_ratio > 0) || !(tensor_spread > 0) || !std::isfinite(noise_ratio) ||
      !std::isfinite(tensor_spread) || k <= 0)
    return 0;
  const double reference = double(kDetailReferenceK);
  return tensor_spread / (kDetailNoiseSpread * noise_ratio * std::pow(reference / k, 1.75));
}

int adapt_neighbors_to_detail(const PresetParams& params, double noise_ratio, double tensor_spread,
                              int k) {
  if (!detail_rules_on(params)) return k;
  const double ratio = detail_ratio(noise_ratio, tensor_spread, k);
  if (!(ratio > 1)) return k;
  // The spread that noise alone gives (a plane or a sphere at this noise and k), taken out
  // in quadrature: what is left is the surface's own change of curvature.
  const double reference = double(kDetailReferenceK);
  const double floor = tensor_spread / ratio;
  const double detail2 = tensor_spread * tensor_spread - floor * floor;
  if (!(detail2 > 0)) return k;
  // The detail seen at the reference k (it falls as sqrt(k): larger jets are smoother).
  const double detail = std::sqrt(detail2) * std::sqrt(double(k) / reference);
  // Bias against variance: the jets' misfit grows as detail x k^(3/2) in height, the
  // noise's share falls as sigma / sqrt(k); the squared sum is least at k ~ sqrt(noise /
  // detail).
  const double best = reference * std::sqrt(kDetailBalance * noise_ratio / detail);
  const int least = std::max(3, int(std::lround(kDetailMinShare * k)));
  return int(std::clamp(std::round(best), double(least), double(k)));
}

int adapt_rounds_to_detail(const PresetParams& params, double ratio, int k, int base) {
  if (!detail_rules_on(params)) return base;
  // Calibrated where k kept the preset's value: a k grown with the noise keeps the preset's
  // rows, so the floor's (25 / k)^1.75 no longer holds there (docs/sweep.md).
  if (k > params.neighbors.k || !(ratio > kDetailRoundsStart) || !std::isfinite(ratio)) return base;
  const double fewer = std::round((ratio - kDetailRoundsStart) / kDetailRatioPerRound);
  const int rounds = int(std::max(double(kDetailLeastRounds), double(base) - fewer));
  return std::min(base, rounds);
}

void validate_preset(const PointsView& points, const PresetParams& params) {
  validate_points(points, params.neighbors.k);
  if (!(params.neighbors.sheet_separation >= 0) ||
      !std::isfinite(params.neighbors.sheet_separation))
    throw InputError("sheet_separation must be a finite number, 0 or more");
  if (!(params.neighbors.jet_scale >= 1) || !(params.neighbors.jet_scale <= 4))
    throw InputError("jet_scale must be a number from 1 to 4");
  if (params.jets.frame_iterations < 0) throw InputError("frame_iterations must not be negative");
  detail::validate_output_normals(params.output_normals);
  const FixedScales& f = params.fixed;
  if (f.has_frame &&
      (!(f.frame.scale > 0) || !std::isfinite(f.frame.scale) || !f.frame.centre.allFinite()))
    throw InputError("fixed scales: the working frame needs a finite centre and a scale > 0");
  if (f.base_rounds < 0) throw InputError("fixed scales: base_rounds must not be negative");
  if (f.k < 0 || (f.k > 0 && (f.k < 3 || std::size_t(f.k) > points.size())))
    throw InputError("fixed scales: k must be 0 (chosen) or between 3 and the number of points");
  for (const PassMeasures& m : f.passes)
    if (!(m.sd > 0) || !std::isfinite(m.sd) || !(m.sigma_n >= 0) || !(m.sigma_c >= 0) ||
        !std::isfinite(m.sigma_n) || !std::isfinite(m.sigma_c) ||
        !std::isfinite(m.curvature_median) || !std::isfinite(m.spread_median))
      throw InputError("fixed scales: every pass needs s_d > 0 and finite noise levels");
}

namespace {

// The frame the passes run in: centred on the bounding box, its largest half extent 1.
// Squared distances then neither overflow nor underflow whatever the input's unit
// (coordinates near 1e155 or 1e-155), the float path keeps its precision far from the
// origin (coordinates near 1e6 with millimetre spacing), and a cloud in metres gives the
// result of the same cloud in millimetres up to the scale. Every parameter is relative
// (k, widths in s_d or sigma_n, s0 dimensionless): only the outputs are mapped back.
WorkingFrame frame_of(const PointsView& points) {
  WorkingFrame f;
  if (points.empty()) return f;
  Vec3 lo = points[0], hi = points[0];
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Vec3 p = points[i];
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Halves first: hi - lo overflows near the double range.
  f.centre = 0.5 * lo + 0.5 * hi;
  const double half = (0.5 * hi - 0.5 * lo).maxCoeff();
  if (half > 0 && std::isfinite(half)) f.scale = half;
  return f;
}

}  // namespace

PassRunner::PassRunner(const PointsView& points, const PresetParams& params, Backend& backend,
                       const RunOptions& run)
    : params_(params), backend_(backend), run_(run), input_(points) {
  order_ = spatial_order(points, run.threads);
  // A tile (tiles.hpp) runs in the whole cloud's frame, so that its float arithmetic is
  // the in-core run's.
  frame_ = params.fixed.has_frame ? params.fixed.frame : frame_of(points);
  load_input();
  report_.frame = frame_;
  // The frame is centred already; a float backend computes relative to its origin (not
  // to the box of whichever points it holds), so that a tile computes as the cloud does.
  backend_.fix_float_centre(Vec3::Zero());
  report_.backend = backend.name();
  report_.points = work_.size();
  for (const char* s :
       {"knn", "scales", "jets", "curvature", "normals", "update", "points", "residuals"})
    report_.timings.push_back({s, 0.0});
}

void PassRunner::load_input() {
  work_.resize(order_.size());
  for (std::size_t r = 0; r < order_.size(); ++r)
    work_[r] = (input_[std::size_t(order_[r])] - frame_.centre) / frame_.scale;
}

bool PassRunner::robust_scales() const {
  return params_.filters.profile == Profile::Robust || params_.jets.profile == Profile::Robust;
}

void PassRunner::add_time(const char* stage, std::chrono::steady_clock::time_point since) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
  for (auto& t : report_.timings)
    if (t.stage == stage) {
      t.seconds += s;
      return;
    }
  report_.timings.push_back({stage, s});  // a stage only some runs have ("output normals")
}

int PassRunner::jet_row_size(int k) const {
  const double scale = params_.neighbors.jet_scale;
  if (params_.filters.profile != Profile::Robust || params_.jets.profile != Profile::Robust ||
      !(scale > 1))
    return k;
  // The wider rows are measured from the preset's k, not from the k that the noise rule
  // grew (§12): at high noise every neighbourhood has grown already, and wider jets there
  // reach across thin parts (docs/sweep.md, "Per-point scale").
  const double wide = std::round(scale * double(params_.neighbors.k));
  return int(std::min(std::max(wide, double(k)), double(work_.size())));
}

NeighborTable PassRunner::neighbors(int k) {
  const int row = jet_row_size(k);
  NeighborTable table = table_of_rows(row);
  if (row > k) set_base_neighborhood(table, work_, k);
  row_k_ = row;
  return table;
}

NeighborTable PassRunner::table_of_rows(int row) {
  const double separation = params_.neighbors.sheet_separation;
  NeighborTable table;
  if (params_.filters.profile != Profile::Robust || !(separation > 0)) {
    table = build_neighbors(work_, row, run_.threads, run_.progress, true);
  } else {
    SheetNeighbors s =
        build_sheet_neighbors(work_, row, separation, run_.threads, run_.progress, true);
    if (report_.passes == 0) report_.separated = s.separated;
    table = std::move(s.table);
  }
  return table;
}

void PassRunner::run(const PassPlan& plan) {
  using clock = std::chrono::steady_clock;
  const bool first = report_.passes == 0;

  if (first)
    k_ = params_.fixed.k > 0 ? params_.fixed.k : (detail_k_ > 0 ? detail_k_ : params_.neighbors.k);
  const std::size_t pass = std::size_t(report_.passes);
  const PassMeasures* given =
      pass < params_.fixed.passes.size() ? &params_.fixed.passes[pass] : nullptr;
  // The previous pass's state is dead (work_ holds its points): the backend frees it
  // before the new table is built, so that the two never coexist.
  if (!first) backend_.release(Backend::Keep::Nothing);

  // Step 1: neighbours and spacing of the current points.
  auto t = clock::now();
  NeighborTable table = neighbors(k_);
  add_time("knn", t);

  // §2 (jets.hpp): sigma_n from the plain jets' residual energy, the unit of §3 and §4;
  // sigma_c from the points' offsets to their jets, the unit of the filters' range widths.
  // Both read the noise of a raw scan; after a filtering pass the points lie near their
  // jets and sigma_c reads 0.55-0.85 sigma_n (docs/sweep.md, "after a filtering pass").
  double sd = 0, sigma_n = 0, sigma_c = 0;
  auto measure = [&] {
    t = clock::now();
    if (given) {
      sd = given->sd;
      sigma_n = given->sigma_n;
      sigma_c = given->sigma_c;
      backend_.set_points(work_, std::move(table));
      table = NeighborTable{};
      add_time("scales", t);
      return;
    }
    sd = params_.filters.profile == Profile::Robust
             ? tangent_sampling_distance(work_, table, run_.threads)
             : sampling_distance(table);
    if (!(sd > 0) || !std::isfinite(sd))
      throw InputError("the points have no spacing (all neighbourhoods coincide): cannot filter");
    // The backend takes the table over (and frees what it uploads): nothing below needs it.
    backend_.set_points(work_, std::move(table));
    table = NeighborTable{};
    sigma_n = sigma_c = 0;
    if (robust_scales()) {
      NoiseSamples samples = backend_.jet_noise_samples(params_.jets);
      sigma_n = noise_level(std::move(samples.residual));
      sigma_c = offset_level(std::move(samples.offset));
    }
    if (!std::isfinite(sigma_n)) sigma_n = 0;
    if (!std::isfinite(sigma_c)) sigma_c = 0;
    add_time("scales", t);
  };
  measure();
  if (first && params_.fixed.k <= 0 && detail_k_ == 0) {
    // §12: a noisy scan gets larger neighbourhoods for all its passes (docs/sweep.md); the
    // scales are measured again on them.
    const int k = adapt_neighbors_to_noise(params_, sigma_n / sd, work_.size());
    if (k != k_) {
      k_ = k;
      backend_.release(Backend::Keep::Nothing);
      t = clock::now();
      table = neighbors(k_);
      add_time("knn", t);
      measure();
    }
  }
  // A pass that moves the points reads them back at its end: until then the backend's
  // copy is the only one needed (work_ is rebuilt by read_points below; a first pass that
  // starts again with a smaller k, §12, loads the input again).
  const bool may_shrink = first && plan.adapt_to_detail && plan.filter && detail_k_ == 0 &&
                          params_.fixed.k <= 0 && k_ == params_.neighbors.k;
  if (plan.move_points) work_ = Points{};
  if (first) {
    report_.sd = sd;
    report_.sigma_n = sigma_n;
    report_.noise_ratio = sigma_n / sd;
  }

  PassScales scales;
  scales.k = k_;
  scales.sd = sd;
  scales.sigma_n = robust_scales() ? std::max(sigma_c, kMinNoiseRatio * sd) : 0.0;
  scales.s0 = plan.s0;
  PassMeasures used;
  used.sd = sd;
  used.sigma_n = sigma_n;
  used.sigma_c = sigma_c;
  if (given) {
    scales.curvature_median = given->curvature_median;
    scales.spread_median = given->spread_median;
  }

  // Step 2: jets (§3, §4 in units of sigma_n), each on the neighbourhood its point
  // chose (§3, "Scale").
  t = clock::now();
  const double jet_sigma = robust_scales() ? std::max(sigma_n, kMinNoiseRatio * sd) : 0.0;
  if (row_k_ > k_ && jet_sigma > 0) {
    const std::size_t wide = backend_.select_jet_scales(params_.jets, jet_sigma);
    if (first) {
      report_.wide_jets = wide;
      report_.jet_k = row_k_;
    }
  }
  backend_.estimate_jets(params_.jets, sd, jet_sigma);
  backend_.release_wide_rows();
  add_time("jets", t);

  const FilterParams fp =
      adapt_filters_to_noise(params_.filters, sigma_n / sd, report_.noise_ratio);
  if (plan.filter) {
    // Steps 3-5: curvature, normals, jet update.
    if (fp.filter_curvature) {
      t = clock::now();
      used.curvature_median = backend_.filter_curvature(fp, scales).median;
      add_time("curvature", t);
      if (first && plan.adapt_to_detail)
        detail_ratio_ = detail_ratio(sigma_n / sd, used.curvature_median * sd, k_);
      // §12, fine detail: the first pass at the preset's k measures how fast the curvature
      // changes between neighbours; where it changes faster than the noise can hide, the
      // preset starts again with smaller neighbourhoods (the wider rows stay those of the
      // preset's k, so the jets of smooth parts still reach as far).
      if (may_shrink) {
        const int k =
            adapt_neighbors_to_detail(params_, sigma_n / sd, used.curvature_median * sd, k_);
        if (k < k_) {
          // The backend's copy of the points may be in float: the pass starts again from
          // the caller's points, as the first did.
          detail_k_ = k;
          backend_.release(Backend::Keep::Nothing);
          load_input();
          run(plan);
          return;
        }
      }
    }
    // §12, fine detail: fewer base rounds where the first pass read detail (every pass of
    // the scan runs the first pass's count), and no further rounds: where the curvature
    // changes faster than the noise explains, the predictor spread that marks crease
    // points (§9) marks the detail too.
    FilterParams fr = fp;
    const int base = params_.fixed.base_rounds > 0
                         ? std::min(fp.rounds.base, params_.fixed.base_rounds)
                         : adapt_rounds_to_detail(params_, detail_ratio_, k_, fp.rounds.base);
    if (base < fp.rounds.base) {
      fr.rounds.base = base;
      fr.rounds.iterations = std::min(fp.rounds.iterations, base);
    }
    if (first) {
      report_.base_rounds = fr.rounds.base;
      report_.fewer_rounds = base < fp.rounds.base;
    }
    t = clock::now();
    used.spread_median = backend_.filter_normals(fr, scales, plan.normals).median;
    add_time("normals", t);
    t = clock::now();
    backend_.update_jets();
    add_time("update", t);
  }
  if (plan.move_points) {
    // Step 6: the point filter; the next pass starts from its output.
    t = clock::now();
    backend_.filter_points(fp, scales, plan.points);
    add_time("points", t);
    bool read_back = false;  // work_ already holds the filtered points
    if (plan.refit_outputs) {
      read_flags();
      if (plan.output_k > 0 && plan.output_k != k_) {
        // §12, growth: the points filtered at the grown k, their jets at the chosen k on a
        // table of the filtered points (a crease's normal is biased by the radius it is
        // fitted over, while the filtered points' noise no longer asks for the larger k).
        // Rows of output_k: the output jets fit N_k(i) only, so no wider rows are built.
        t = clock::now();
        work_ = backend_.read_points();
        read_back = true;
        backend_.release(Backend::Keep::Nothing);
        backend_.set_points(work_, table_of_rows(plan.output_k));
        add_time("knn", t);
      }
      refit_jets(sd, jet_sigma);
    }
    t = clock::now();
    // The pass is done: only its results (jets, points) are still needed.
    backend_.release(Backend::Keep::Results);
    if (!read_back) work_ = backend_.read_points();
    moved_ = true;
    add_time("points", t);
  }
  read_flags();
  report_.k = k_;
  report_.measures.push_back(used);
  ++report_.passes;
}

void PassRunner::read_flags() {
  // §13: a point counts once, whichever stages and passes flagged it.
  const std::vector<std::uint8_t> flags = backend_.read_point_flags();
  if (flags_.size() != flags.size()) flags_.assign(flags.size(), 0);
  for (std::size_t i = 0; i < flags.size(); ++i) flags_[i] |= flags[i];
}

void PassRunner::refit_jets(double sd, double sigma_n) {
  // §10, output jets: the filtered points on the pass's neighbour table (each point moved
  // a fraction of s_d), with the pass's own scales: the points' remaining error is within
  // the scan's noise, and a robust scale measured on the filtered points (smaller) made
  // the jets of a denoised sphere read 9% less curvature (docs/sweep.md, "Output jets").
  // They fit N_k(i): the wider rows were freed before the filters (§3, "Scale").
  const auto t = std::chrono::steady_clock::now();
  plain_normal_.clear();
  plain_energy_.clear();
  if (params_.output_normals.plain_where_smooth && params_.jets.profile == Profile::Robust) {
    // §10 step 7, plain normals where the surface is smooth: the plain jets first, kept
    // by rank (16 bytes per point); the robust ones then stay in the backend as the
    // pass's jets, which the residual rule (§12) and every output but the normal read.
    // Their energies are measured in a unit below any noise left (the pipeline's floor,
    // so that none is cut off at E = 1), then taken relative to their median: the misfit
    // of the output against its own scatter, whatever noise the input had.
    JetParams plain = params_.jets;
    plain.robust_weights = false;
    backend_.estimate_jets(plain, sd, kMinNoiseRatio * sd);
    plain_normal_.resize(order_.size());
    plain_energy_.resize(order_.size());
    visit_jets_in_order([&](std::size_t r, const Jet& jet) {
      plain_normal_[r] = jet.normal().cast<float>();
      plain_energy_[r] = float(energy_of_log_quality(jet.log_quality));
    });
    relative_to_median(plain_energy_);
  }
  backend_.estimate_jets(params_.jets, sd, sigma_n);
  add_time("jets", t);
}

void PassRunner::visit_jets_in_order(const std::function<void(std::size_t, const Jet&)>& visit) {
  const std::size_t n = order_.size();
  std::size_t seen = 0;
  backend_.visit_jets([&](std::size_t first, const std::vector<Jet>& jets) {
    if (first != seen || first + jets.size() > n)
      throw InputError("the backend returned the jets out of order");
    for (std::size_t m = 0; m < jets.size(); ++m) visit(first + m, jets[m]);
    seen += jets.size();
  });
  if (seen != n) throw InputError("no pass ran: nothing to report");
}

double PassRunner::residual_coherence(const std::vector<std::uint8_t>& measured) {
  if (report_.passes == 0 || !moved_) return 0;
  const auto t = std::chrono::steady_clock::now();
  const std::size_t n = order_.size();
  if (!measured.empty() && measured.size() != n)
    throw InputError("residual_coherence: one flag per point expected");
  std::vector<std::uint8_t> measured_by_rank;
  if (!measured.empty()) {
    measured_by_rank.resize(n);
    for (std::size_t r = 0; r < n; ++r) measured_by_rank[r] = measured[std::size_t(order_[r])];
  }
  // The residuals along the jets' normals, as the jets arrive; the caller's points are
  // read through the view (no copy: this runs beside the backend's results).
  std::vector<Eigen::Vector3f> normals(n);
  std::vector<double> residual(n);
  visit_jets_in_order([&](std::size_t r, const Jet& jet) {
    const Vec3 nr = jet.normal();
    const Vec3 y = (input_[std::size_t(order_[r])] - frame_.centre) / frame_.scale;
    normals[r] = nr.cast<float>();
    residual[r] = (y - work_[r]).dot(nr);
  });
  const double c = detail::residual_coherence(
      work_, normals, residual,
      [&](std::size_t a, std::size_t b) {
        return input_[std::size_t(order_[a])] == input_[std::size_t(order_[b])];
      },
      run_.threads, run_.progress, measured_by_rank);
  add_time("residuals", t);
  return c;
}

Report PassRunner::finish(Cloud& out) {
  if (report_.passes == 0) throw InputError("no pass ran: nothing to report");
  // Only the results are needed now: the backend may free its table and scratch state.
  backend_.release(Backend::Keep::Results);
  const std::size_t n = order_.size();
  const WorkingFrame& frame = frame_;
  // Build every output first, then move them in: nothing below can fail half-way. The
  // jets arrive in chunks, so that they are never all held in double beside the outputs.
  // §10 step 7: the plain normal's share per point, where the plain output jets were fitted.
  std::vector<float> plain_share;
  if (!plain_energy_.empty()) {
    const auto t = std::chrono::steady_clock::now();
    plain_share = plain_normal_share(work_, plain_energy_, params_.output_normals, run_.threads,
                                     run_.progress);
    add_time("output normals", t);
  }
  Points normals(n), d1(n);
  std::vector<double> k1(n), k2(n), quality(n);
  visit_jets_in_order([&](std::size_t r, const Jet& j) {
    const std::size_t i = std::size_t(order_[r]);
    normals[i] = j.normal();
    d1[i] = j.ex();
    if (!plain_share.empty() && plain_share[r] > 0) {
      // The principal direction stays the robust jet's, turned into the returned
      // normal's tangent plane (k1 and k2 stay the robust jet's too).
      normals[i] = blend_normals(j.normal(), plain_normal_[r].cast<double>(), plain_share[r]);
      const Vec3 t = d1[i] - d1[i].dot(normals[i]) * normals[i];
      const double len = t.norm();
      if (len > 1e-12)
        d1[i] = t / len;
      else
        d1[i] = normals[i].unitOrthogonal();
    }
    k1[i] = j.k1 / frame.scale;
    k2[i] = j.k2 / frame.scale;
    quality[i] = j.quality;
  });
  Report report = report_;
  for (const std::uint8_t f : flags_) {
    report.degenerate += (f & kFlagDegenerate) != 0;
    report.underflowed += (f & kFlagKeptInput) != 0;
    report.missed_rays += (f & kFlagMissedRay) != 0;
  }
  report.sd *= frame.scale;
  report.sigma_n *= frame.scale;
  // `out` may hold the viewed input itself (the in-place presets): then unmoved
  // positions stay as they are, and moved ones overwrite them (the view is not read again).
  const bool in_place =
      out.positions.size() == n && n > 0 && out.positions.data()->data() == input_.data();
  if (moved_ || !in_place) {
    Points positions;
    if (!in_place) positions.resize(n);  // before any write: a bad_alloc leaves `out` as it was
    Points& dst = in_place ? out.positions : positions;
    // No throw from here on.
    if (moved_)
      for (std::size_t r = 0; r < n; ++r)
        dst[std::size_t(order_[r])] = work_[r] * frame.scale + frame.centre;
    else
      for (std::size_t i = 0; i < n; ++i) dst[i] = input_[i];
    if (!in_place) out.positions = std::move(positions);
  }
  out.normals = std::move(normals);
  out.d1 = std::move(d1);
  out.k1 = std::move(k1);
  out.k2 = std::move(k2);
  out.quality = std::move(quality);
  return report;
}

}  // namespace pointjet::detail
