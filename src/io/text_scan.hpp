// Internal: line-by-line reading of text formats with line numbers for error messages,
// and strict number parsing (the whole token must be a number).
#pragma once
#include <pointjet/errors.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace pointjet::io_detail {

// "<file>: line 12: <what>" / "<file>: byte 345: <what>" / "<file>: <what>".
[[noreturn]] void fail_at_line(const std::string& file, std::size_t line, const std::string& what);
[[noreturn]] void fail_at_byte(const std::string& file, std::size_t offset,
                               const std::string& what);
[[noreturn]] void fail(const std::string& file, const std::string& what);

// Hands out the lines of a buffer (without "\n" or "\r\n"), counting them from 1.
class LineCursor {
 public:
  explicit LineCursor(std::string_view data, std::size_t first_line = 1)
      : data_(data), next_line_(first_line) {}
  // The next line; false at the end of the data.
  bool next(std::string_view& line);
  // Like next() but skips lines that are blank or (when comment != 0) start with it.
  bool next_content(std::string_view& line, char comment = 0);
  std::size_t line_number() const { return next_line_ - 1; }  // of the last line handed out
  std::size_t offset() const { return pos_; }                 // byte offset of the rest
  std::string_view rest() const { return data_.substr(pos_); }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t next_line_;
};

// Splits a line into whitespace-separated tokens.
class Tokens {
 public:
  explicit Tokens(std::string_view line) : line_(line) {}
  bool next(std::string_view& token);
  bool at_end();              // no token left (skips whitespace)
  std::size_t count() const;  // tokens in the whole line

 private:
  std::string_view line_;
  std::size_t pos_ = 0;
};

bool is_blank(std::string_view s);
std::string_view trim(std::string_view s);

// Whole-token parses; false on anything else. Doubles accept a leading '+', "nan" and
// "inf"; integers reject fractions and out-of-range values.
bool parse_double(std::string_view token, double& value);
bool parse_size(std::string_view token, std::size_t& value);
bool parse_long(std::string_view token, long long& value);

// A token quoted for messages, cut to a readable length.
std::string quote_token(std::string_view token);

}  // namespace pointjet::io_detail
