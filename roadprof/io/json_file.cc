#include "roadprof/io/json_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <tuple>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"

namespace roadprof::io {
namespace {

// 1-based line and column of byte offset `byte` in text.
std::pair<int, int> LineAndColumn(const std::string& text, size_t byte) {
  byte = std::min(byte, text.size());
  int line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < byte; ++i)
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  return {line, static_cast<int>(byte - line_start) + 1};
}

// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
std::string Bare(const char* what) {
  std::string s = what;
  if (s.rfind("[json.exception.", 0) == 0) {
    const size_t close = s.find("] ");
    if (close != std::string::npos) s.erase(0, close + 2);
  }
  return s;
}

}  // namespace

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadTextFile(path);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError({path, 0, ""}, "empty file");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based: the byte after the last one read.
    const auto [line, column] = LineAndColumn(text, e.byte > 0 ? e.byte - 1 : 0);
    throw InputError({path, line, ""},
                     "column " + std::to_string(column) + ": invalid JSON: " + Bare(e.what()));
  } catch (const nlohmann::json::exception& e) {
    // A number too large for a double (1e999) is an out_of_range error with
    // no position; find the number it quotes to say where it is.
    std::string msg = Bare(e.what());
    int line = 0, column = 0;
    const size_t q1 = msg.find('\''), q2 = msg.rfind('\'');
    if (q1 != std::string::npos && q2 > q1 + 1) {
      const size_t at = text.find(msg.substr(q1 + 1, q2 - q1 - 1));
      if (at != std::string::npos) std::tie(line, column) = LineAndColumn(text, at);
    }
    throw InputError(
        {path, line, ""},
        (column > 0 ? "column " + std::to_string(column) + ": " : "") + "invalid JSON: " + msg);
  }
}

void WriteJsonFile(const std::string& path, const nlohmann::json& j) {
  // (dump() writes NaN as null: result files use null for "undefined", e.g.
  // the correlation of a constant estimate, so it is not refused here.)
  WriteFileAtomic(path, j.dump(2) + "\n");
}

void RequireJsonFormat(const nlohmann::json& j, const std::string& path, const std::string& format,
                       int version) {
  if (!j.is_object()) throw InputError({path, 1, ""}, "expected a JSON object");
  if (!j.contains("format") || !j["format"].is_string() || j["format"] != format)
    throw InputError({path, 0, "format"}, "not a " + format + " file");
  const auto& v = j["format_version"];
  if (!j.contains("format_version") || !v.is_number_integer())
    throw InputError({path, 0, "format_version"}, "missing or not an integer");
  // Read as the JSON's own integer type: get<int>() would wrap 99999999999999.
  const std::string shown = v.dump();
  if (!(v.is_number_unsigned() ? v.get<std::uint64_t>() == static_cast<std::uint64_t>(version)
                               : v.get<std::int64_t>() == version))
    throw InputError({path, 0, "format_version"}, "version " + SanitizeForMessage(shown, 30) +
                                                      " is not supported (this roadprof reads " +
                                                      std::to_string(version) + ")");
}

}  // namespace roadprof::io
