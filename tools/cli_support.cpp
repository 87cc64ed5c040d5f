#include "cli_support.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <system_error>

#include <unistd.h>

namespace pointjet::cli {

namespace {
volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_stop_signal(int sig) {
  g_interrupted = sig;
  // The next signal gets the default action: a user who insists is obeyed at once (the
  // output is written atomically, so even then no partial file is left under its name).
  std::signal(sig, SIG_DFL);
}
}  // namespace

void install_interrupt_handler() {
  // SIGTERM is what `timeout` and job schedulers send, SIGHUP a closed terminal: each stops
  // the run as Ctrl-C does, removing the temporary output.
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, on_stop_signal);
  // A file size limit makes write() fail (EFBIG, reported) instead of killing the process
  // with its temporary file left; a closed pipe makes writes fail (EPIPE) instead of killing
  // it after its output was written (`pointjet ... | head`).
  std::signal(SIGXFSZ, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);
}
bool interrupted() { return g_interrupted != 0; }
int interrupt_signal() { return g_interrupted; }
void throw_if_interrupted() {
  if (interrupted()) throw Cancelled();
}

namespace {

// CLI11's ranges print their bounds with %f: "0.000000 to 17976931348623157..." (309
// digits) for a non-negative number. The same check, its message in plain words.
std::string plain_range_message(const std::string& msg) {
  const std::string head = "Value ", mid = " not in range ", sep = " to ";
  const auto m = msg.find(mid), t = msg.rfind(sep);
  if (msg.rfind(head, 0) != 0 || m == std::string::npos || t == std::string::npos || t < m)
    return msg;
  const std::string value = msg.substr(head.size(), m - head.size());
  const double lo = std::strtod(msg.c_str() + m + mid.size(), nullptr);
  const double hi = std::strtod(msg.c_str() + t + sep.size(), nullptr);
  const double top = std::numeric_limits<double>::max();
  if (hi >= top && lo > 0 && lo <= std::numeric_limits<double>::min())
    return "must be more than 0, got " + value;
  if (hi >= top) return format("must be %.15g or more, got ", lo) + value;
  return format("must be in %.15g to %.15g, got ", lo, hi) + value;
}

void tidy_range_messages(CLI::Option* opt) {
  for (int i = 0;; ++i) {
    CLI::Validator* v = nullptr;
    try {
      v = opt->get_validator(i);
    } catch (const CLI::OptionNotFound&) {
      return;
    }
    const CLI::Validator original = *v;
    v->operation([original](std::string& value) { return plain_range_message(original(value)); });
  }
}

}  // namespace

void require_finite_floats(CLI::App& app) {
  const CLI::Validator finite(
      [](std::string& value) -> std::string {
        double v = 0;
        if (CLI::detail::lexical_cast(value, v) && !std::isfinite(v))
          return "must be a finite number, got " + value;
        return {};
      },
      "", "FINITE");
  for (CLI::App* sub : app.get_subcommands({})) {
    for (CLI::Option* opt : sub->get_options()) {
      tidy_range_messages(opt);
      if (opt->get_type_name().find("FLOAT") != std::string::npos) opt->check(finite);
    }
    require_finite_floats(*sub);
  }
}

CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(value, v)) return "must be a number, got " + value;
        if (!(v >= 0)) return "must be 0 or more, got " + value;
        return {};
      },
      "NONNEGATIVE");
}

CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(value, v)) return "must be a number, got " + value;
        if (!(v > 0)) return "must be more than 0, got " + value;
        return {};
      },
      "POSITIVE");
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
