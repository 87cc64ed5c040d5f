// The peer comparison (issue 6, SPEC 12): the same noisy inputs through CGAL, PCL and
// pointjet, one table of time and accuracy against the clean mesh.
//
//   peers [--points N] [--noise 0.2,0.5,1.0] [--meshes fandisk,armadillo] [--no-vertex]
//         [--methods prefix,prefix,...] [--data DIR] [--scale]
//
// Cases: N points sampled uniformly from each mesh, Gaussian noise alpha * s_d (s_d of
// the clean samples, SPEC 9), seed 1 + 100 * mesh + 10 * noise index; plus the vertex
// protocol (vertices + 0.2 x mean edge length, seed 1 + 100 * mesh + 9); --scale adds
// 1,000,000 points from armadillo at 0.5 s_d. Every row of a case gets the same input.
#include <pointjet/errors.hpp>
#include <pointjet/eval.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>

#include "peer_methods.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace pointjet;
using peers::PeerResult;

namespace {

struct Options {
  std::size_t points = 100000;
  std::vector<double> noise = {0.2, 0.5, 1.0};
  std::vector<std::string> meshes = {"fandisk", "armadillo"};
  std::vector<std::string> methods;  // prefixes; empty = all
  bool vertex = true;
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
    else if (a == "--data")
      o.data = value();
    else if (a == "--no-vertex")
      o.vertex = false;
    else if (a == "--scale")
      o.scale = true;
    else
      throw InputError("unknown option " + a +
                       " (see the comment at the top of bench/peers/peers.cpp)");
  }
  return o;
}

struct Case {
  std::string name;
  NoisyCase input;
  const Shape* surface;
};

struct Method {
  std::string name;
  std::function<PeerResult(const Case&)> run;
};

// pointjet's denoise preset on a backend made once (OpenCL programs are built before
// timing: a warm-up run on a small sphere).
Method pointjet_method(const std::string& name, Profile profile, BackendKind kind) {
  auto backend = std::make_shared<std::unique_ptr<Backend>>();
  return {name, [=](const Case& c) {
            PeerResult r;
            try {
              BackendOptions bo;
              bo.kind = kind;
              if (!*backend) {
                *backend = kind == BackendKind::OpenCL ? make_opencl_backend(bo)
                                                       : make_reference_backend(bo);
                Cloud warm;
                warm.positions = make_sphere()->sample(5000, 1).points;
                denoise(warm, preset_params(profile), **backend);
              }
              Cloud cloud;
              cloud.positions = c.input.noisy;
              const auto t0 = std::chrono::steady_clock::now();
              const Report rep = denoise(cloud, preset_params(profile), **backend);
              r.seconds =
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
          }};
}

std::vector<Method> all_methods() {
  std::vector<Method> m;
  // The input, with the true normals of the clean samples: its normal error is the floor
  // that SPEC 9's closest-face normal sets at this noise (the noisy point's closest face
  // is often a neighbour of its own, a few degrees off on tessellated curved parts).
  m.push_back({"input", [](const Case& c) {
                 PeerResult r;
                 r.points = c.input.noisy;
                 r.normals = c.input.clean_normals;
                 r.note = "the noisy input; normals: the clean samples' true normals";
                 return r;
               }});
  for (int k : {25, 50})
    m.push_back({"cgal-jet-k" + std::to_string(k),
                 [k](const Case& c) { return peers::cgal_jet_smooth(c.input.noisy, k); }});
  for (int k : {25, 50})
    m.push_back({"cgal-bilateral-k" + std::to_string(k), [k](const Case& c) {
                   return peers::cgal_bilateral_smooth(c.input.noisy, k, 25.0, 3);
                 }});
  if (peers::have_pcl())
    for (double r : {2.8, 4.0}) {
      char name[32];
      std::snprintf(name, sizeof name, "pcl-mls-%.1fsd", r);
      m.push_back(
          {name, [r](const Case& c) { return peers::pcl_mls(c.input.noisy, r * c.input.sd); }});
    }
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
  return name.rfind("cgal", 0) == 0 || name.rfind("pcl", 0) == 0;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  std::vector<Method> methods;
  for (auto& m : all_methods())
    if (selected(o, m.name)) methods.push_back(std::move(m));

  std::printf("peers: sampled cases of %zu points, %u hardware threads, PCL %s\n\n", o.points,
              std::thread::hardware_concurrency(), peers::have_pcl() ? "found" : "not found");
  std::printf(
      "| method | case | points | time (s) | us/point | RMS (s_d) | max (s_d) | normal mean (deg) "
      "| normal p95 (deg) | note |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
  std::fflush(stdout);

  // Best RMS of the peers and of pointjet's robust reference path, per case.
  std::vector<std::string> case_order;
  std::map<std::string, std::pair<std::string, double>> best_peer;
  std::map<std::string, std::map<std::string, double>> pointjet_rms;  // case -> method -> RMS
  std::vector<std::string> pointjet_methods;

  auto run_case = [&](const Case& c) {
    case_order.push_back(c.name);
    for (const Method& m : methods) {
      const PeerResult r = m.run(c);
      if (r.points.empty()) {
        std::printf("| %s | %s | 0 | | | | | | | %s |\n", m.name.c_str(), c.name.c_str(),
                    table_cell(r.note).c_str());
        std::fflush(stdout);
        continue;
      }
      EvaluateOptions eo;
      eo.sd = c.input.sd;
      const Metrics mt = evaluate(r.points, r.normals, *c.surface, eo);
      const double us = r.seconds * 1e6 / double(c.input.noisy.size());
      char normal_mean[32] = "", normal_p95[32] = "";
      if (mt.has_normals) {
        std::snprintf(normal_mean, sizeof normal_mean, "%.2f", mt.normal_mean_deg);
        std::snprintf(normal_p95, sizeof normal_p95, "%.2f", mt.normal_p95_deg);
      }
      std::printf("| %s | %s | %zu | %.3f | %.2f | %.4f | %.3f | %s | %s | %s |\n", m.name.c_str(),
                  c.name.c_str(), r.points.size(), r.seconds, us, mt.rms_sd, mt.max_sd, normal_mean,
                  normal_p95, table_cell(r.note).c_str());
      std::fflush(stdout);
      if (is_peer(m.name) && (!best_peer.count(c.name) || mt.rms_sd < best_peer[c.name].second))
        best_peer[c.name] = {m.name, mt.rms_sd};
      if (m.name.rfind("pointjet", 0) == 0) {
        pointjet_rms[c.name][m.name] = mt.rms_sd;
        if (std::find(pointjet_methods.begin(), pointjet_methods.end(), m.name) ==
            pointjet_methods.end())
          pointjet_methods.push_back(m.name);
      }
    }
  };

  for (std::size_t mi = 0; mi < o.meshes.size(); ++mi) {
    const std::string path = o.data + "/" + o.meshes[mi] + ".off";
    const Mesh mesh = read_mesh(path);
    const auto surface = make_mesh_surface(mesh);
    for (std::size_t ni = 0; ni < o.noise.size(); ++ni) {
      char name[64];
      std::snprintf(name, sizeof name, "%s %.1f s_d", o.meshes[mi].c_str(), o.noise[ni]);
      run_case({name, make_sampled_case(*surface, o.points, o.noise[ni], 1 + 100 * mi + 10 * ni),
                surface.get()});
    }
    if (o.vertex)
      run_case({o.meshes[mi] + " vertices", make_vertex_case(mesh, 0.2, 1 + 100 * mi + 9),
                surface.get()});
    if (o.scale && o.meshes[mi] == "armadillo")
      run_case(
          {"armadillo 1M 0.5 s_d", make_sampled_case(*surface, 1000000, 0.5, 7), surface.get()});
  }

  // RMS of each pointjet row over the best peer's (SPEC 12: below 1 on every case, aim 0.7).
  if (!best_peer.empty()) {
    std::printf("\n| case | best peer | its RMS (s_d) |");
    for (const auto& m : pointjet_methods) std::printf(" %s / best |", m.c_str());
    std::printf("\n|---|---|---:|");
    for (std::size_t i = 0; i < pointjet_methods.size(); ++i) std::printf("---:|");
    std::printf("\n");
    for (const auto& c : case_order) {
      if (!best_peer.count(c)) continue;
      const auto& [name, rms] = best_peer[c];
      std::printf("| %s | %s | %.4f |", c.c_str(), name.c_str(), rms);
      for (const auto& m : pointjet_methods) {
        if (pointjet_rms[c].count(m))
          std::printf(" %.3f |", pointjet_rms[c][m] / rms);
        else
          std::printf(" |");
      }
      std::printf("\n");
    }
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "peers: %s\n", e.what());
  return 1;
}
