#include "roadprof/io/fields.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace roadprof::io {

std::string TomlQuote(std::string_view text) {
  std::string q = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
      q += buf;
    } else {
      q += c;
    }
  }
  return q + "\"";
}

std::string ShortestNumber(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<int> TomlFieldReader::IntList(const FieldInfo& f, const std::vector<int>& fallback) {
  const std::vector<double> numbers =
      section_.NumberArray(f.key, std::vector<double>(fallback.begin(), fallback.end()));
  std::vector<int> out;
  for (double v : numbers) {
    // (Compared before the cast: casting 1e300 to int is undefined.)
    if (!(v >= static_cast<double>(f.min) && v <= static_cast<double>(f.max)) || v != std::floor(v))
      section_.Fail(f.key, "must be integers in [" + std::to_string(f.min) + ", " +
                               std::to_string(f.max) + "]");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

void TomlFieldWriter::Line(const FieldInfo& f, const std::string& value) {
  if ((f.scope & scope_) == 0) return;
  if (std::find(skip_.begin(), skip_.end(), f.key) != skip_.end()) return;
  text_ += std::string(f.key) + " = " + value + "\n";
}

}  // namespace roadprof::io
