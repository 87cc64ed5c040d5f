// The one place where Python keyword arguments meet the library's parameter structs.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/pipeline.hpp>

#include <nanobind/nanobind.h>

#include <string>

namespace pointjet::python {

// Everything one preset call needs from its keywords.
struct Settings {
  PresetParams params;
  BackendOptions backend;
};

// The presets, by the name the Python functions use.
enum class Preset { Denoise, Smooth, Enhance, Jets };
Preset preset_from_string(const std::string& name);

// Sets every keyword of `kwargs` (a dict name -> value) on a default Settings; a keyword
// this preset does not take, or a value of the wrong type, throws InputError naming it.
Settings settings_from_kwargs(Preset preset, const nanobind::dict& kwargs);

// The keywords of `preset` with the library's defaults (a default-constructed Settings).
nanobind::dict default_kwargs(Preset preset);

// Runs the preset on `cloud` (the library's one-call entry point) with `progress` as its
// progress callback.
Report run_preset(Preset preset, Cloud& cloud, const Settings& settings,
                  const ProgressCallback& progress);

}  // namespace pointjet::python
