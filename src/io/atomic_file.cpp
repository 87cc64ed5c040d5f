// Atomic file replacement: temp file in the same folder (so rename cannot cross file
// systems), fsync, rename over the destination, fsync the folder.
#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <streambuf>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace pointjet {
namespace {

std::string os_error() { return std::strerror(errno); }

constexpr std::size_t kNameMax = 255;  // NAME_MAX of Linux file systems

// A stream buffer over a file descriptor that remembers the first write error.
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd), buf_(1 << 20) { setp(buf_.data(), buf_.data() + buf_.size()); }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const char* p = pbase();
    std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    while (n > 0 && error_ == 0) {
      ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        break;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    setp(buf_.data(), buf_.data() + buf_.size());
    return error_ == 0;
  }
  int fd_;
  std::vector<char> buf_;
  int error_ = 0;
};

// Creates an unused temp file next to `path`; returns its name and descriptor. The mode
// goes through the umask like any new file's.
int create_temp(const std::filesystem::path& path, std::string& temp_name) {
  static std::atomic<unsigned> counter{0};
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string suffix =
        ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    // A name of up to 255 bytes is valid: its temporary name keeps as much of it as fits.
    std::string base = path.filename().string();
    const std::size_t room = kNameMax - 1 - suffix.size();
    if (base.size() > room) base.resize(room);
    temp_name = (dir / ("." + base + suffix)).string();
    int fd = ::open(temp_name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST)
      throw InputError(path.string() + ": cannot create a temporary file in '" + dir.string() +
                       "': " + os_error());
  }
  throw InputError(path.string() + ": cannot find a free temporary file name");
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           const std::vector<std::string>& protected_paths) {
  for (const auto& p : protected_paths)
    if (same_file(path, p))
      throw InputError(path + ": refusing to overwrite the input file '" + p + "'");
  struct stat existing;
  const bool exists = ::stat(path.c_str(), &existing) == 0;
  if (exists && !S_ISREG(existing.st_mode))
    throw InputError(path + ": exists and is not a regular file");

  std::string temp;
  int fd = create_temp(path, temp);
  auto abandon = [&] {
    if (fd >= 0) ::close(fd);
    fd = -1;
    ::unlink(temp.c_str());
  };
  try {
    if (exists) (void)::fchmod(fd, existing.st_mode & 07777);  // a replaced file keeps its mode
    FdBuf buf(fd);
    std::ostream out(&buf);
    try {
      write(out);
    } catch (const InputError&) {
      // The writer saw a failed stream: the descriptor knows why (ENOSPC, EFBIG, EIO).
      if (buf.error() != 0)
        throw InputError(path + ": writing failed: " + std::strerror(buf.error()));
      throw;
    }
    out.flush();
    if (buf.error() != 0 || !out)
      throw InputError(path +
                       ": writing failed: " + std::strerror(buf.error() ? buf.error() : EIO));
    if (::fsync(fd) != 0) throw InputError(path + ": fsync failed: " + os_error());
    const int closing = fd;
    fd = -1;
    if (::close(closing) != 0) throw InputError(path + ": closing failed: " + os_error());
    if (::rename(temp.c_str(), path.c_str()) != 0)
      throw InputError(path + ": rename failed: " + os_error());
  } catch (...) {
    abandon();
    throw;
  }
  // Make the rename itself durable. A failure here leaves a complete file: not an error.
  const auto dir = std::filesystem::path(path).has_parent_path()
                       ? std::filesystem::path(path).parent_path()
                       : std::filesystem::path(".");
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace pointjet
