// Streaming positions in and per-point results out, for tiled runs (tiles.hpp): binary
// PLY, XYZ and LAS (las_stream.cpp) are read in chunks, never whole; the PLY writer puts each
// record at its input index, so tiles may arrive in any order.
#include "io/formats.hpp"
#include "io/las_read.hpp"
#include "io/ply_header.hpp"
#include "io/scalar_type.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/tiles.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include <fcntl.h>
#include <unistd.h>

namespace pointjet {
namespace {

using io_detail::PlyFormat;
using io_detail::ScalarType;

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Binary PLY: the vertex element's fixed-size records, x y z decoded per chunk.
class PlyReader : public PointReader {
 public:
  explicit PlyReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw InputError(path + ": cannot open");
    std::string head(1 << 16, '\0');
    in_.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(in_.gcount()));
    const io_detail::PlyHeader h = io_detail::parse_ply_header(head, path);
    if (h.format == PlyFormat::Ascii)
      throw InputError(path + ": ASCII PLY is not streamed (tiles read binary PLY, XYZ)");
    big_endian_ = h.format == PlyFormat::BinaryBigEndian;
    std::size_t offset = h.data_offset;
    bool found = false;
    for (const io_detail::PlyElement& e : h.elements) {
      std::size_t record = 0;
      for (const io_detail::PlyProperty& p : e.properties) {
        if (p.is_list) {
          if (e.name == "vertex" || !found)
            throw InputError(path + ": list properties before or in `vertex` are not streamed");
          continue;
        }
        if (e.name == "vertex") {
          for (int a = 0; a < 3; ++a)
            if (p.name == std::string(1, char('x' + a))) {
              axis_offset_[a] = record;
              axis_type_[a] = p.type;
              have_ |= 1 << a;
            }
        }
        record += io_detail::scalar_size(p.type);
      }
      if (e.name == "vertex") {
        found = true;
        record_ = record;
        n_ = e.count;
        break;
      }
      offset += record * e.count;
    }
    if (!found || have_ != 7) throw InputError(path + ": no vertex element with x, y and z");
    data_offset_ = offset;
    rewind();
  }

  std::size_t size() const override { return n_; }
  void rewind() override {
    in_.clear();
    in_.seekg(std::streamoff(data_offset_));
    next_ = 0;
  }
  std::size_t read(Points& chunk, std::size_t max) override {
    const std::size_t m = std::min(max, n_ - next_);
    chunk.resize(m);
    if (m == 0) return 0;
    buffer_.resize(m * record_);
    in_.read(reinterpret_cast<char*>(buffer_.data()), std::streamsize(buffer_.size()));
    if (std::size_t(in_.gcount()) != buffer_.size())
      throw InputError(path_ + ": the file ends inside vertex " + std::to_string(next_ + m));
    for (std::size_t i = 0; i < m; ++i) {
      const unsigned char* r = buffer_.data() + i * record_;
      for (int a = 0; a < 3; ++a)
        chunk[i][a] = io_detail::decode_scalar(r + axis_offset_[a], axis_type_[a], big_endian_);
    }
    next_ += m;
    return m;
  }

 private:
  std::string path_;
  std::ifstream in_;
  bool big_endian_ = false;
  std::size_t data_offset_ = 0, record_ = 0, n_ = 0, next_ = 0;
  std::size_t axis_offset_[3] = {0, 0, 0};
  ScalarType axis_type_[3] = {ScalarType::Float64, ScalarType::Float64, ScalarType::Float64};
  int have_ = 0;
  std::vector<unsigned char> buffer_;
};

// XYZ text: the first three numbers of every line that is not empty or a # comment.
class XyzReader : public PointReader {
 public:
  explicit XyzReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw InputError(path + ": cannot open");
    std::string line;
    while (std::getline(in_, line))
      if (is_record(line)) ++n_;
    rewind();
  }
  std::size_t size() const override { return n_; }
  void rewind() override {
    in_.clear();
    in_.seekg(0);
    line_no_ = 0;
  }
  std::size_t read(Points& chunk, std::size_t max) override {
    chunk.clear();
    std::string line;
    while (chunk.size() < max && std::getline(in_, line)) {
      ++line_no_;
      if (!is_record(line)) continue;
      const char* p = line.c_str();
      Vec3 v;
      for (int a = 0; a < 3; ++a) {
        char* end = nullptr;
        errno = 0;
        v[a] = std::strtod(p, &end);
        if (end == p) throw InputError(path_ + ":" + std::to_string(line_no_) + ": expected x y z");
        p = end;
      }
      chunk.push_back(v);
    }
    return chunk.size();
  }

 private:
  static bool is_record(const std::string& line) {
    const auto first = line.find_first_not_of(" \t\r");
    return first != std::string::npos && line[first] != '#';
  }
  std::string path_;
  std::ifstream in_;
  std::size_t n_ = 0, line_no_ = 0;
};

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, PointReaderFactory>& registry() {
  static std::map<std::string, PointReaderFactory> r;
  return r;
}

// A record of the tile writer: x y z nx ny nz k1 k2 quality.
constexpr std::size_t kFields = 9;
constexpr std::size_t kRecord = kFields * sizeof(double);

std::string os_error() { return std::strerror(errno); }

class PlyPointWriter : public PointWriter {
 public:
  PlyPointWriter(const std::string& path, std::size_t n) : path_(path), n_(n) {
    const std::filesystem::path p(path);
    temp_ = (p.parent_path() / ("." + p.filename().string() + ".tiles.tmp")).string();
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path + ": cannot write (" + os_error() + ")");
    header_ = "ply\nformat binary_little_endian 1.0\ncomment pointjet tiles\nelement vertex " +
              std::to_string(n) + "\n";
    for (const char* name : {"x", "y", "z", "nx", "ny", "nz", "k1", "k2", "quality"})
      header_ += std::string("property double ") + name + "\n";
    header_ += "end_header\n";
    put(header_.data(), header_.size(), 0);
    if (::ftruncate(fd_, off_t(header_.size() + n * kRecord)) != 0) fail();
  }
  ~PlyPointWriter() override {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(temp_.c_str());
  }

  void write(const std::vector<std::uint64_t>& index, const Cloud& out) override {
    if (index.size() != out.size() || out.normals.size() != out.size() ||
        out.k1.size() != out.size() || out.quality.size() != out.size())
      throw InputError(path_ + ": a tile's outputs are incomplete");
    // Runs of consecutive indices go out in one write each, at most kRun records long
    // (a buffer of a few MB, not a copy of a tile that is one run).
    constexpr std::size_t kRun = 1 << 16;
    std::vector<double> run;
    std::size_t m = 0;
    while (m < index.size()) {
      std::size_t e = m + 1;
      while (e < index.size() && e - m < kRun && index[e] == index[e - 1] + 1) ++e;
      run.resize((e - m) * kFields);
      for (std::size_t i = m; i < e; ++i) {
        double* r = run.data() + (i - m) * kFields;
        for (int a = 0; a < 3; ++a) {
          r[a] = out.positions[i][a];
          r[3 + a] = out.normals[i][a];
        }
        r[6] = out.k1[i];
        r[7] = out.k2[i];
        r[8] = out.quality[i];
      }
      if (index[e - 1] >= n_) throw InputError(path_ + ": a point index beyond the cloud");
      put(run.data(), run.size() * sizeof(double), header_.size() + index[m] * kRecord);
      written_ += e - m;
      m = e;
    }
  }

  void commit() override {
    if (written_ != n_)
      throw InputError(path_ + ": " + std::to_string(written_) + " of " + std::to_string(n_) +
                       " points were written");
    if (::fsync(fd_) != 0) fail();
    ::close(fd_);
    fd_ = -1;
    if (::rename(temp_.c_str(), path_.c_str()) != 0) fail();
    committed_ = true;
    const std::string dir = std::filesystem::path(path_).parent_path().string();
    const int d = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d >= 0) {
      ::fsync(d);
      ::close(d);
    }
  }

 private:
  [[noreturn]] void fail() { throw InputError(path_ + ": cannot write (" + os_error() + ")"); }
  void put(const void* data, std::size_t bytes, std::size_t at) {
    const char* p = static_cast<const char*>(data);
    while (bytes > 0) {
      const ssize_t w = ::pwrite(fd_, p, bytes, off_t(at));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) fail();
      p += w;
      at += std::size_t(w);
      bytes -= std::size_t(w);
    }
  }

  std::string path_, temp_, header_;
  std::size_t n_ = 0, written_ = 0;
  int fd_ = -1;
  bool committed_ = false;
};

// Part files: (index, record) pairs in the order the tile wrote them.
constexpr std::size_t kPartRecord = sizeof(std::uint64_t) + kRecord;

class PartWriter : public PointWriter {
 public:
  explicit PartWriter(const std::string& path) : path_(path) {
    const std::filesystem::path p(path);
    temp_ = (p.parent_path() / ("." + p.filename().string() + ".tmp")).string();
    out_.open(temp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw InputError(path + ": cannot write");
  }
  ~PartWriter() override {
    if (!committed_) {
      out_.close();
      std::remove(temp_.c_str());
    }
  }
  void write(const std::vector<std::uint64_t>& index, const Cloud& c) override {
    std::vector<unsigned char> buf(index.size() * kPartRecord);
    for (std::size_t m = 0; m < index.size(); ++m) {
      double r[kFields];
      for (int a = 0; a < 3; ++a) {
        r[a] = c.positions[m][a];
        r[3 + a] = c.normals[m][a];
      }
      r[6] = c.k1[m];
      r[7] = c.k2[m];
      r[8] = c.quality[m];
      std::memcpy(buf.data() + m * kPartRecord, &index[m], sizeof(std::uint64_t));
      std::memcpy(buf.data() + m * kPartRecord + sizeof(std::uint64_t), r, kRecord);
    }
    out_.write(reinterpret_cast<const char*>(buf.data()), std::streamsize(buf.size()));
    if (!out_) throw InputError(path_ + ": cannot write");
  }
  void commit() override {
    out_.close();
    if (!out_ || std::rename(temp_.c_str(), path_.c_str()) != 0)
      throw InputError(path_ + ": cannot write (" + os_error() + ")");
    committed_ = true;
  }

 private:
  std::string path_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace

std::unique_ptr<PointWriter> part_point_writer(const std::string& path) {
  return std::make_unique<PartWriter>(path);
}

std::size_t merge_part(const std::string& part, PointWriter& to, std::size_t chunk_points) {
  std::ifstream in(part, std::ios::binary);
  if (!in) throw InputError(part + ": cannot open");
  std::vector<unsigned char> buf(chunk_points * kPartRecord);
  std::size_t total = 0;
  for (;;) {
    in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(buf.size()));
    const std::size_t bytes = std::size_t(in.gcount());
    if (bytes % kPartRecord != 0) throw InputError(part + ": truncated part file");
    const std::size_t m = bytes / kPartRecord;
    if (m == 0) break;
    std::vector<std::uint64_t> index(m);
    Cloud c;
    c.positions.resize(m);
    c.normals.resize(m);
    c.k1.resize(m);
    c.k2.resize(m);
    c.quality.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      const unsigned char* p = buf.data() + i * kPartRecord;
      double r[kFields];
      std::memcpy(&index[i], p, sizeof(std::uint64_t));
      std::memcpy(r, p + sizeof(std::uint64_t), kRecord);
      c.positions[i] = Vec3(r[0], r[1], r[2]);
      c.normals[i] = Vec3(r[3], r[4], r[5]);
      c.k1[i] = r[6];
      c.k2[i] = r[7];
      c.quality[i] = r[8];
    }
    to.write(index, c);
    total += m;
  }
  return total;
}

void register_point_reader(const std::string& extension, PointReaderFactory factory) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry()[lower(extension)] = std::move(factory);
}

std::unique_ptr<PointReader> open_point_reader(const std::string& path) {
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    for (const auto& [extension, factory] : registry())
      if (ends_with(lower(path), extension)) return factory(path);
  }
  if (ends_with(lower(path), ".laz")) io_detail::fail_laz(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::string head(512, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  // As read_cloud: by content, then by name (a LAS file too short to say "LASF").
  FileFormat format = detect_file_format(head);
  if (format == FileFormat::Auto && ends_with(lower(path), ".las")) format = FileFormat::Las;
  switch (format) {
    case FileFormat::Ply:
      return std::make_unique<PlyReader>(path);
    case FileFormat::Xyz:
      return std::make_unique<XyzReader>(path);
    case FileFormat::Las:
      return io_detail::open_las_point_reader(path);
    default:
      throw InputError(path + ": tiles stream binary PLY, uncompressed LAS and XYZ");
  }
}

std::unique_ptr<PointWriter> ply_point_writer(const std::string& path, std::size_t n) {
  return std::make_unique<PlyPointWriter>(path, n);
}

}  // namespace pointjet
