// The presets' one-call entry points: pick a backend (make_backend: auto / OpenCL /
// reference), run the preset on it, and say in the report which backend ran and why.
// Kept apart from presets.cpp so that code that brings its own Backend does not link
// the backend selection.
#include <pointjet/pipeline.hpp>

namespace pointjet {
namespace {

template <class Params, class Preset>
Report with_backend(Preset preset, Cloud& cloud, const Params& params,
                    const BackendOptions& options) {
  SelectedBackend selected = select_backend(options);
  Report r = preset(cloud, params, *selected.backend, options.run);
  if (!selected.note.empty()) r.backend += " [" + selected.note + "]";
  return r;
}

template <class Params, class Preset>
Report viewed_with_backend(Preset preset, const PointsView& points, Cloud& out,
                           const Params& params, const BackendOptions& options) {
  SelectedBackend selected = select_backend(options);
  Report r = preset(points, out, params, *selected.backend, options.run);
  if (!selected.note.empty()) r.backend += " [" + selected.note + "]";
  return r;
}

}  // namespace

Report denoise(Cloud& cloud, const DenoiseParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const DenoiseParams& p, Backend& b,
                         const RunOptions& r) { return denoise(c, p, b, r); },
                      cloud, params, backend);
}

Report smooth(Cloud& cloud, const SmoothParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const SmoothParams& p, Backend& b,
                         const RunOptions& r) { return smooth(c, p, b, r); },
                      cloud, params, backend);
}

Report enhance(Cloud& cloud, const EnhanceParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const EnhanceParams& p, Backend& b,
                         const RunOptions& r) { return enhance(c, p, b, r); },
                      cloud, params, backend);
}

Report compute_jets(Cloud& cloud, const JetsParams& params, const BackendOptions& backend) {
  return with_backend([](Cloud& c, const JetsParams& p, Backend& b,
                         const RunOptions& r) { return compute_jets(c, p, b, r); },
                      cloud, params, backend);
}

Report denoise(const PointsView& points, Cloud& out, const DenoiseParams& params,
               const BackendOptions& backend) {
  return viewed_with_backend([](const PointsView& v, Cloud& o, const DenoiseParams& p, Backend& b,
                                const RunOptions& r) { return denoise(v, o, p, b, r); },
                             points, out, params, backend);
}

Report smooth(const PointsView& points, Cloud& out, const SmoothParams& params,
              const BackendOptions& backend) {
  return viewed_with_backend([](const PointsView& v, Cloud& o, const SmoothParams& p, Backend& b,
                                const RunOptions& r) { return smooth(v, o, p, b, r); },
                             points, out, params, backend);
}

Report enhance(const PointsView& points, Cloud& out, const EnhanceParams& params,
               const BackendOptions& backend) {
  return viewed_with_backend([](const PointsView& v, Cloud& o, const EnhanceParams& p, Backend& b,
                                const RunOptions& r) { return enhance(v, o, p, b, r); },
                             points, out, params, backend);
}

Report compute_jets(const PointsView& points, Cloud& out, const JetsParams& params,
                    const BackendOptions& backend) {
  return viewed_with_backend([](const PointsView& v, Cloud& o, const JetsParams& p, Backend& b,
                                const RunOptions& r) { return compute_jets(v, o, p, b, r); },
                             points, out, params, backend);
}

}  // namespace pointjet
