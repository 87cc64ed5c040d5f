// The one place where Python keyword arguments meet the library's parameter structs.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/tiles.hpp>

#include <nanobind/nanobind.h>

#include <memory>
#include <string>

namespace pointjet::python {

// The presets, by the name the Python functions use.
enum class Preset { Denoise, Smooth, Enhance, Jets };
Preset preset_from_string(const std::string& name);

// Everything one preset call needs from its keywords (defined in params.cpp).
struct Settings;
struct SettingsDeleter {
  void operator()(Settings* s) const;
};
using SettingsPtr = std::unique_ptr<Settings, SettingsDeleter>;

// Sets every keyword of `kwargs` (a dict name -> value) on a default Settings; a keyword
// this preset does not take, or a value of the wrong type, throws InputError naming it.
SettingsPtr settings_from_kwargs(Preset preset, const nanobind::dict& kwargs);

// The keywords of `preset` with the library's defaults (a default-constructed Settings).
nanobind::dict default_kwargs(Preset preset);

// Runs the preset on `points` (read in place, the library's one-call entry point) into
// `out`, with `progress` as its progress callback.
Report run_preset(const Settings& settings, const PointsView& points, Cloud& out,
                  const ProgressCallback& progress);

// The preset of a tiled run (tiles.hpp) and the backend options, from the keywords
// (denoise, smooth, jets; enhance throws InputError).
TiledParams tiled_params(const Settings& settings);
BackendOptions backend_options(const Settings& settings);

}  // namespace pointjet::python
