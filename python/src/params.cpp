// Python keyword <-> library field, one table. When the parameter structs change, this
// file is the only one of the module to update.
//
// Two layouts of the structs are mapped: the per-preset structs (DenoiseParams,
// SmoothParams, EnhanceParams, JetsParams; widths nested by profile; threads and progress
// in BackendOptions::run) and the single PresetParams with flat widths. The accessors
// below are the only lines that differ; the layout is told apart by the header that comes
// with the per-preset structs. Once one layout is gone, its branch can be deleted.
#include "params.hpp"

#include <pointjet/errors.hpp>

#include <nanobind/stl/string.h>

#include <cstdlib>
#include <functional>
#include <vector>

namespace nb = nanobind;

namespace pointjet::python {

struct Settings {
  Preset preset = Preset::Denoise;
  DenoiseParams denoise;
  SmoothParams smooth;
  EnhanceParams enhance;
  JetsParams jets;
  BackendOptions backend;

  // The fields every preset has, in this preset's struct.
  PresetParams& common() {
    switch (preset) {
      case Preset::Smooth:
        return smooth;
      case Preset::Enhance:
        return enhance;
      case Preset::Jets:
        return jets;
      case Preset::Denoise:
        break;
    }
    return denoise;
  }
};

void SettingsDeleter::operator()(Settings* s) const { delete s; }

namespace {

// ---- where each keyword lives ----------------------------------------------------------
double& sigma_theta(PresetParams& p) { return p.filters.robust.theta_deg; }
double& sigma_position(PresetParams& p) { return p.filters.robust.position; }
double& sigma_curvature(PresetParams& p) { return p.filters.robust.curvature; }
int& normal_iterations(PresetParams& p) { return p.filters.rounds.iterations; }
bool& filter_jets(Settings& s) { return s.jets.filter; }
std::string& device(Settings& s) { return s.backend.opencl.device; }
int& threads(Settings& s) { return s.backend.run.threads; }
void set_progress(BackendOptions& b, const ProgressCallback& p) { b.run.progress = p; }
// The library reads no environment variable; the CLI's defaults come from these two, and
// so do the module's, so that both run the same device with the same lanes.
void apply_environment(BackendOptions& b) {
  if (b.opencl.device.empty())
    if (const char* d = std::getenv("POINTJET_OPENCL_DEVICE")) b.opencl.device = d;
  if (b.opencl.lanes == 0)
    if (const char* l = std::getenv("POINTJET_OPENCL_LANES")) b.opencl.lanes = std::atoi(l);
}

// ---- the table --------------------------------------------------------------------------

// One keyword: its name, the presets that take it, and how to read and write it.
struct Keyword {
  const char* name;
  std::vector<Preset> presets;  // empty: every preset
  std::function<nb::object(Settings&)> get;
  std::function<void(Settings&, nb::handle)> set;
};

const std::vector<Preset> kAll{};

// Checks the Python type before the cast: bool is an int in Python, and a number must not
// silently become a switch, nor a switch a number.
template <class T>
void check_type(const char* name, nb::handle v) {
  const bool is_bool = PyBool_Check(v.ptr());
  if constexpr (std::is_same_v<T, bool>) {
    if (!is_bool) throw InputError(std::string(name) + " must be True or False");
  } else if constexpr (std::is_integral_v<T>) {
    if (is_bool || !PyIndex_Check(v.ptr()))
      throw InputError(std::string(name) + " must be an integer");
  } else if constexpr (std::is_floating_point_v<T>) {
    if (is_bool || !PyNumber_Check(v.ptr()))
      throw InputError(std::string(name) + " must be a number");
  }
}

template <class T, class Ref>
Keyword field(const char* name, std::vector<Preset> presets, Ref ref) {
  return Keyword{name, std::move(presets), [ref](Settings& s) { return nb::cast(ref(s)); },
                 [ref, name](Settings& s, nb::handle v) {
                   check_type<T>(name, v);
                   T value;
                   if (!nb::try_cast<T>(v, value))
                     throw InputError(std::string(name) + " has the wrong type");
                   ref(s) = value;
                 }};
}

// A field of the part every preset shares.
#define PJ_COMMON(T, NAME, EXPR)               \
  field<T>(NAME, kAll, [](Settings& s) -> T& { \
    PresetParams& p = s.common();              \
    return EXPR;                               \
  })
#define PJ_FIELD(T, NAME, PRESETS, EXPR) \
  field<T>(NAME, PRESETS, [](Settings& s) -> T& { return EXPR; })

const std::vector<Keyword>& keywords() {
  static const std::vector<Keyword> table = [] {
    std::vector<Keyword> t;
    // Profile: one name for the jets and the filters (as the CLI's --profile).
    t.push_back(Keyword{
        "profile", kAll,
        [](Settings& s) { return nb::cast(std::string(to_string(s.common().jets.profile))); },
        [](Settings& s, nb::handle v) {
          std::string name;
          if (!nb::try_cast<std::string>(v, name))
            throw InputError("profile must be \"robust\" or \"paper\"");
          const Profile p = profile_from_string(name.c_str());
          s.common().jets.profile = p;
          s.common().filters.profile = p;
        }});
    t.push_back(PJ_COMMON(int, "k", p.neighbors.k));
    t.push_back(PJ_COMMON(double, "sigma_f", p.filters.sigma_f));
    t.push_back(PJ_COMMON(double, "sigma_theta", sigma_theta(p)));
    t.push_back(PJ_COMMON(double, "sigma_position", sigma_position(p)));
    t.push_back(PJ_COMMON(double, "sigma_curvature", sigma_curvature(p)));
    t.push_back(PJ_COMMON(int, "normal_iterations", normal_iterations(p)));
    t.push_back(PJ_COMMON(bool, "adaptive", p.filters.adaptive));
    t.push_back(PJ_FIELD(int, "passes", {Preset::Smooth}, s.smooth.passes));
    t.push_back(PJ_FIELD(int, "iterations", {Preset::Enhance}, s.enhance.iterations));
    t.push_back(PJ_FIELD(double, "s0_max", {Preset::Enhance}, s.enhance.s0_max));
    t.push_back(PJ_FIELD(bool, "filter_jets", {Preset::Jets}, filter_jets(s)));
    // How to run.
    t.push_back(
        Keyword{"backend", kAll,
                [](Settings& s) { return nb::cast(std::string(to_string(s.backend.kind))); },
                [](Settings& s, nb::handle v) {
                  std::string name;
                  if (!nb::try_cast<std::string>(v, name))
                    throw InputError("backend must be \"auto\", \"opencl\" or \"cpu\"");
                  s.backend.kind = backend_from_string(name.c_str());
                }});
    t.push_back(PJ_FIELD(std::string, "device", kAll, device(s)));
    t.push_back(PJ_FIELD(int, "threads", kAll, threads(s)));
    return t;
  }();
  return table;
}

#undef PJ_COMMON
#undef PJ_FIELD

bool takes(const Keyword& k, Preset p) {
  if (k.presets.empty()) return true;
  for (Preset q : k.presets)
    if (q == p) return true;
  return false;
}

}  // namespace

Preset preset_from_string(const std::string& name) {
  if (name == "denoise") return Preset::Denoise;
  if (name == "smooth") return Preset::Smooth;
  if (name == "enhance") return Preset::Enhance;
  if (name == "jets") return Preset::Jets;
  throw InputError("unknown preset '" + name + "'");
}

SettingsPtr settings_from_kwargs(Preset preset, const nb::dict& kwargs) {
  SettingsPtr s(new Settings);
  s->preset = preset;
  for (auto [key, value] : kwargs) {
    const std::string name = nb::cast<std::string>(key);
    const Keyword* found = nullptr;
    for (const Keyword& k : keywords())
      if (name == k.name && takes(k, preset)) found = &k;
    if (!found) throw InputError("unexpected keyword argument '" + name + "'");
    found->set(*s, value);
  }
  if (threads(*s) < 0) throw InputError("threads must not be negative (0 = all cores)");
  apply_environment(s->backend);
  return s;
}

nb::dict default_kwargs(Preset preset) {
  Settings s;
  s.preset = preset;
  nb::dict d;
  for (const Keyword& k : keywords())
    if (takes(k, preset)) d[k.name] = k.get(s);
  return d;
}

Report run_preset(const Settings& settings, const PointsView& points, Cloud& out,
                  const ProgressCallback& progress) {
  BackendOptions backend = settings.backend;
  set_progress(backend, progress);
  switch (settings.preset) {
    case Preset::Denoise:
      return denoise(points, out, settings.denoise, backend);
    case Preset::Smooth:
      return smooth(points, out, settings.smooth, backend);
    case Preset::Enhance:
      return enhance(points, out, settings.enhance, backend);
    case Preset::Jets:
      return compute_jets(points, out, settings.jets, backend);
  }
  throw InputError("unknown preset");
}

TiledParams tiled_params(const Settings& settings) {
  TiledParams t;
  switch (settings.preset) {
    case Preset::Denoise:
      t.preset = TiledPreset::Denoise;
      t.params = settings.denoise;
      break;
    case Preset::Smooth:
      t.preset = TiledPreset::Smooth;
      t.params = settings.smooth;
      t.passes = settings.smooth.passes;
      break;
    case Preset::Jets:
      t.preset = TiledPreset::Jets;
      t.params = settings.jets;
      t.filter_jets = settings.jets.filter;
      break;
    case Preset::Enhance:
      throw InputError("enhance is not tiled (its passes make the halo the whole tile)");
  }
  return t;
}

BackendOptions backend_options(const Settings& settings) { return settings.backend; }

}  // namespace pointjet::python
