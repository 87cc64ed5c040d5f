// Backend selection: `auto` = OpenCL when a device exists (and its kernels build), else
// the reference path, with a note that says which was used and why.
#include <pointjet/backend.hpp>
#include <pointjet/errors.hpp>

#include <string>
#include <utility>

namespace pointjet {

const char* to_string(BackendKind k) {
  switch (k) {
    case BackendKind::Auto:
      return "auto";
    case BackendKind::OpenCL:
      return "opencl";
    case BackendKind::Reference:
      return "cpu";
  }
  return "auto";
}

BackendKind backend_from_string(const char* s) {
  const std::string v = s ? s : "";
  if (v == "auto") return BackendKind::Auto;
  if (v == "opencl") return BackendKind::OpenCL;
  if (v == "cpu" || v == "reference") return BackendKind::Reference;
  throw InputError("unknown backend '" + v + "' (expected auto, opencl or cpu)");
}

SelectedBackend select_backend(const BackendOptions& options) {
  switch (options.kind) {
    case BackendKind::Reference:
      return {make_reference_backend(options), "requested"};
    case BackendKind::OpenCL:
      return {make_opencl_backend(options), "requested"};  // throws OpenCLError with the reason
    case BackendKind::Auto:
      break;
  }
  try {
    return {make_opencl_backend(options), "auto: an OpenCL device was found"};
  } catch (const OpenCLError& e) {
    auto b = make_reference_backend(options);
    // The first line of the error is the reason; a build log would swamp the note.
    std::string why = e.what();
    why = why.substr(0, why.find('\n'));
    std::string note = "OpenCL unavailable (" + why + "): using " + b->name();
    return {std::move(b), std::move(note)};
  }
}

std::unique_ptr<Backend> make_backend(const BackendOptions& options) {
  return select_backend(options).backend;
}

}  // namespace pointjet
