#include "io/text_scan.hpp"

#include <charconv>

namespace pointjet::io_detail {

void fail_at_line(const std::string& file, std::size_t line, const std::string& what) {
  throw InputError(file + ": line " + std::to_string(line) + ": " + what);
}
void fail_at_byte(const std::string& file, std::size_t offset, const std::string& what) {
  throw InputError(file + ": byte " + std::to_string(offset) + ": " + what);
}
void fail(const std::string& file, const std::string& what) {
  throw InputError(file + ": " + what);
}

bool LineCursor::next(std::string_view& line) {
  if (pos_ >= data_.size()) return false;
  std::size_t end = data_.find('\n', pos_);
  std::size_t stop = end == std::string_view::npos ? data_.size() : end;
  line = data_.substr(pos_, stop - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end == std::string_view::npos ? data_.size() : end + 1;
  ++next_line_;
  return true;
}

bool LineCursor::next_content(std::string_view& line, char comment) {
  while (next(line)) {
    std::string_view t = trim(line);
    if (t.empty() || (comment != 0 && t.front() == comment)) continue;
    return true;
  }
  return false;
}

namespace {
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
}  // namespace

bool Tokens::next(std::string_view& token) {
  while (pos_ < line_.size() && is_space(line_[pos_])) ++pos_;
  if (pos_ >= line_.size()) return false;
  std::size_t start = pos_;
  while (pos_ < line_.size() && !is_space(line_[pos_])) ++pos_;
  token = line_.substr(start, pos_ - start);
  return true;
}

bool Tokens::at_end() {
  while (pos_ < line_.size() && is_space(line_[pos_])) ++pos_;
  return pos_ >= line_.size();
}

std::size_t Tokens::count() const {
  Tokens t(line_);
  std::size_t n = 0;
  std::string_view tok;
  while (t.next(tok)) ++n;
  return n;
}

bool is_blank(std::string_view s) { return trim(s).empty(); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (is_space(s.front()) || s.front() == '\n')) s.remove_prefix(1);
  while (!s.empty() && (is_space(s.back()) || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

bool parse_double(std::string_view token, double& value) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  if (token.empty()) return false;
  auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  // from_chars reports out-of-range values (1e999) as an error: they are bad numbers.
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

bool parse_long(std::string_view token, long long& value) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  if (token.empty()) return false;
  auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

bool parse_size(std::string_view token, std::size_t& value) {
  long long v = 0;
  if (!parse_long(token, v) || v < 0) return false;
  value = static_cast<std::size_t>(v);
  return true;
}

std::string quote_token(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (char c : token.substr(0, kMax)) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u >= 32 && u < 127) {
      out += c;
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    }
  }
  out += token.size() > kMax ? "'..." : "'";
  return out;
}

}  // namespace pointjet::io_detail
