#include "cli_support.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include <unistd.h>

namespace pointjet::cli {

namespace {
volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_sigint(int) {
  g_interrupted = 1;
  // The next Ctrl-C gets the default action: a user who insists is obeyed at once (the
  // output is written atomically, so even then no partial file is left under its name).
  std::signal(SIGINT, SIG_DFL);
}
}  // namespace

void install_interrupt_handler() { std::signal(SIGINT, on_sigint); }
bool interrupted() { return g_interrupted != 0; }
void throw_if_interrupted() {
  if (interrupted()) throw Cancelled();
}

ProgressLine::ProgressLine(bool quiet) : quiet_(quiet), terminal_(::isatty(STDERR_FILENO) != 0) {}

ProgressCallback ProgressLine::callback() {
  return [this](std::string_view stage, double fraction) {
    if (!quiet_) {
      const int percent = static_cast<int>(fraction * 100.0 + 0.5);
      std::string text = std::string(stage) + " " + std::to_string(percent) + "%";
      // Throttle: a new stage or 100% always shows; otherwise at most 10 times a second on
      // a terminal, and not at all into a file or pipe (a log gets each stage's start and end).
      const auto now = std::chrono::steady_clock::now();
      const bool new_stage = last_text_.compare(0, stage.size() + 1, std::string(stage) + " ") != 0;
      const bool due = terminal_ && now - last_time_ > std::chrono::milliseconds(100);
      if (text != last_text_ && (new_stage || percent == 100 || due)) {
        last_time_ = now;
        show(text);
      }
    }
    return !interrupted();
  };
}

void ProgressLine::step(const std::string& what) {
  if (!quiet_) show(what);
}

void ProgressLine::show(const std::string& text) {
  if (!terminal_) {
    // A log or a pipe: one line per update (\r would run the updates together).
    std::fprintf(stderr, "%s\n", text.c_str());
    last_text_ = text;
    return;
  }
  // Pad with spaces to erase a longer previous text; no terminal escapes needed.
  std::string line = "\r" + text;
  if (text.size() < width_) line.append(width_ - text.size(), ' ');
  width_ = text.size();
  last_text_ = text;
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
  shown_ = true;
}

void ProgressLine::finish() {
  if (!shown_) return;
  std::string line = "\r" + std::string(width_, ' ') + "\r";
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
  shown_ = false;
  width_ = 0;
  last_text_.clear();
}

void refuse_overwrite(const std::string& input, const std::string& output) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool same = fs::path(input).lexically_normal() == fs::path(output).lexically_normal() ||
                    (fs::exists(output, ec) && fs::equivalent(input, output, ec));
  if (same)
    throw UsageError("refusing to overwrite the input '" + input +
                     "': choose another output file with -o");
}

void check_output_path(const std::string& output) {
  namespace fs = std::filesystem;
  file_format_from_path(output);
  const fs::path folder = fs::path(output).parent_path();
  std::error_code ec;
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw InputError(output + ": cannot write: folder '" + folder.string() + "' does not exist");
  // The temporary file goes next to the output: the folder must be writable.
  if (::access(folder.empty() ? "." : folder.c_str(), W_OK) != 0)
    throw InputError(output + ": cannot write: folder '" +
                     (folder.empty() ? std::string(".") : folder.string()) + "' is not writable");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string out(n > 0 ? std::size_t(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, fmt, args);
  va_end(args);
  return out;
}

BackendOptions backend_from_environment() {
  BackendOptions o;
  if (const char* device = std::getenv("POINTJET_OPENCL_DEVICE")) o.opencl.device = device;
  if (const char* lanes = std::getenv("POINTJET_OPENCL_LANES"); lanes && *lanes) {
    char* end = nullptr;
    const long v = std::strtol(lanes, &end, 10);
    // Not a number: -1, which the backend refuses with a message naming the lane count.
    o.opencl.lanes = (end != lanes && *end == '\0') ? int(v) : -1;
  }
  return o;
}

}  // namespace pointjet::cli
