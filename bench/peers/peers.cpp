// The peer comparison: the same noisy inputs through CGAL, PCL, Open3D and pointjet, one
// table of time and accuracy against the clean mesh, then pointjet's ratio to the best
// peer per case, their geometric means and one table per class of shape.
//
//   peers [--points N] [--noise 0.2,0.5,1.0] [--meshes fandisk,armadillo,...] [--vertex]
//         [--no-thin] [--methods prefix,prefix,...] [--headline METHOD] [--data DIR]
//         [--python PYTHON] [--summary FILE] [--scale]
//
// Cases: N points sampled uniformly from each mesh, Gaussian noise alpha * s_d (s_d of
// the clean samples), seed 1 + 100 * m + 10 * l, where m is the mesh's place in the
// development set below and l the level's place in 0.2, 0.5, 1.0 (so a case is the same
// whichever meshes and levels run). They run level by level; --summary FILE rewrites the
// summary of the finished cases after each one. --meshes
// defaults to every development mesh found in the data folder. Held out of the means and
// reported apart: a thin slab (half of its surface within 3 h of the other side, h the
// sample spacing; --no-thin drops it), the vertex protocol (--vertex: vertices + 0.2 x
// mean edge length) and --scale (1,000,000 points from armadillo at 0.5 s_d). Every row
// of a case gets the same input.
//
// Peers and their settings (each peer's best setting per case is what pointjet meets):
// CGAL jet_smooth_point_set k 25 / 50, CGAL bilateral_smooth_point_set k 25 / 50, PCL
// MLS radius 2.8 / 4 s_d (when PCL was found at build time), Open3D smooth_mls and
// smooth_bilateral at the settings of open3d_peers.py (when PYTHON imports open3d).
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>

#include "peer_methods.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace pointjet;
using peers::NamedResult;
using peers::PeerResult;

namespace {

// The development set, in the order that fixes each mesh's seeds, with its class.
struct DevMesh {
  const char* name;
  const char* cls;
};
constexpr DevMesh kDevSet[] = {
    {"fandisk", "CAD"},
    {"armadillo", "organic, fine detail"},
    {"man", "thin parts"},
    {"dino", "thin parts"},
    {"bones", "thin parts"},
    {"boeing", "thin parts"},
    {"refined_elephant", "organic, fine detail"},
    {"bull", "organic, fine detail"},
    {"cheese", "CAD"},
    {"turbine", "CAD"},
    {"couplingdown", "CAD"},
    {"mech-holes-shark", "CAD"},
};
constexpr const char* kClasses[] = {"CAD", "organic, fine detail", "thin parts"};
constexpr const char* kHeldOut = "held out";

struct Options {
  std::size_t points = 100000;
  std::vector<double> noise = {0.2, 0.5, 1.0};
  std::vector<std::string> meshes;   // empty = every development mesh in `data`
  std::vector<std::string> methods;  // prefixes; empty = all
  std::string headline = "pointjet-robust-opencl";
  std::string python = "python3";
  std::string summary;  // rewritten after every case when set
  bool vertex = false;
  bool thin = true;
  bool scale = false;
  std::string data = std::string(PJ_SHARED_DATA_DIR) + "/meshes";
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--points")
      o.points = std::stoul(value());
    else if (a == "--noise") {
      o.noise.clear();
      for (const auto& s : split(value())) o.noise.push_back(std::stod(s));
    } else if (a == "--meshes")
      o.meshes = split(value());
    else if (a == "--methods")
      o.methods = split(value());
    else if (a == "--headline")
      o.headline = value();
    else if (a == "--python")
      o.python = value();
    else if (a == "--summary")
      o.summary = value();
    else if (a == "--data")
      o.data = value();
    else if (a == "--vertex")
      o.vertex = true;
    else if (a == "--no-vertex")
      o.vertex = false;
    else if (a == "--no-thin")
      o.thin = false;
    else if (a == "--scale")
      o.scale = true;
    else
      throw InputError("unknown option " + a +
                       " (see the comment at the top of bench/peers/peers.cpp)");
  }
  if (o.points < 100) throw InputError("--points must be at least 100");
  if (o.noise.empty()) throw InputError("--noise needs at least one level");
  return o;
}

struct Case {
  std::string name;
  std::string cls;  // a development class, or kHeldOut
  NoisyCase input;
  const Shape* surface;
};

// A method gives one row per setting it runs (most run one).
struct Method {
  std::string name;
  std::function<std::vector<NamedResult>(const Case&)> run;
};

Method single(const std::string& name, std::function<PeerResult(const Case&)> run) {
  return {name, [name, run](const Case& c) { return std::vector<NamedResult>{{name, run(c)}}; }};
}

// pointjet's denoise preset on a backend made once (OpenCL programs are built before
// timing: a warm-up run on a small sphere).
Method pointjet_method(const std::string& name, Profile profile, BackendKind kind) {
  auto backend = std::make_shared<std::unique_ptr<Backend>>();
  return single(name, [=](const Case& c) {
    PeerResult r;
    try {
      BackendOptions bo;
      bo.kind = kind;
      if (!*backend) {
        *backend =
            kind == BackendKind::OpenCL ? make_opencl_backend(bo) : make_reference_backend(bo);
        Cloud warm;
        warm.positions = make_sphere()->sample(5000, 1).points;
        denoise(warm, preset_params(profile), **backend);
      }
      Cloud cloud;
      cloud.positions = c.input.noisy;
      const auto t0 = std::chrono::steady_clock::now();
      const Report rep = denoise(cloud, preset_params(profile), **backend);
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      r.points = std::move(cloud.positions);
      r.normals = std::move(cloud.normals);
      char note[160];
      std::snprintf(note, sizeof note, "%s; sigma_n/s_d %.2f", rep.backend.c_str(),
                    rep.noise_ratio);
      r.note = note;
    } catch (const std::exception& e) {
      r.note = std::string("failed: ") + e.what();
    }
    return r;
  });
}

std::vector<Method> all_methods(const Options& o) {
  std::vector<Method> m;
  // The input, with the true normals of the clean samples: its normal error is the floor
  // that the closest-face normal sets at this noise (the noisy point's closest face is
  // often a neighbour of its own, a few degrees off on tessellated curved parts).
  m.push_back(single("input", [](const Case& c) {
    PeerResult r;
    r.points = c.input.noisy;
    r.normals = c.input.clean_normals;
    r.note = "the noisy input; normals: the clean samples' true normals";
    return r;
  }));
  for (int k : {25, 50})
    m.push_back(single("cgal-jet-k" + std::to_string(k),
                       [k](const Case& c) { return peers::cgal_jet_smooth(c.input.noisy, k); }));
  for (int k : {25, 50})
    m.push_back(single("cgal-bilateral-k" + std::to_string(k), [k](const Case& c) {
      return peers::cgal_bilateral_smooth(c.input.noisy, k, 25.0, 3);
    }));
  if (peers::have_pcl())
    for (double r : {2.8, 4.0}) {
      char name[32];
      std::snprintf(name, sizeof name, "pcl-mls-%.1fsd", r);
      m.push_back(single(
          name, [r](const Case& c) { return peers::pcl_mls(c.input.noisy, r * c.input.sd); }));
    }
  const std::string python = o.python;
  m.push_back({"o3d", [python](const Case& c) {
                 return peers::open3d_smooth(c.input.noisy, c.input.sd, c.input.sigma, python);
               }});
  m.push_back(pointjet_method("pointjet-robust-cpu", Profile::Robust, BackendKind::Reference));
  m.push_back(pointjet_method("pointjet-robust-opencl", Profile::Robust, BackendKind::OpenCL));
  m.push_back(pointjet_method("pointjet-paper-cpu", Profile::Paper, BackendKind::Reference));
  m.push_back(pointjet_method("pointjet-paper-opencl", Profile::Paper, BackendKind::OpenCL));
  return m;
}

bool selected(const Options& o, const std::string& name) {
  if (o.methods.empty()) return true;
  return std::any_of(o.methods.begin(), o.methods.end(),
                     [&](const std::string& p) { return name.rfind(p, 0) == 0; });
}

// One line, no pipes, at most 160 characters: error messages carry build logs.
std::string table_cell(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '|') ch = ' ';
  return s.size() > 160 ? s.substr(0, 157) + "..." : s;
}

bool is_peer(const std::string& name) {
  return name.rfind("cgal", 0) == 0 || name.rfind("pcl", 0) == 0 || name.rfind("o3d", 0) == 0;
}
bool is_pointjet(const std::string& name) { return name.rfind("pointjet", 0) == 0; }

// A closed slab 4 x 1 whose first three quarters are `thin` thick and whose last quarter
// is 1 thick: the top and bottom of the thin part (half of the area) face each other
// across `thin`. Quads as pairs of triangles; the distance and sampling need no shared
// vertices.
Mesh stepped_slab(double thin) {
  Mesh m;
  auto quad = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
    const Index i = Index(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, b, c, d});
    m.faces.push_back({i, i + 1, i + 2});
    m.faces.push_back({i, i + 2, i + 3});
  };
  const double t = thin;
  quad({0, 0, 0}, {4, 0, 0}, {4, 1, 0}, {0, 1, 0});  // bottom
  quad({0, 0, t}, {3, 0, t}, {3, 1, t}, {0, 1, t});  // top of the thin part
  quad({3, 0, 1}, {4, 0, 1}, {4, 1, 1}, {3, 1, 1});  // top of the thick part
  quad({3, 0, t}, {3, 1, t}, {3, 1, 1}, {3, 0, 1});  // the step
  quad({0, 0, 0}, {0, 1, 0}, {0, 1, t}, {0, 0, t});  // thin end
  quad({4, 0, 0}, {4, 1, 0}, {4, 1, 1}, {4, 0, 1});  // thick end
  for (double y : {0.0, 1.0}) {
    quad({0, y, 0}, {3, y, 0}, {3, y, t}, {0, y, t});
    quad({3, y, 0}, {4, y, 0}, {4, y, 1}, {3, y, 1});
  }
  return m;
}

// What the summary needs of one evaluated row.
struct RowRecord {
  std::string name;
  double rms = NAN, p95 = NAN, mean = NAN, seconds = 0;
  std::size_t points = 0;
};
struct CaseRecord {
  std::string name, cls;
  std::vector<RowRecord> rows;
  const RowRecord* find(const std::string& name) const {
    for (const auto& r : rows)
      if (r.name == name) return &r;
    return nullptr;
  }
  // The peer row with the least RMS (by_p95: the least normal p95), or null.
  const RowRecord* best_peer(bool by_p95) const {
    const RowRecord* best = nullptr;
    for (const auto& r : rows) {
      if (!is_peer(r.name)) continue;
      const double v = by_p95 ? r.p95 : r.rms;
      if (std::isnan(v)) continue;
      if (!best || v < (by_p95 ? best->p95 : best->rms)) best = &r;
    }
    return best;
  }
};

double geometric_mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += std::log(x);
  return std::exp(s / double(v.size()));
}

std::string fixed(double v, int digits) {
  if (std::isnan(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// One Markdown table: per case the input's RMS, the best peer by RMS and by normal p95,
// the headline row's figures and its ratios to them.
void print_class_table(std::FILE* out, const std::vector<CaseRecord>& cases, const std::string& cls,
                       const std::string& headline) {
  std::fprintf(
      out,
      "\n| case | input RMS | best peer (RMS) | its RMS | %s RMS | RMS ratio | best peer (p95) | "
      "its p95 | %s p95 | p95 ratio | %s RMS / input RMS |\n",
      headline.c_str(), headline.c_str(), headline.c_str());
  std::fprintf(out, "|---|---:|---|---:|---:|---:|---|---:|---:|---:|---:|\n");
  for (const auto& c : cases) {
    if (c.cls != cls) continue;
    const RowRecord* in = c.find("input");
    const RowRecord* pj = c.find(headline);
    const RowRecord* br = c.best_peer(false);
    const RowRecord* bn = c.best_peer(true);
    const double pj_rms = pj ? pj->rms : NAN, pj_p95 = pj ? pj->p95 : NAN;
    const double in_rms = in ? in->rms : NAN;
    std::fprintf(out, "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s%s |\n",
                 c.name.c_str(), fixed(in_rms, 4).c_str(), br ? br->name.c_str() : "",
                 fixed(br ? br->rms : NAN, 4).c_str(), fixed(pj_rms, 4).c_str(),
                 fixed(br ? pj_rms / br->rms : NAN, 3).c_str(), bn ? bn->name.c_str() : "",
                 fixed(bn ? bn->p95 : NAN, 2).c_str(), fixed(pj_p95, 2).c_str(),
                 fixed(bn ? pj_p95 / bn->p95 : NAN, 3).c_str(), fixed(pj_rms / in_rms, 3).c_str(),
                 pj_rms > in_rms ? " **further than the input**" : "");
  }
}

void print_summary(std::FILE* out, const std::vector<CaseRecord>& cases,
                   const std::string& headline) {
  std::fprintf(out, "\n## Summary: %s against the best peer per case\n", headline.c_str());
  std::fprintf(
      out,
      "\nBest peer: the least RMS (or the least normal p95) over every peer row and setting of "
      "the case. A ratio below 1 is pointjet ahead.\n");
  std::vector<std::string> classes(std::begin(kClasses), std::end(kClasses));
  for (const auto& c : cases)
    if (c.cls != kHeldOut && std::find(classes.begin(), classes.end(), c.cls) == classes.end())
      classes.push_back(c.cls);
  for (const auto& cls : classes) {
    if (std::none_of(cases.begin(), cases.end(), [&](const auto& c) { return c.cls == cls; }))
      continue;
    std::fprintf(out, "\n### %s\n", cls.c_str());
    print_class_table(out, cases, cls, headline);
  }

  // Geometric means over the development cases, all and per class.
  auto means_header = [out](const char* title) {
    std::fprintf(out, "\n### %s\n\n", title);
    std::fprintf(
        out,
        "| cases | n | RMS ratio (geometric mean) | normal p95 ratio (geometric mean) | worst RMS "
        "ratio | worst p95 ratio |\n");
    std::fprintf(out, "|---|---:|---:|---:|---|---|\n");
  };
  means_header("Geometric means of the ratios (development cases)");
  auto means = [&](const std::string& label, const std::function<bool(const CaseRecord&)>& in) {
    std::vector<double> rms, p95;
    std::string worst_rms, worst_p95;
    double wr = 0, wp = 0;
    for (const auto& c : cases) {
      if (!in(c)) continue;
      const RowRecord* pj = c.find(headline);
      const RowRecord* br = c.best_peer(false);
      const RowRecord* bn = c.best_peer(true);
      if (!pj) continue;
      if (br && !std::isnan(pj->rms)) {
        rms.push_back(pj->rms / br->rms);
        if (rms.back() > wr) wr = rms.back(), worst_rms = c.name;
      }
      if (bn && !std::isnan(pj->p95)) {
        p95.push_back(pj->p95 / bn->p95);
        if (p95.back() > wp) wp = p95.back(), worst_p95 = c.name;
      }
    }
    if (rms.empty() && p95.empty()) return;
    std::fprintf(out, "| %s | %zu | %s | %s | %s %s | %s %s |\n", label.c_str(), rms.size(),
                 fixed(geometric_mean(rms), 3).c_str(), fixed(geometric_mean(p95), 3).c_str(),
                 worst_rms.c_str(), fixed(wr, 3).c_str(), worst_p95.c_str(), fixed(wp, 3).c_str());
  };
  means("all development cases", [](const CaseRecord& c) { return c.cls != kHeldOut; });
  for (const auto& cls : classes) means(cls, [&](const CaseRecord& c) { return c.cls == cls; });

  if (std::any_of(cases.begin(), cases.end(), [](const auto& c) { return c.cls == kHeldOut; })) {
    std::fprintf(out, "\n### Held out (not in the means)\n");
    print_class_table(out, cases, kHeldOut, headline);
    means_header("Geometric means of the held-out ratios");
    means("held out", [](const CaseRecord& c) { return c.cls == kHeldOut; });
  }

  // Time per row, over the development cases.
  std::fprintf(out, "\n### Time per row (development cases)\n\n");
  std::fprintf(out, "| row | cases | mean time (s) | max time (s) | mean us/point |\n");
  std::fprintf(out, "|---|---:|---:|---:|---:|\n");
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::pair<double, std::size_t>>> times;
  for (const auto& c : cases) {
    if (c.cls == kHeldOut) continue;
    for (const auto& r : c.rows) {
      if (r.name == "input") continue;
      if (!times.count(r.name)) order.push_back(r.name);
      times[r.name].push_back({r.seconds, r.points});
    }
  }
  for (const auto& name : order) {
    double sum = 0, mx = 0, us = 0;
    for (const auto& [s, n] : times[name]) {
      sum += s;
      mx = std::max(mx, s);
      us += s * 1e6 / double(std::max<std::size_t>(n, 1));
    }
    const double n = double(times[name].size());
    std::fprintf(out, "| %s | %zu | %.3f | %.3f | %.2f |\n", name.c_str(), times[name].size(),
                 sum / n, mx, us / n);
  }
}

}  // namespace

int main(int argc, char** argv) try {
  Options o = parse(argc, argv);
  if (o.meshes.empty())
    for (const auto& d : kDevSet)
      if (std::filesystem::exists(o.data + "/" + d.name + ".off")) o.meshes.push_back(d.name);

  std::vector<Method> methods;
  for (auto& m : all_methods(o))
    if (selected(o, m.name)) methods.push_back(std::move(m));
  std::string open3d_status = "not selected";
  if (std::any_of(methods.begin(), methods.end(), [](const auto& m) { return m.name == "o3d"; })) {
    open3d_status = peers::open3d_unavailable(o.python);
    if (!open3d_status.empty()) {
      std::fprintf(stderr, "peers: Open3D rows skipped: %s\n", open3d_status.c_str());
      methods.erase(std::remove_if(methods.begin(), methods.end(),
                                   [](const auto& m) { return m.name == "o3d"; }),
                    methods.end());
    } else {
      open3d_status = "found (" + o.python + ")";
    }
  }
  std::string headline = o.headline;
  if (std::none_of(methods.begin(), methods.end(),
                   [&](const auto& m) { return m.name == headline; })) {
    const auto it = std::find_if(methods.begin(), methods.end(),
                                 [](const auto& m) { return is_pointjet(m.name); });
    headline = it == methods.end() ? "" : it->name;
  }

  std::printf("peers: sampled cases of %zu points, %u hardware threads, PCL %s, Open3D %s\n\n",
              o.points, std::thread::hardware_concurrency(),
              peers::have_pcl() ? "found" : "not found", open3d_status.c_str());
  std::printf(
      "| method | case | points | time (s) | us/point | RMS (s_d) | max (s_d) | normal mean (deg) "
      "| normal p95 (deg) | note |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
  std::fflush(stdout);

  std::vector<CaseRecord> records;
  std::vector<std::string> pointjet_methods;

  auto run_case = [&](const Case& c) {
    CaseRecord rec{c.name, c.cls, {}};
    for (const Method& m : methods) {
      for (const NamedResult& row : m.run(c)) {
        const PeerResult& r = row.result;
        if (r.points.empty()) {
          std::printf("| %s | %s | 0 | | | | | | | %s |\n", row.name.c_str(), c.name.c_str(),
                      table_cell(r.note).c_str());
          std::fflush(stdout);
          continue;
        }
        EvaluateOptions eo;
        eo.sd = c.input.sd;
        const Metrics mt = evaluate(r.points, r.normals, *c.surface, eo);
        const double us = r.seconds * 1e6 / double(c.input.noisy.size());
        std::printf("| %s | %s | %zu | %.3f | %.2f | %.4f | %.3f | %s | %s | %s |\n",
                    row.name.c_str(), c.name.c_str(), r.points.size(), r.seconds, us, mt.rms_sd,
                    mt.max_sd, mt.has_normals ? fixed(mt.normal_mean_deg, 2).c_str() : "",
                    mt.has_normals ? fixed(mt.normal_p95_deg, 2).c_str() : "",
                    table_cell(r.note).c_str());
        std::fflush(stdout);
        RowRecord rr;
        rr.name = row.name;
        rr.rms = mt.rms_sd;
        rr.points = r.points.size();
        rr.seconds = r.seconds;
        if (mt.has_normals) rr.mean = mt.normal_mean_deg, rr.p95 = mt.normal_p95_deg;
        rec.rows.push_back(rr);
        if (is_pointjet(row.name) && std::find(pointjet_methods.begin(), pointjet_methods.end(),
                                               row.name) == pointjet_methods.end())
          pointjet_methods.push_back(row.name);
      }
    }
    // A line per finished case on stderr, to follow a long run.
    const RowRecord* pj = rec.find(headline);
    const RowRecord* br = rec.best_peer(false);
    const RowRecord* bn = rec.best_peer(true);
    std::fprintf(stderr, "peers: %s done: best peer %s RMS %s, p95 %s %s; %s RMS %s p95 %s\n",
                 c.name.c_str(), br ? br->name.c_str() : "-", fixed(br ? br->rms : NAN, 4).c_str(),
                 bn ? bn->name.c_str() : "-", fixed(bn ? bn->p95 : NAN, 2).c_str(),
                 headline.c_str(), fixed(pj ? pj->rms : NAN, 4).c_str(),
                 fixed(pj ? pj->p95 : NAN, 2).c_str());
    records.push_back(std::move(rec));
    if (!o.summary.empty() && !headline.empty()) {
      // The summary of the cases so far, so that a run stopped early still has one.
      const std::string tmp = o.summary + ".tmp";
      if (std::FILE* f = std::fopen(tmp.c_str(), "w")) {
        std::fprintf(f, "(%zu cases finished)\n", records.size());
        print_summary(f, records, headline);
        std::fclose(f);
        std::rename(tmp.c_str(), o.summary.c_str());
      }
    }
  };

  auto class_of = [](const std::string& mesh) -> std::pair<std::string, int> {
    for (std::size_t i = 0; i < std::size(kDevSet); ++i)
      if (mesh == kDevSet[i].name) return {kDevSet[i].cls, int(i)};
    return {"other", -1};
  };
  // Noise-major, so that a run stopped early has every mesh at the first levels. A case's
  // seed depends on its mesh and noise level only, not on the order they run in.
  constexpr double kNoiseLevels[] = {0.2, 0.5, 1.0};
  auto noise_index = [&](std::size_t ni) -> std::uint64_t {
    for (std::size_t i = 0; i < std::size(kNoiseLevels); ++i)
      if (o.noise[ni] == kNoiseLevels[i]) return i;
    return std::size(kNoiseLevels) + ni;
  };
  std::vector<Mesh> meshes;
  std::vector<std::unique_ptr<Shape>> surfaces;
  std::vector<std::pair<std::string, std::uint64_t>> mesh_class;
  for (std::size_t mi = 0; mi < o.meshes.size(); ++mi) {
    meshes.push_back(read_mesh(o.data + "/" + o.meshes[mi] + ".off"));
    surfaces.push_back(make_mesh_surface(meshes.back()));
    const auto [cls, dev_index] = class_of(o.meshes[mi]);
    // Meshes outside the development set take seeds after it.
    mesh_class.push_back(
        {cls, dev_index >= 0 ? std::uint64_t(dev_index) : std::size(kDevSet) + mi});
  }
  // Thickness 1.5 h, h = sqrt(area / points) the sample spacing: within 3 h (and within
  // 3 s_d) of the other side, so a k = 25 neighbourhood (radius about 2.8 h) crosses.
  const double slab_area = 12.0;  // to first order in the thickness
  const double slab_thickness = 1.5 * std::sqrt(slab_area / double(o.points));
  const auto slab = make_mesh_surface(stepped_slab(slab_thickness));
  for (std::size_t ni = 0; ni < o.noise.size(); ++ni) {
    const std::uint64_t n = noise_index(ni);
    for (std::size_t mi = 0; mi < o.meshes.size(); ++mi) {
      char name[96];
      std::snprintf(name, sizeof name, "%s %.1f s_d", o.meshes[mi].c_str(), o.noise[ni]);
      const std::uint64_t m = mesh_class[mi].second;
      run_case({name, mesh_class[mi].first,
                make_sampled_case(*surfaces[mi], o.points, o.noise[ni], 1 + 100 * m + 10 * n),
                surfaces[mi].get()});
    }
    if (o.thin) {
      NoisyCase input = make_sampled_case(*slab, o.points, o.noise[ni], 5001 + 10 * n);
      char name[96];
      std::snprintf(name, sizeof name, "thin slab (%.1f s_d thick) %.1f s_d",
                    slab_thickness / input.sd, o.noise[ni]);
      run_case({name, kHeldOut, std::move(input), slab.get()});
    }
  }
  for (std::size_t mi = 0; mi < o.meshes.size(); ++mi) {
    const std::uint64_t m = mesh_class[mi].second;
    if (o.vertex)
      run_case({o.meshes[mi] + " vertices", kHeldOut,
                make_vertex_case(meshes[mi], 0.2, 1 + 100 * m + 9), surfaces[mi].get()});
    if (o.scale && o.meshes[mi] == "armadillo")
      run_case({"armadillo 1M 0.5 s_d", kHeldOut, make_sampled_case(*surfaces[mi], 1000000, 0.5, 7),
                surfaces[mi].get()});
  }

  // RMS of each pointjet row over the best peer's (aim: below 0.7 on every case).
  if (std::any_of(records.begin(), records.end(),
                  [](const auto& c) { return c.best_peer(false); })) {
    std::printf("\n| case | best peer | its RMS (s_d) |");
    for (const auto& m : pointjet_methods) std::printf(" %s / best |", m.c_str());
    std::printf("\n|---|---|---:|");
    for (std::size_t i = 0; i < pointjet_methods.size(); ++i) std::printf("---:|");
    std::printf("\n");
    for (const auto& c : records) {
      const RowRecord* best = c.best_peer(false);
      if (!best) continue;
      std::printf("| %s | %s | %.4f |", c.name.c_str(), best->name.c_str(), best->rms);
      for (const auto& m : pointjet_methods) {
        const RowRecord* r = c.find(m);
        std::printf(" %s |", r ? fixed(r->rms / best->rms, 3).c_str() : "");
      }
      std::printf("\n");
    }
  }
  if (!headline.empty()) print_summary(stdout, records, headline);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "peers: %s\n", e.what());
  return 1;
}
