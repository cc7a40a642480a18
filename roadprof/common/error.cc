#include "roadprof/common/error.h"

#include <algorithm>
#include <cstdio>

namespace roadprof {

std::string SanitizeForMessage(std::string_view text, size_t max_chars, bool keep_newlines) {
  std::string s;
  s.reserve(std::min(text.size(), max_chars == 0 ? text.size() : max_chars) + 8);
  const auto u = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
  size_t i = 0;
  for (; i < text.size();) {
    if (max_chars > 0 && s.size() >= max_chars) break;
    const unsigned char c = u(i);
    // Length of a valid UTF-8 sequence starting at i (0 if not valid).
    size_t len = 0;
    if ((c >= 0x20 && c < 0x7F) || (keep_newlines && c == '\n')) {
      len = 1;
    } else if (c >= 0xC2 && c <= 0xF4) {
      const size_t want = c <= 0xDF ? 2 : c <= 0xEF ? 3 : 4;
      len = want;
      for (size_t k = 1; k < want; ++k)
        if (i + k >= text.size() || (u(i + k) & 0xC0) != 0x80) len = 0;
    }
    if (len == 0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      s += buf;
      ++i;
    } else {
      s.append(text.data() + i, len);
      i += len;
    }
  }
  if (i < text.size()) s += "...";
  return s;
}

std::string QuoteForMessage(std::string_view text) {
  return "\"" + SanitizeForMessage(text, 40) + "\"";
}

std::string FormatInputError(const InputLocation& where, std::string_view what) {
  std::string s;
  if (!where.file.empty()) {
    s += SanitizeForMessage(where.file, 256);
    if (where.line > 0) {
      s += ':';
      s += std::to_string(where.line);
    }
    s += ": ";
  }
  if (!where.field.empty()) {
    s += "field '";
    s += SanitizeForMessage(where.field, 64);
    s += "': ";
  }
  // Messages are short by construction; the cut is a backstop.
  s += SanitizeForMessage(what, 2000, true);
  return s;
}

InputError::InputError(InputLocation where, std::string_view what)
    : std::runtime_error(FormatInputError(where, what)), where_(std::move(where)), bare_(what) {}

namespace {
std::string CheckMessage(std::string_view condition, std::string_view message, const char* file,
                         int line) {
  // The path from roadprof/ on (the build's absolute prefix says nothing).
  std::string_view f(file);
  const size_t at = f.rfind("roadprof/");
  if (at != std::string_view::npos) f.remove_prefix(at);
  return std::string(message) + " [" + std::string(f) + ":" + std::to_string(line) + ": check " +
         std::string(condition) + " failed]";
}
}  // namespace

InternalError::InternalError(std::string_view condition, std::string_view message, const char* file,
                             int line)
    : std::logic_error(CheckMessage(condition, message, file, line)), file_(file), line_(line) {}

void FailCheck(const char* condition, std::string_view message, const char* file, int line) {
  throw InternalError(condition, message, file, line);
}

}  // namespace roadprof
