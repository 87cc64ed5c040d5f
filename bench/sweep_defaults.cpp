// The reproducible parameter sweep behind the defaults of filters.hpp / pipeline.hpp
// (docs/sweep.md). Plain program (no Google Benchmark).
//
//   sweep_defaults run shape=box n=20000 noise=0.5 [preset=denoise] [key=value ...]
//       one case, one line: RMS distance (in s_d) before/after, normal error mean/p95.
//   sweep_defaults sweep [n=40000] [configs=name,name]
//       one-at-a-time variations on the tuning cases: the markdown table of docs/sweep.md.
//   sweep_defaults rule [n=40000]
//       §12: the position range width against the noise level (fixed widths, no rule).
//   sweep_defaults heldout [n=40000]
//       the held-back cases with the chosen defaults (never used for choosing).
//   sweep_defaults noise shape=sphere n=100000 noise=0.5 [key=value ...]
//       §2: sigma_n on the scan and after the drifting pass against the true residual,
//       and the quality that denoise writes (fandisk: crease / face means).
//
// Parameter keys: profile k frame robust_c (denoise / smooth) sigma_f theta pos npos ptheta
// curv rounds spread base quality pquality curvfilter adaptive g_curv g_normal g_point passes.
// Cases: analytic shapes of shapes.hpp with exact distances; noise is Gaussian of sigma = noise x
// s_d, s_d by §1 on the clean samples.
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/shapes.hpp>

#include "pipeline/pass_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

using namespace pointjet;

namespace {

constexpr double kPi = 3.14159265358979323846;

using Args = std::map<std::string, std::string>;

Args parse(int argc, char** argv, int first) {
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    auto eq = s.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "expected key=value, got '%s'\n", argv[i]);
      std::exit(2);
    }
    a[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return a;
}

double num(const Args& a, const std::string& key, double fallback) {
  auto it = a.find(key);
  return it == a.end() ? fallback : std::atof(it->second.c_str());
}
std::string str(const Args& a, const std::string& key, const std::string& fallback) {
  auto it = a.find(key);
  return it == a.end() ? fallback : it->second;
}

// Analytic shapes by name, or "fandisk" / "armadillo" from ../shared/data/meshes as
// mesh surfaces (cached: their BVH is built once).
const Shape& shape_by_name(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Shape>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  if (name == "box")
    slot = make_box(Vec3(1.0, 0.8, 0.6));
  else if (name == "rounded-box")
    slot = make_rounded_box(Vec3(1.0, 0.8, 0.6), 0.12);
  else if (name == "sphere")
    slot = make_sphere(0.5);
  else if (name == "torus")
    slot = make_torus(0.5, 0.2);
  else if (name == "cylinder")
    slot = make_cylinder(0.3, 1.0);
  else if (name == "fandisk" || name == "armadillo")
    slot =
        make_mesh_surface(read_mesh(std::string(PJ_SHARED_DATA_DIR) + "/meshes/" + name + ".off"));
  else
    slot = make_shape(name);
  return *slot;
}

// smooth's parameters (denoise's and the number of passes); enhance and jets take theirs
// from these in run_case.
SmoothParams params_from(const Args& a) {
  SmoothParams p = preset_params<SmoothParams>(
      str(a, "profile", "robust") == "paper" ? Profile::Paper : Profile::Robust);
  p.neighbors.k = int(num(a, "k", p.neighbors.k));
  p.jets.frame_iterations = int(num(a, "frame", p.jets.frame_iterations));
  p.jets.robust_c = num(a, "robust_c", p.jets.robust_c);
  FilterParams& f = p.filters;
  f.sigma_f = num(a, "sigma_f", f.sigma_f);
  f.robust.theta_deg = num(a, "theta", f.robust.theta_deg);
  f.robust.position = num(a, "pos", f.robust.position);
  f.robust.position_normal = num(a, "npos", f.robust.position_normal);
  f.robust.theta_point_deg = num(a, "ptheta", f.robust.theta_point_deg);
  f.robust.curvature = num(a, "curv", f.robust.curvature);
  f.rounds.iterations = int(num(a, "rounds", f.rounds.iterations));
  f.rounds.crease_spread = num(a, "spread", f.rounds.crease_spread);
  f.rounds.base = int(num(a, "base", f.rounds.base));
  f.use_quality = num(a, "quality", 1) != 0;
  f.quality_in_point_filters = num(a, "pquality", 0) != 0;
  f.filter_curvature = num(a, "curvfilter", 1) != 0;
  f.adaptive = num(a, "adaptive", 1) != 0;
  f.paper.curvature = num(a, "g_curv", f.paper.curvature);
  f.paper.normal = num(a, "g_normal", f.paper.normal);
  f.paper.point = num(a, "g_point", f.paper.point);
  p.passes = int(num(a, "passes", p.passes));
  return p;
}

struct Measure {
  double rms_in = 0, rms_out = 0;           // in units of s_d (clean)
  double nerr_mean = 0, nerr_p95 = 0;       // degrees, unoriented
  double noise_ratio = 0;                   // measured sigma_n / s_d of the first pass
  double crease_p95 = NAN, side_p95 = NAN;  // box: see run_case
  double seconds = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::size_t i = std::size_t(q * double(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(i), v.end());
  return v[i];
}

// The first pass of `denoise` alone (drifting: noisy normal filter, drifting points).
Report drifting_pass(Cloud& cloud, const PresetParams& params, Backend& backend) {
  const PointsView points(cloud.positions);  // in place, as the presets' Cloud& calls
  detail::validate_preset(points, params);
  detail::PassRunner runner(points, params, backend, {});
  detail::PassPlan plan;
  plan.normals = NormalFilter::Noisy;
  plan.points = PointFilter::Drifting;
  runner.run(plan);
  return runner.finish(cloud);
}

Measure run_case(const std::string& shape_name, std::size_t n, double noise, std::uint64_t seed,
                 const std::string& preset, const SmoothParams& params, bool clean_truth = false) {
  const Shape& shape = shape_by_name(shape_name);
  const NoisyCase input = make_sampled_case(shape, n, noise, seed);
  const double sd = input.sd;
  Cloud cloud;
  cloud.positions = input.noisy;
  EvaluateOptions eo;
  eo.sd = sd;
  Measure m;
  m.rms_in = evaluate(input.noisy, {}, shape, eo).rms_sd;
  auto backend = make_reference_backend({});
  auto t0 = std::chrono::steady_clock::now();
  Report r;
  // enhance keeps its own Welsch constant (EnhanceParams); the other keys apply.
  EnhanceParams enhance_params;
  enhance_params.neighbors = params.neighbors;
  enhance_params.filters = params.filters;
  enhance_params.jets.profile = params.jets.profile;
  enhance_params.jets.frame_iterations = params.jets.frame_iterations;
  JetsParams jets_params;
  static_cast<PresetParams&>(jets_params) = params;
  if (preset == "smooth")
    r = smooth(cloud, params, *backend);
  else if (preset == "enhance")
    r = enhance(cloud, enhance_params, *backend);
  else if (preset == "drift")
    r = drifting_pass(cloud, params, *backend);
  else if (preset == "jets")
    r = compute_jets(cloud, jets_params, *backend);
  else if (preset == "jets-filtered") {
    jets_params.filter = true;
    r = compute_jets(cloud, jets_params, *backend);
  } else
    r = denoise(cloud, params, *backend);
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.noise_ratio = r.noise_ratio;
  const Metrics out = evaluate(cloud.positions, cloud.normals, shape, eo);
  m.rms_out = out.rms_sd;
  m.nerr_mean = out.normal_mean_deg;
  m.nerr_p95 = out.normal_p95_deg;
  // Clean truth: the normal of the sample the point came from (the filters keep the
  // correspondence); else the normal of the closest surface point (pointjet::evaluate).
  std::vector<double> err = normal_errors_deg(cloud.positions, cloud.normals, shape);
  if (clean_truth) {
    for (std::size_t i = 0; i < cloud.size(); ++i)
      err[i] = std::acos(std::min(1.0, std::abs(input.clean_normals[i].dot(cloud.normals[i])))) *
               180 / kPi;
    double sum = 0;
    for (double e : err) sum += e;
    m.nerr_mean = sum / double(err.size());
    m.nerr_p95 = quantile(err, 0.95);
  }
  if (shape_name == "box") {
    // As tests/pipeline/test_denoise.cpp: within 2 s_d of an edge (corners excluded),
    // the angle to the nearer of the edge's two faces; 1-2 s_d: pointjet::evaluate's error.
    const Vec3 h(0.5, 0.4, 0.3);
    std::vector<double> crease, side;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Vec3& p = cloud.positions[i];
      int ax[3] = {0, 1, 2};
      std::sort(ax, ax + 3, [&](int u, int v) {
        return std::abs(h[u] - std::abs(p[u])) < std::abs(h[v] - std::abs(p[v]));
      });
      const double e = std::abs(h[ax[1]] - std::abs(p[ax[1]])) / sd;
      const double c = std::abs(h[ax[2]] - std::abs(p[ax[2]])) / sd;
      if (e >= 2 || c < 2) continue;
      if (e >= 1) side.push_back(err[i]);
      double best = 90;
      for (int f = 0; f < 2; ++f)
        best =
            std::min(best, std::acos(std::min(1.0, std::abs(cloud.normals[i][ax[f]]))) * 180 / kPi);
      crease.push_back(best);
    }
    m.crease_p95 = quantile(crease, 0.95);
    m.side_p95 = quantile(side, 0.95);
  }
  return m;
}

void print_measure(const char* label, const Measure& m) {
  std::printf("%-40s rms_in %.4f rms_out %.4f (x%.3f) nerr mean %.2f p95 %.2f  noise %.3f  %.1fs\n",
              label, m.rms_in, m.rms_out, m.rms_out / m.rms_in, m.nerr_mean, m.nerr_p95,
              m.noise_ratio, m.seconds);
  if (!std::isnan(m.crease_p95))
    std::printf("%-40s crease p95 %.1f  side (1-2 s_d) p95 %.1f\n", "", m.crease_p95, m.side_p95);
  std::fflush(stdout);
}

// ---- The sweep ----------------------------------------------------------------------

struct CaseSpec {
  std::string shape;
  double noise;
  std::uint64_t seed;
};

// Tuning cases: the protocol of docs/sweep.md on both meshes and all three noise levels, plus the
// sharp box. Held-back cases: other shapes and other seeds, never used to choose.
const std::vector<CaseSpec> kTuningCases = {
    {"fandisk", 0.2, 7},   {"fandisk", 0.5, 7},   {"fandisk", 1.0, 7}, {"armadillo", 0.2, 7},
    {"armadillo", 0.5, 7}, {"armadillo", 1.0, 7}, {"box", 0.5, 7}};
const std::vector<CaseSpec> kHeldOutCases = {{"torus", 0.5, 21},   {"rounded-box", 0.5, 21},
                                             {"sphere", 1.0, 21},  {"cylinder", 0.2, 21},
                                             {"fandisk", 0.5, 99}, {"armadillo", 1.0, 99}};

// One-at-a-time variations around the defaults (name, settings).
const std::vector<std::pair<std::string, std::string>> kSweepConfigs = {
    {"defaults", ""},
    {"theta=10", "theta=10"},
    {"theta=25", "theta=25"},
    {"ptheta=off", "ptheta=0"},
    {"ptheta=20", "ptheta=20"},
    {"pos=4", "pos=4"},
    {"all rounds everywhere", "spread=0"},
    {"rounds=1", "rounds=1"},
    {"base=3", "base=3"},
    {"base=10", "base=10"},
    {"sigma_f=0.7", "sigma_f=0.7"},
    {"sigma_f=1.5", "sigma_f=1.5"},
    {"quality off", "quality=0"},
    {"curvature filter off", "curvfilter=0"},
    {"§12 rule off", "adaptive=0"},
    {"paper profile", "profile=paper"},
};

// §12: the position range width against the noise level, fixed (adaptive=0 also turns
// the feature-aware rounds' clean-scan gating off, so compare these rows with each other).
const std::vector<std::pair<std::string, std::string>> kRuleConfigs = {
    {"pos=2 fixed", "adaptive=0 pos=2"}, {"pos=3 fixed", "adaptive=0 pos=3"},
    {"pos=4 fixed", "adaptive=0 pos=4"}, {"theta=25 fixed", "adaptive=0 theta=25"},
    {"defaults (rule on)", ""},
};
const std::vector<CaseSpec> kRuleCases = {
    {"fandisk", 0.2, 7}, {"fandisk", 1.0, 7}, {"armadillo", 0.2, 7}, {"armadillo", 1.0, 7}};

Args settings(const std::string& text, const Args& base) {
  Args a = base;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string kv = text.substr(start, end - start);
    const auto eq = kv.find('=');
    if (eq != std::string::npos) a[kv.substr(0, eq)] = kv.substr(eq + 1);
    start = end + 1;
  }
  return a;
}

void run_table(const std::vector<std::pair<std::string, std::string>>& configs,
               const std::vector<CaseSpec>& cases, std::size_t n, const Args& base) {
  std::printf(
      "| setting | case | RMS in / s_d | RMS out / s_d | out / in | normal mean | normal p95 | "
      "crease p95 |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, text] : configs) {
    const Args a = settings(text, base);
    double log_sum = 0;
    for (const CaseSpec& c : cases) {
      const Measure m = run_case(c.shape, n, c.noise, c.seed, "denoise", params_from(a));
      log_sum += std::log(m.rms_out);
      char crease[32] = "";
      if (!std::isnan(m.crease_p95)) std::snprintf(crease, sizeof crease, "%.1f", m.crease_p95);
      std::printf("| %s | %s %.1f (seed %llu) | %.4f | %.4f | %.3f | %.2f | %.2f | %s |\n",
                  name.c_str(), c.shape.c_str(), c.noise, (unsigned long long)c.seed, m.rms_in,
                  m.rms_out, m.rms_out / m.rms_in, m.nerr_mean, m.nerr_p95, crease);
      std::fflush(stdout);
    }
    std::printf("| **%s** | geometric mean of RMS out | | **%.4f** | | | | |\n", name.c_str(),
                std::exp(log_sum / double(cases.size())));
    std::fflush(stdout);
  }
}

std::vector<std::pair<std::string, std::string>> pick(
    const std::vector<std::pair<std::string, std::string>>& all, const Args& a) {
  const std::string only = str(a, "configs", "");
  if (only.empty()) return all;
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& c : all)
    if (("," + only + ",").find("," + c.first + ",") != std::string::npos) out.push_back(c);
  return out;
}

// ---- §2 after a filtering pass (docs/sweep.md, "after a filtering pass") ----------

// The mesh edges whose two faces meet at more than 30 degrees (as
// tests/reference/test_jets_fandisk.cpp).
std::vector<std::pair<Vec3, Vec3>> crease_segments(const Mesh& mesh) {
  std::map<std::pair<Index, Index>, std::vector<Vec3>> edge_normals;
  for (const auto& f : mesh.faces) {
    const Vec3 nf = (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                        .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    if (nf.norm() == 0) continue;
    for (int e = 0; e < 3; ++e) {
      Index a = f[e], b = f[(e + 1) % 3];
      if (a > b) std::swap(a, b);
      edge_normals[{a, b}].push_back(nf.normalized());
    }
  }
  const double cos_max = std::cos(30 * kPi / 180);
  std::vector<std::pair<Vec3, Vec3>> out;
  for (const auto& [edge, normals] : edge_normals)
    if (normals.size() == 2 && normals[0].dot(normals[1]) < cos_max)
      out.push_back({mesh.vertices[edge.first], mesh.vertices[edge.second]});
  return out;
}

// sigma_n on the scan and after the drifting pass (what the second pass measures, with
// the pass's k) against the true noise / residual, and the quality that denoise writes:
// median, and for fandisk the mean within 1 s_d of a crease over the mean on faces
// (>= 3 s_d). Distances in s_d of the clean samples.
int noise_report(const Args& a, std::size_t n, std::uint64_t seed) {
  const std::string shape_name = str(a, "shape", "sphere");
  const double alpha = num(a, "noise", 0.5);
  const Shape& shape = shape_by_name(shape_name);
  const NoisyCase input = make_sampled_case(shape, n, alpha, seed);
  const SmoothParams params = params_from(a);
  const double sd = input.sd;
  EvaluateOptions eo;
  eo.sd = sd;
  auto sigma_of = [&](const Points& pts, int k) {
    const NeighborTable t = build_neighbors(pts, k);
    return noise_level(jet_noise_samples(pts, t, params.jets));
  };
  const int k0 = params.neighbors.k;
  const NeighborTable t0 = build_neighbors(input.noisy, k0);
  const double ratio0 = noise_level(jet_noise_samples(input.noisy, t0, params.jets)) /
                        tangent_sampling_distance(input.noisy, t0);
  const int k = detail::adapt_neighbors_to_noise(params, ratio0, n);
  std::printf("%s %.1f s_d, %zu points, seed %llu, k %d (pass k %d)\n", shape_name.c_str(), alpha,
              n, (unsigned long long)seed, k0, k);
  std::printf("  scan:       sigma_n %.4f s_d, true noise %.4f s_d (x%.3f)\n",
              sigma_of(input.noisy, k) / sd, input.sigma / sd,
              sigma_of(input.noisy, k) / input.sigma);
  auto backend = make_reference_backend({});
  Cloud first;
  first.positions = input.noisy;
  drifting_pass(first, params, *backend);
  const double resid = evaluate(first.positions, {}, shape, eo).rms_sd;
  const NoiseSamples second =
      jet_noise_samples(first.positions, build_neighbors(first.positions, k), params.jets);
  const double s1 = noise_level(second.residual) / sd, c1 = offset_level(second.offset) / sd;
  std::printf(
      "  pass 2 in:  sigma_n %.4f s_d, offset level (range widths) %.4f s_d, true residual (RMS) "
      "%.4f s_d (sigma_n x%.3f)\n",
      s1, c1, resid, s1 / resid);
  if (shape_name == "sphere") {
    // How much of that residual is scatter about the neighbourhood (what a jet cannot
    // follow): the signed radial error minus its Gaussian-weighted mean over the pass's
    // k neighbours (the weights of §3), against the smooth part (that mean).
    const NeighborTable t = build_neighbors(first.positions, k);
    std::vector<double> d(first.positions.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = first.positions[i].norm() - 0.5;
    double smooth2 = 0, local2 = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      const Index* row = t.row(i);
      double r2 = 0;
      for (int m = 0; m < k; ++m)
        r2 =
            std::max(r2, (first.positions[std::size_t(row[m])] - first.positions[i]).squaredNorm());
      double sw = 0, sd_w = 0;
      for (int m = 0; m < k; ++m) {
        const double w =
            r2 > 0
                ? std::exp(
                      -(first.positions[std::size_t(row[m])] - first.positions[i]).squaredNorm() /
                      r2)
                : 1.0;
        sw += w;
        sd_w += w * d[std::size_t(row[m])];
      }
      const double mean = sd_w / sw;
      smooth2 += mean * mean;
      local2 += (d[i] - mean) * (d[i] - mean);
    }
    const double nn = double(d.size());
    std::printf(
        "  sphere:     radial error, neighbourhood mean (smooth part) RMS %.4f s_d, scatter about "
        "it RMS %.4f s_d\n",
        std::sqrt(smooth2 / nn) / sd, std::sqrt(local2 / nn) / sd);
  }
  Cloud cloud;
  cloud.positions = input.noisy;
  denoise(cloud, params, *backend);
  const Metrics out = evaluate(cloud.positions, cloud.normals, shape, eo);
  std::vector<double> q = cloud.quality;
  double qmean = 0;
  for (double v : q) qmean += v / double(q.size());
  std::printf("  denoise:    rms_out %.4f s_d, quality median %.3f mean %.3f\n", out.rms_sd,
              quantile(q, 0.5), qmean);
  if (shape_name == "fandisk") {
    const auto creases =
        crease_segments(read_mesh(std::string(PJ_SHARED_DATA_DIR) + "/meshes/fandisk.off"));
    double near = 0, face = 0;
    std::size_t nn = 0, nf = 0;
    for (std::size_t i = 0; i < input.clean.size(); ++i) {
      double d = 1e300;
      for (const auto& [s, e] : creases) {
        const Vec3 se = e - s;
        const double t = std::clamp((input.clean[i] - s).dot(se) / se.squaredNorm(), 0.0, 1.0);
        d = std::min(d, (input.clean[i] - (s + t * se)).norm());
      }
      if (d <= sd) {
        near += cloud.quality[i];
        ++nn;
      }
      if (d >= 3 * sd) {
        face += cloud.quality[i];
        ++nf;
      }
    }
    near /= double(nn);
    face /= double(nf);
    std::printf("  fandisk:    quality within 1 s_d of a crease %.3f, on faces %.3f, ratio %.3f\n",
                near, face, near / face);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sweep_defaults run|sweep|rule|heldout|noise [key=value ...]\n");
    return 2;
  }
  const std::string mode = argv[1];
  Args a = parse(argc, argv, 2);
  const std::size_t n = std::size_t(num(a, "n", mode == "run" ? 20000 : 40000));
  const std::uint64_t seed = std::uint64_t(num(a, "seed", 7));
  if (mode == "run") {
    const Measure m =
        run_case(str(a, "shape", "box"), n, num(a, "noise", 0.5), seed, str(a, "preset", "denoise"),
                 params_from(a), num(a, "clean_truth", 0) != 0);
    std::string label;
    for (auto& [k, v] : a) label += k + "=" + v + " ";
    print_measure(label.c_str(), m);
    return 0;
  }
  if (mode == "noise") return noise_report(a, n, seed);
  const Args base;  // sweep rows start from the library defaults
  std::printf("%zu points per case, denoise preset, reference backend\n\n", n);
  if (mode == "sweep") {
    run_table(pick(kSweepConfigs, a), kTuningCases, n, base);
    return 0;
  }
  if (mode == "rule") {
    run_table(pick(kRuleConfigs, a), kRuleCases, n, base);
    return 0;
  }
  if (mode == "heldout") {
    run_table({{"defaults", ""}, {"paper profile", "profile=paper"}}, kHeldOutCases, n, base);
    return 0;
  }
  std::fprintf(stderr, "unknown mode '%s'\n", mode.c_str());
  return 2;
}
