// Python keyword <-> library field, one table. When the parameter structs change, this
// file is the only one of the module to update.
#include "params.hpp"

#include <pointjet/errors.hpp>

#include <nanobind/stl/string.h>

#include <functional>
#include <vector>

namespace nb = nanobind;

namespace pointjet::python {
namespace {

// One keyword: its name, the presets that take it, and how to read and write it.
struct Keyword {
  const char* name;
  std::vector<Preset> presets;  // empty: every preset
  std::function<nb::object(const Settings&)> get;
  std::function<void(Settings&, nb::handle)> set;
};

const std::vector<Preset> kAll{};

template <class T, class Field>
Keyword field(const char* name, std::vector<Preset> presets, Field ref) {
  return Keyword{name, std::move(presets),
                 [ref](const Settings& s) { return nb::cast(ref(const_cast<Settings&>(s))); },
                 [ref, name](Settings& s, nb::handle v) {
                   // bool is an int in Python: keep a number from silently becoming a switch
                   // and a switch from becoming a number.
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
                   T value;
                   if (!nb::try_cast<T>(v, value))
                     throw InputError(std::string(name) + " has the wrong type");
                   ref(s) = value;
                 }};
}

#define PJ_FIELD(T, NAME, PRESETS, EXPR) \
  field<T>(NAME, PRESETS, [](Settings& s) -> T& { return EXPR; })

const std::vector<Keyword>& keywords() {
  static const std::vector<Keyword> table = [] {
    std::vector<Keyword> t;
    // Profile: one name for the jets and the filters (as the CLI's --profile).
    t.push_back(Keyword{
        "profile", kAll,
        [](const Settings& s) { return nb::cast(std::string(to_string(s.params.jets.profile))); },
        [](Settings& s, nb::handle v) {
          std::string name;
          if (!nb::try_cast<std::string>(v, name))
            throw InputError("profile must be \"robust\" or \"paper\"");
          const Profile p = profile_from_string(name.c_str());
          s.params.jets.profile = p;
          s.params.filters.profile = p;
        }});
    t.push_back(PJ_FIELD(int, "k", kAll, s.params.neighbors.k));
    t.push_back(PJ_FIELD(double, "sigma_f", kAll, s.params.filters.sigma_f));
    t.push_back(PJ_FIELD(double, "sigma_theta", kAll, s.params.filters.sigma_theta_deg));
    t.push_back(PJ_FIELD(double, "sigma_position", kAll, s.params.filters.sigma_position));
    t.push_back(PJ_FIELD(double, "sigma_curvature", kAll, s.params.filters.sigma_curvature));
    t.push_back(PJ_FIELD(int, "normal_iterations", kAll, s.params.filters.normal_iterations));
    t.push_back(PJ_FIELD(bool, "adaptive", kAll, s.params.filters.adaptive));
    t.push_back(PJ_FIELD(int, "passes", {Preset::Smooth}, s.params.passes));
    t.push_back(PJ_FIELD(int, "iterations", {Preset::Enhance}, s.params.iterations));
    t.push_back(PJ_FIELD(double, "s0_max", {Preset::Enhance}, s.params.s0_max));
    t.push_back(PJ_FIELD(bool, "filter_jets", {Preset::Jets}, s.params.filter_jets));
    // How to run.
    t.push_back(
        Keyword{"backend", kAll,
                [](const Settings& s) { return nb::cast(std::string(to_string(s.backend.kind))); },
                [](Settings& s, nb::handle v) {
                  std::string name;
                  if (!nb::try_cast<std::string>(v, name))
                    throw InputError("backend must be \"auto\", \"opencl\" or \"cpu\"");
                  s.backend.kind = backend_from_string(name.c_str());
                }});
    t.push_back(PJ_FIELD(std::string, "device", kAll, s.backend.opencl_device));
    t.push_back(PJ_FIELD(int, "threads", kAll, s.backend.threads));
    return t;
  }();
  return table;
}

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

Settings settings_from_kwargs(Preset preset, const nb::dict& kwargs) {
  Settings s;
  for (auto [key, value] : kwargs) {
    const std::string name = nb::cast<std::string>(key);
    const Keyword* found = nullptr;
    for (const Keyword& k : keywords())
      if (name == k.name && takes(k, preset)) found = &k;
    if (!found) throw InputError("unexpected keyword argument '" + name + "'");
    found->set(s, value);
  }
  if (s.backend.threads < 0) throw InputError("threads must not be negative (0 = all cores)");
  return s;
}

nb::dict default_kwargs(Preset preset) {
  const Settings s;
  nb::dict d;
  for (const Keyword& k : keywords())
    if (takes(k, preset)) d[k.name] = k.get(s);
  return d;
}

Report run_preset(Preset preset, Cloud& cloud, const Settings& settings,
                  const ProgressCallback& progress) {
  Settings s = settings;
  s.backend.progress = progress;
  switch (preset) {
    case Preset::Denoise:
      return denoise(cloud, s.params, s.backend);
    case Preset::Smooth:
      return smooth(cloud, s.params, s.backend);
    case Preset::Enhance:
      return enhance(cloud, s.params, s.backend);
    case Preset::Jets:
      return compute_jets(cloud, s.params, s.backend);
  }
  throw InputError("unknown preset");
}

}  // namespace pointjet::python
