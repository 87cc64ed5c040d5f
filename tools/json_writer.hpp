// A flat JSON object, one key per line, keys in insertion order: what `--json` prints.
// One key per line keeps it readable and easy to pick apart in a shell script.
#pragma once
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

namespace pointjet::cli {

class JsonObject {
 public:
  void add(const std::string& key, double value) {
    // JSON has no NaN/Inf: an undefined figure is null.
    // The shortest of %.15g / %.17g that reads back to the same double.
    char buf[32];
    if (!std::isfinite(value)) {
      std::snprintf(buf, sizeof buf, "null");
    } else {
      std::snprintf(buf, sizeof buf, "%.15g", value);
      if (std::strtod(buf, nullptr) != value) std::snprintf(buf, sizeof buf, "%.17g", value);
    }
    fields_.emplace_back(key, buf);
  }
  void add(const std::string& key, std::size_t value) {
    fields_.emplace_back(key, std::to_string(value));
  }
  void add(const std::string& key, bool value) {
    fields_.emplace_back(key, value ? "true" : "false");
  }
  void add(const std::string& key, const std::string& value) {
    fields_.emplace_back(key, quoted(value));
  }
  void add(const std::string& key, const char* value) { add(key, std::string(value)); }

  std::string str() const {
    std::string s = "{\n";
    for (std::size_t i = 0; i < fields_.size(); ++i)
      s += "  " + quoted(fields_[i].first) + ": " + fields_[i].second +
           (i + 1 < fields_.size() ? ",\n" : "\n");
    return s + "}\n";
  }

 private:
  static std::string quoted(const std::string& v) {
    std::string s = "\"";
    for (char c : v) {
      switch (c) {
        case '"':
          s += "\\\"";
          break;
        case '\\':
          s += "\\\\";
          break;
        case '\n':
          s += "\\n";
          break;
        case '\t':
          s += "\\t";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            s += buf;
          } else {
            s += c;
          }
      }
    }
    return s + "\"";
  }
  std::vector<std::pair<std::string, std::string>> fields_;
};

}  // namespace pointjet::cli
