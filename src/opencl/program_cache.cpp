#include "opencl/program_cache.hpp"

#include <pointjet/kernel_cache.hpp>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#ifndef POINTJET_INSTALL_KERNEL_DIR
#define POINTJET_INSTALL_KERNEL_DIR ""
#endif

namespace pointjet::detail {
namespace {

constexpr const char* kMagic = "pointjet-program-binary 1";
// A program binary is a few MB; anything far larger is not one of ours.
constexpr std::size_t kMaxFileBytes = std::size_t(1) << 30;

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// The identity is one line of the file: no line breaks inside.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

struct Log {
  std::mutex mutex;
  std::function<void(const std::string&)> sink;
  std::set<std::string> said;
};
Log& cache_log() {
  static Log l;
  return l;
}

std::atomic<bool>& reading() {
  static std::atomic<bool> on{true};
  return on;
}

}  // namespace

std::uint64_t fnv1a64(const std::string& text, std::uint64_t seed) {
  std::uint64_t h = seed;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string program_identity(const std::string& device_name, const std::string& device_version,
                             const std::string& driver_version, const std::string& platform_version,
                             const std::vector<std::string>& sources, const std::string& options) {
  // Each source with its length, so that moving text between files changes the hash.
  std::string all;
  for (const auto& s : sources) all += std::to_string(s.size()) + ":" + s;
  const std::string source_hash = hex64(fnv1a64(all)) + hex64(fnv1a64(all, 0x84222325cbf29ce4ull));
  return one_line("device=" + device_name + "; device-version=" + device_version +
                  "; driver=" + driver_version + "; platform=" + platform_version +
                  "; source=" + source_hash + "; options=" + options);
}

std::string program_file_name(const std::string& family, const std::string& identity) {
  std::string stem = family;
  const auto dot = stem.find('.');
  if (dot != std::string::npos) stem.resize(dot);
  return stem + "-" + hex64(fnv1a64(identity)) + ".pjbin";
}

std::string encode_program_file(const std::string& identity, const std::string& binary) {
  return std::string(kMagic) + "\n" + one_line(identity) + "\n" + std::to_string(binary.size()) +
         " " + hex64(fnv1a64(binary)) + "\n" + binary;
}

std::string decode_program_file(const std::string& contents, const std::string& identity,
                                std::string* why) {
  auto fail = [&](const std::string& reason) {
    *why = reason;
    return std::string();
  };
  std::size_t at = 0;
  auto line = [&](std::string& out) {
    const std::size_t end = contents.find('\n', at);
    if (end == std::string::npos) return false;
    out = contents.substr(at, end - at);
    at = end + 1;
    return true;
  };
  std::string magic, id, sizes;
  if (!line(magic) || magic != kMagic) return fail("not a pointjet program binary");
  if (!line(id)) return fail("truncated header");
  if (id != one_line(identity))
    return fail("built for another device, driver, source or options (" + id + ")");
  if (!line(sizes)) return fail("truncated header");
  unsigned long long size = 0;
  char hash[17] = {0};
  if (std::sscanf(sizes.c_str(), "%llu %16s", &size, hash) != 2) return fail("malformed size line");
  if (contents.size() - at != size)
    return fail("holds " + std::to_string(contents.size() - at) +
                " bytes of binary, its header says " + std::to_string(size) + " (truncated?)");
  std::string binary = contents.substr(at);
  if (hex64(fnv1a64(binary)) != hash) return fail("checksum mismatch (corrupt)");
  if (binary.empty()) return fail("empty binary");
  return binary;
}

std::string read_cache_file(const std::string& dir, const std::string& name, std::string* why) {
  why->clear();
  const std::string path = dir + "/" + name;
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};  // absent (or unreadable: the same to us, build from source)
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || std::size_t(size) > kMaxFileBytes) {
    *why = "unreadable or too large";
    return {};
  }
  in.seekg(0, std::ios::beg);
  std::string contents(std::size_t(size), '\0');
  if (!in.read(contents.data(), size)) {
    *why = "read failed";
    return {};
  }
  return contents;
}

std::size_t other_program_files(const std::string& dir, const std::string& family,
                                const std::string& name) {
  const std::string stem = family.substr(0, family.find('.')) + "-";
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string file = e.path().filename().string();
    n += file != name && file.rfind(stem, 0) == 0 && e.path().extension() == ".pjbin";
  }
  return n;
}

std::vector<std::string> program_cache_read_dirs() {
  std::vector<std::string> dirs;
  for (auto& d : kernel_cache_dirs())
    if (!d.empty()) dirs.push_back(d);
  return dirs;
}

bool program_cache_reading() { return reading().load(); }

void kernel_cache_note(const std::string& message) {
  Log& l = cache_log();
  std::lock_guard<std::mutex> lock(l.mutex);
  if (!l.sink || !l.said.insert(message).second) return;
  l.sink(message);
}

}  // namespace pointjet::detail

namespace pointjet {

std::string user_kernel_cache_dir() {
  if (const char* forced = std::getenv("POINTJET_KERNEL_CACHE")) {
    const std::string f = forced;
    return f == "off" ? std::string() : f;
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg == '/')
    return std::string(xdg) + "/pointjet/kernels";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::string(home) + "/.cache/pointjet/kernels";
  return {};
}

std::string installed_kernel_cache_dir() { return POINTJET_INSTALL_KERNEL_DIR; }

std::vector<std::string> kernel_cache_dirs() {
  // POINTJET_KERNEL_CACHE names the one folder (tests, a user who wants to choose).
  if (const char* forced = std::getenv("POINTJET_KERNEL_CACHE"))
    return std::string(forced) == "off" ? std::vector<std::string>{}
                                        : std::vector<std::string>{forced};
  std::vector<std::string> dirs;
  if (std::string user = user_kernel_cache_dir(); !user.empty()) dirs.push_back(user);
  if (std::string installed = installed_kernel_cache_dir();
      !installed.empty() && (dirs.empty() || dirs.front() != installed))
    dirs.push_back(installed);
  return dirs;
}

void set_kernel_cache_log(std::function<void(const std::string&)> sink) {
  detail::Log& l = detail::cache_log();
  std::lock_guard<std::mutex> lock(l.mutex);
  l.sink = std::move(sink);
}

void set_kernel_cache_reading(bool on) { detail::reading() = on; }

}  // namespace pointjet
