// The library never prints and never exits: it throws one of these.
#pragma once
#include <stdexcept>
#include <string>

namespace pointjet {

// Base of every pointjet error.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Bad input: malformed file, NaN coordinates, too few points, bad parameter...
struct InputError : Error {
  using Error::Error;
};

// An OpenCL call failed. `call` names the API function, `code` is the cl_int status,
// `build_log` is the compiler output when a program failed to build.
struct OpenCLError : Error {
  OpenCLError(const std::string& call_, int code_, const std::string& detail = {},
              std::string build_log_ = {})
      : Error(call_ + " failed with OpenCL error " + std::to_string(code_) +
              (detail.empty() ? std::string() : ": " + detail) +
              (build_log_.empty() ? std::string() : "\n--- build log ---\n" + build_log_)),
        call(call_),
        code(code_),
        build_log(std::move(build_log_)) {}
  std::string call;
  int code;
  std::string build_log;
};

// The progress callback asked to stop. The caller's data is left untouched.
struct Cancelled : Error {
  Cancelled() : Error("cancelled by the progress callback") {}
};

}  // namespace pointjet
