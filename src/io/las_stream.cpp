// Uncompressed LAS as a stream of positions, for tiled runs (tiles.hpp): the header and
// VLRs are parsed and checked by the in-core reader's code (read_las_head), then the
// point records are read a chunk at a time and only x, y and z decoded, as read_las
// decodes them.
#include "io/las_read.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/tiles.hpp>

#include <algorithm>
#include <fstream>
#include <vector>

namespace pointjet::io_detail {
namespace {

class LasReader : public PointReader {
 public:
  explicit LasReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw InputError(path + ": cannot open");
    in_.seekg(0, std::ios::end);
    const std::streamoff end = in_.tellg();
    if (end < 0) throw InputError(path + ": cannot read its size (not a file?)");
    const auto size = static_cast<std::uint64_t>(end);
    // The fixed header first, then as far as the offset to the points it gives.
    std::string head = bytes(0, las_head_bytes({}, size));
    const std::size_t need = las_head_bytes(head, size);
    if (need > head.size()) head += bytes(head.size(), need - head.size());
    layout_ = read_las_head(head, size, path);
    rewind();
  }

  std::size_t size() const override { return static_cast<std::size_t>(layout_.count); }
  void rewind() override {
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(layout_.at));
    next_ = 0;
  }
  std::size_t read(Points& chunk, std::size_t max) override {
    const std::size_t m = std::min<std::size_t>(max, size() - next_);
    chunk.resize(m);
    if (m == 0) return 0;
    buffer_.resize(m * layout_.record);
    in_.read(reinterpret_cast<char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size()));
    if (static_cast<std::size_t>(in_.gcount()) != buffer_.size())
      throw InputError(
          path_ + ": truncated: the file ends inside point " +
          std::to_string(next_ + static_cast<std::size_t>(in_.gcount()) / layout_.record) + " of " +
          std::to_string(size()) + " (it shrank while being read)");
    for (std::size_t i = 0; i < m; ++i) {
      const unsigned char* r = buffer_.data() + i * layout_.record;
      for (int a = 0; a < 3; ++a) chunk[i][a] = las_position(r, a, layout_.scale, layout_.offset);
    }
    next_ += m;
    return m;
  }

 private:
  // `n` bytes from `at`, fewer at the end of the file.
  std::string bytes(std::size_t at, std::size_t n) {
    std::string b(n, '\0');
    in_.seekg(static_cast<std::streamoff>(at));
    in_.read(b.data(), static_cast<std::streamsize>(n));
    b.resize(static_cast<std::size_t>(in_.gcount()));
    in_.clear();
    return b;
  }

  std::string path_;
  std::ifstream in_;
  LasPoints layout_;
  std::size_t next_ = 0;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<PointReader> open_las_point_reader(const std::string& path) {
  return std::make_unique<LasReader>(path);
}

}  // namespace pointjet::io_detail
