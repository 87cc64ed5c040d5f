// What every command of the `pointjet` CLI shares: exit codes, the usage error, the
// progress line with Ctrl-C cancellation, and small formatting helpers.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/progress.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <stdexcept>
#include <string>

namespace pointjet::cli {

// Exit codes (documented in docs/cli.md).
enum ExitCode : int {
  kExitOk = 0,
  kExitBadInput = 1,    // InputError, file errors, OpenCL errors: the data or machine said no
  kExitUsage = 2,       // the command line itself is wrong (CLI11 parse errors, -o == input)
  kExitCancelled = 130  // Ctrl-C (128 + SIGINT, the shell convention); no output was written
};

// A command line that parses but makes no sense (e.g. output == input): exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Installs a SIGINT handler that only raises a flag: the library is stopped through its
// progress callback (it then throws pointjet::Cancelled and leaves its input untouched),
// so no partial output is ever written. A second Ctrl-C terminates at once.
// SIGTERM and SIGHUP are handled alike; SIGXFSZ and SIGPIPE are ignored (writes then fail
// with an error instead of killing the process).
void install_interrupt_handler();
bool interrupted();
// The signal that stopped the run (SIGINT, SIGTERM or SIGHUP); 0 when none.
int interrupt_signal();
// Throws pointjet::Cancelled when Ctrl-C was pressed; called between a command's steps.
void throw_if_interrupted();

// The progress line on stderr: "\r<stage> 42%", rewritten in place, throttled. It also
// answers cancellation: the returned callback is false once Ctrl-C was pressed.
class ProgressLine {
 public:
  explicit ProgressLine(bool quiet);
  ~ProgressLine() { finish(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  ProgressCallback callback();
  // Shows a one-off step (e.g. "reading in.ply") on the progress line.
  void step(const std::string& what);
  // Clears the line so that the summary starts on a clean line.
  void finish();

 private:
  void show(const std::string& text);
  bool quiet_;
  bool terminal_;  // stderr is a terminal: update the percentage in place
  bool shown_ = false;
  std::size_t width_ = 0;
  std::string last_text_;
  std::chrono::steady_clock::time_point last_time_{};
};

// Every floating-point option of every subcommand rejects nan and inf (a usage error).
void require_finite_floats(CLI::App& app);
// Validators whose messages read as ranges ("must be 0 or more, got -1").
CLI::Validator non_negative();
CLI::Validator positive();

// Backend options with the defaults the environment gives: POINTJET_OPENCL_DEVICE (the
// OpenCL device selector) and POINTJET_OPENCL_LANES (points per work-item). The library
// reads no environment variable; the filter commands' options override these.
BackendOptions backend_from_environment();

// Refuses to write over the input (same path or same file through another name).
void refuse_overwrite(const std::string& input, const std::string& output);

// Fails fast, before any work, on an output that cannot be written: an unknown format
// (by extension), a missing or read-only folder. Throws InputError naming the path.
void check_output_path(const std::string& output);

// Seconds since `start`.
double seconds_since(std::chrono::steady_clock::time_point start);

// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace pointjet::cli
