#include "roadprof/io/json_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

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

// Thrown by the parser callback at the first array or object too deep.
struct TooDeep {};

// The byte at which text's arrays and objects first nest deeper than
// kMaxJsonDepth (only for the message: the parser decides).
size_t TooDeepAt(const std::string& text) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if ((c == '[' || c == '{') && ++depth > kMaxJsonDepth) {
      return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return 0;
}

}  // namespace

int JsonDepth(const nlohmann::json& j) {
  // An explicit stack: a recursive walk is what the cap protects against.
  int deepest = 0;
  std::vector<std::pair<const nlohmann::json*, int>> stack = {{&j, 0}};
  while (!stack.empty()) {
    const auto [v, d] = stack.back();
    stack.pop_back();
    if (!v->is_structured()) continue;
    deepest = std::max(deepest, d + 1);
    for (const auto& child : *v) stack.emplace_back(&child, d + 1);
  }
  return deepest;
}

nlohmann::json ReadJsonFile(const std::string& path) {
  return ParseJsonText(ReadTextFile(path), path);
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& path) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError({path, 0, ""}, "empty file");
  try {
    // nlohmann's callback sees the depth of each value as it starts (0 at
    // the top): refusing there keeps the parse itself bounded too.
    const nlohmann::json::parser_callback_t cap = [](int depth, nlohmann::json::parse_event_t event,
                                                     nlohmann::json&) {
      if ((event == nlohmann::json::parse_event_t::object_start ||
           event == nlohmann::json::parse_event_t::array_start) &&
          depth >= kMaxJsonDepth)
        throw TooDeep{};
      return true;
    };
    return nlohmann::json::parse(text, cap);
  } catch (const TooDeep&) {
    const auto [line, column] = LineAndColumn(text, TooDeepAt(text));
    throw InputError({path, line, ""}, "column " + std::to_string(column) +
                                           ": arrays and objects nested deeper than " +
                                           std::to_string(kMaxJsonDepth) +
                                           " levels, roadprof's limit (its own files nest a "
                                           "few levels): not a roadprof file");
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
  if (JsonDepth(j) > kMaxJsonDepth)
    throw InputError({path, 0, ""}, "refusing to write JSON nested deeper than " +
                                        std::to_string(kMaxJsonDepth) + " levels");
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
