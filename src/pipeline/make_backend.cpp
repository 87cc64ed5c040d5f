// Backend selection: `auto` = OpenCL when a device exists (and its kernels build), else
// the reference path, with a note that says which was used and why.
#include <pointjet/backend.hpp>
#include <pointjet/errors.hpp>

#include <string>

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

std::unique_ptr<Backend> make_backend(const BackendOptions& options, std::string* note) {
  auto say = [&](const std::string& s) {
    if (note) *note = s;
  };
  switch (options.kind) {
    case BackendKind::Reference: {
      auto b = make_reference_backend(options);
      say("requested");
      return b;
    }
    case BackendKind::OpenCL: {
      auto b = make_opencl_backend(options);  // throws OpenCLError with the reason
      say("requested");
      return b;
    }
    case BackendKind::Auto:
      break;
  }
  try {
    auto b = make_opencl_backend(options);
    say("auto: an OpenCL device was found");
    return b;
  } catch (const OpenCLError& e) {
    auto b = make_reference_backend(options);
    // The first line of the error is the reason; a build log would swamp the note.
    std::string why = e.what();
    why = why.substr(0, why.find('\n'));
    say("OpenCL unavailable (" + why + "): using " + b->name());
    return b;
  }
}

}  // namespace pointjet
