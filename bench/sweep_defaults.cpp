// The reproducible parameter sweep behind the defaults of filters.hpp / pipeline.hpp
// (docs/sweep.md). Plain program (no Google Benchmark).
//
//   sweep_defaults run shape=box n=20000 noise=0.5 [preset=denoise] [key=value ...]
//       one case, one line: RMS distance (in s_d) before/after, normal error mean/p95.
//   sweep_defaults sweep [n=20000]
//       the sweep grid on the tuning cases; prints the markdown table of docs/sweep.md.
//   sweep_defaults heldout [n=20000]
//       the held-back cases with the chosen defaults (never used for choosing).
//
// Parameter keys: profile k sigma_f theta pos curv rounds crease quality curvfilter adaptive
// frame robust_c passes. Cases: analytic shapes of shapes.hpp with exact distances; noise is
// Gaussian of sigma = noise x s_d, s_d by SPEC 0 on the clean samples.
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

std::unique_ptr<Shape> shape_by_name(const std::string& name) {
  if (name == "box") return make_box(Vec3(1.0, 0.8, 0.6));
  if (name == "rounded-box") return make_rounded_box(Vec3(1.0, 0.8, 0.6), 0.12);
  if (name == "sphere") return make_sphere(0.5);
  if (name == "torus") return make_torus(0.5, 0.2);
  if (name == "cylinder") return make_cylinder(0.3, 1.0);
  return make_shape(name);
}

PresetParams params_from(const Args& a) {
  PresetParams p = preset_params(str(a, "profile", "robust") == "paper" ? Profile::Paper : Profile::Robust);
  p.neighbors.k = int(num(a, "k", p.neighbors.k));
  p.jets.frame_iterations = int(num(a, "frame", p.jets.frame_iterations));
  p.jets.robust_c = num(a, "robust_c", p.jets.robust_c);
  FilterParams& f = p.filters;
  f.sigma_f = num(a, "sigma_f", f.sigma_f);
  f.sigma_theta_deg = num(a, "theta", f.sigma_theta_deg);
  f.sigma_position = num(a, "pos", f.sigma_position);
  f.sigma_position_normal = num(a, "npos", f.sigma_position_normal);
  f.anchor_width = num(a, "anchor", f.anchor_width);
  f.sigma_theta_point_deg = num(a, "ptheta", f.sigma_theta_point_deg);
  f.sigma_curvature = num(a, "curv", f.sigma_curvature);
  f.normal_iterations = int(num(a, "rounds", f.normal_iterations));
  f.crease_angle_deg = num(a, "crease", f.crease_angle_deg);
  f.use_quality = num(a, "quality", 1) != 0;
  f.filter_curvature = num(a, "curvfilter", 1) != 0;
  f.adaptive = num(a, "adaptive", 1) != 0;
  f.sigma_g_curvature = num(a, "g_curv", f.sigma_g_curvature);
  f.sigma_g_normal = num(a, "g_normal", f.sigma_g_normal);
  f.sigma_g_point = num(a, "g_point", f.sigma_g_point);
  p.passes = int(num(a, "passes", p.passes));
  return p;
}

struct Measure {
  double rms_in = 0, rms_out = 0;    // in units of s_d (clean)
  double nerr_mean = 0, nerr_p95 = 0;  // degrees, unoriented
  double noise_ratio = 0;            // measured sigma_n / s_d of the first pass
  double edge_p95[3] = {NAN, NAN, NAN};  // boxes: p95 normal error at 0-0.5, 0.5-1, 1-2 s_d from an edge
  double edge2_p95 = NAN, edge2_wrong = NAN;  // boxes: within 2 s_d: p95, fraction > 45 deg
  double seconds = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::size_t i = std::size_t(q * double(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(i), v.end());
  return v[i];
}

double rms_distance(const Shape& s, const Points& pts) {
  double sum = 0;
  for (const Vec3& p : pts) sum += s.distance(p) * s.distance(p);
  return std::sqrt(sum / double(pts.size()));
}

Measure run_case(const std::string& shape_name, std::size_t n, double noise, std::uint64_t seed,
                 const std::string& preset, const PresetParams& params, bool clean_truth = false) {
  auto shape = shape_by_name(shape_name);
  SurfaceSample clean = shape->sample(n, seed);
  const double sd = sampling_distance(build_neighbors(clean.points, params.neighbors.k));
  Cloud cloud;
  cloud.positions = clean.points;
  add_gaussian_noise(cloud.positions, noise * sd, seed + 1);
  Measure m;
  m.rms_in = rms_distance(*shape, cloud.positions) / sd;
  auto backend = make_reference_backend({});
  auto t0 = std::chrono::steady_clock::now();
  Report r;
  if (preset == "smooth")
    r = smooth(cloud, params, *backend);
  else if (preset == "enhance")
    r = enhance(cloud, params, *backend);
  else if (preset == "drift") {  // the first pass of denoise alone
    detail::validate_preset(cloud, params);
    detail::PassRunner runner(cloud, params, *backend, {});
    detail::PassPlan plan;
    plan.normals = NormalFilter::Noisy;
    plan.points = PointFilter::Drifting;
    runner.run(plan);
    r = runner.finish(cloud);
  } else if (preset == "jets")
    r = compute_jets(cloud, params, *backend);
  else if (preset == "jets-filtered") {
    PresetParams p = params;
    p.filter_jets = true;
    r = compute_jets(cloud, p, *backend);
  }
  else
    r = denoise(cloud, params, *backend);
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.noise_ratio = r.noise_ratio;
  m.rms_out = rms_distance(*shape, cloud.positions) / sd;
  std::vector<double> err(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // Clean truth: the normal of the sample the point came from (the filters keep the
    // correspondence); else SPEC 9's normal of the closest surface point.
    const Vec3 t = clean_truth ? clean.normals[i] : shape->normal_at_closest(cloud.positions[i]);
    const double c = std::min(1.0, std::abs(t.dot(cloud.normals[i])));
    err[i] = std::acos(c) * 180.0 / kPi;
  }
  double s = 0;
  for (double e : err) s += e;
  m.nerr_mean = s / double(err.size());
  m.nerr_p95 = quantile(err, 0.95);
  if (shape_name == "box") {
    const Vec3 h(0.5, 0.4, 0.3);
    std::vector<double> band[3], all;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      double d[3];
      const Vec3& p = clean_truth ? clean.points[i] : cloud.positions[i];
      for (int ax = 0; ax < 3; ++ax) d[ax] = std::abs(h[ax] - std::abs(p[ax]));
      std::sort(d, d + 3);
      const double e = d[1] / sd;
      if (e < 2) all.push_back(err[i]);
      if (e < 0.5) band[0].push_back(err[i]);
      else if (e < 1) band[1].push_back(err[i]);
      else if (e < 2) band[2].push_back(err[i]);
    }
    for (int b = 0; b < 3; ++b) m.edge_p95[b] = quantile(band[b], 0.95);
    m.edge2_p95 = quantile(all, 0.95);
    m.edge2_wrong = double(std::count_if(all.begin(), all.end(), [](double e) { return e > 45; })) / double(all.size());
  }
  return m;
}

void print_measure(const char* label, const Measure& m) {
  std::printf("%-40s rms_in %.4f rms_out %.4f (x%.3f) nerr mean %.2f p95 %.2f  noise %.3f  %.1fs\n",
              label, m.rms_in, m.rms_out, m.rms_out / m.rms_in, m.nerr_mean, m.nerr_p95,
              m.noise_ratio, m.seconds);
  if (!std::isnan(m.edge_p95[0]))
    std::printf("%-40s edge p95 by distance 0-0.5 / 0.5-1 / 1-2 s_d: %.1f %.1f %.1f; < 2 s_d: p95 %.1f, %.1f%% > 45 deg\n", "", m.edge_p95[0],
                m.edge_p95[1], m.edge_p95[2], m.edge2_p95, 100 * m.edge2_wrong);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sweep_defaults run|sweep|heldout [key=value ...]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const Args a = parse(argc, argv, 2);
  const std::size_t n = std::size_t(num(a, "n", 20000));
  const std::uint64_t seed = std::uint64_t(num(a, "seed", 7));
  if (mode == "run") {
    const Measure m = run_case(str(a, "shape", "box"), n, num(a, "noise", 0.5), seed,
                               str(a, "preset", "denoise"), params_from(a), num(a, "clean_truth", 0) != 0);
    std::string label;
    for (auto& [k, v] : a) label += k + "=" + v + " ";
    print_measure(label.c_str(), m);
    return 0;
  }
  std::fprintf(stderr, "unknown mode '%s'\n", mode.c_str());
  return 2;
}
