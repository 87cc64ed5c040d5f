// The presets' one-call entry points: pick a backend (make_backend: auto / OpenCL /
// reference), run the preset on it, and say in the report which backend ran and why.
// Kept apart from presets.cpp so that code that brings its own Backend does not link
// the backend selection.
#include <pointjet/pipeline.hpp>

namespace pointjet {
namespace {

template <class Preset>
Report with_backend(Preset preset, Cloud& cloud, const PresetParams& params,
                    const BackendOptions& options) {
  std::string note;
  auto backend = make_backend(options, &note);
  RunOptions run{options.threads, options.progress};
  Report r = preset(cloud, params, *backend, run);
  if (!note.empty()) r.backend += " [" + note + "]";
  return r;
}

}  // namespace

Report denoise(Cloud& cloud, const PresetParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const PresetParams& p, Backend& b,
                         const RunOptions& r) { return denoise(c, p, b, r); },
                      cloud, params, backend);
}

Report smooth(Cloud& cloud, const PresetParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const PresetParams& p, Backend& b,
                         const RunOptions& r) { return smooth(c, p, b, r); },
                      cloud, params, backend);
}

Report enhance(Cloud& cloud, const PresetParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const PresetParams& p, Backend& b,
                         const RunOptions& r) { return enhance(c, p, b, r); },
                      cloud, params, backend);
}

Report compute_jets(Cloud& cloud, const PresetParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const PresetParams& p, Backend& b,
                         const RunOptions& r) { return compute_jets(c, p, b, r); },
                      cloud, params, backend);
}

}  // namespace pointjet
