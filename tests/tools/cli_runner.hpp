// Runs the built `pointjet` CLI (PJ_CLI_PATH) as a child process and captures its exit
// code, stdout and stderr: the tools tests check what a user would see.
#pragma once
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace pjtest {

// In a forked child: replaces it with the CLI run on `args` (exit 127 if that fails).
[[noreturn]] inline void exec_cli(const std::vector<std::string>& args) {
  std::vector<std::string> copy = args;
  std::string exe = PJ_CLI_PATH;
  std::vector<char*> argv{exe.data()};
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(exe.c_str(), argv.data());
  ::_exit(127);
}

struct CliResult {
  int code = -1;  // exit status, or 128 + signal
  std::string out, err;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh, empty folder for one test, removed when it goes out of scope.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        std::string("pj_cli_") + (info ? info->name() : "test") + "_" + std::to_string(::getpid());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }
  // Names of the files in the folder (to prove no temporary file was left behind).
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(".cli_", 0) != 0) names.push_back(name);  // the runner's own capture
    }
    return names;
  }

 private:
  std::filesystem::path path_;
};

// A child process running the CLI, its output going to files in `dir`.
class CliProcess {
 public:
  // `env`: "NAME=VALUE" settings for the child only.
  CliProcess(const std::vector<std::string>& args, const std::filesystem::path& dir,
             const std::vector<std::string>& env = {})
      : out_path_(dir / ".cli_stdout"), err_path_(dir / ".cli_stderr") {
    pid_ = ::fork();
    if (pid_ == 0) {
      for (const std::string& e : env) {
        const auto eq = e.find('=');
        ::setenv(e.substr(0, eq).c_str(), e.substr(eq + 1).c_str(), 1);
      }
      const int out = ::open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(out, 1);
      ::dup2(err, 2);
      exec_cli(args);
    }
  }
  pid_t pid() const { return pid_; }
  std::string stderr_so_far() const { return read_text(err_path_); }
  CliResult wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    return collect(status);
  }
  // Waits at most `seconds`; on timeout kills the child and returns code -1.
  CliResult wait_for(double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        CliResult r = collect(status);
        r.code = -1;
        return r;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return collect(status);
  }
  // Polls stderr until it contains `text`; false after `seconds`.
  bool wait_for_stderr(const std::string& text, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (stderr_so_far().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }

 private:
  CliResult collect(int status) {
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_text(out_path_);
    r.err = read_text(err_path_);
    std::error_code ec;
    std::filesystem::remove(out_path_, ec);
    std::filesystem::remove(err_path_, ec);
    return r;
  }

  std::filesystem::path out_path_, err_path_;
  pid_t pid_ = -1;
};

// Runs the CLI to completion; output files of the run go to `dir`.
inline CliResult run_cli(const std::vector<std::string>& args, const TempDir& dir,
                         const std::vector<std::string>& env = {}) {
  CliProcess p(args, dir.path(), env);
  return p.wait();
}

// The first number after `key` in `text` (e.g. "rms " in an eval summary); NaN if absent.
inline double number_after(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return NAN;
  const char* s = text.c_str() + at + key.size();
  while (*s && !(std::isdigit(static_cast<unsigned char>(*s)) || *s == '-' || *s == '.')) ++s;
  return std::strtod(s, nullptr);
}

}  // namespace pjtest
