#pragma once
// JSON files (models, metrics). Files are read with io::ReadTextFile (size
// cap, UTF-8); every parse error, including a number too large for a double
// (1e999), is an InputError naming the file, line and column.
//
// Nesting is capped at kMaxJsonDepth arrays and objects, on read and on
// write: nlohmann's parser is iterative, but copying, dumping and walking a
// value recurse once per level, so a file nested 50 000 deep would overflow
// the stack wherever it is used. No roadprof file nests deeper than 8.
#include <nlohmann/json.hpp>
#include <string>

namespace roadprof::io {

inline constexpr int kMaxJsonDepth = 64;

nlohmann::json ReadJsonFile(const std::string& path);
// The same on text in memory; `source` names it in messages.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);
// Arrays and objects nested in j, counted without recursion (a scalar: 0).
int JsonDepth(const nlohmann::json& j);
// Pretty-printed, written atomically; refuses (InputError naming the path)
// a value nested deeper than kMaxJsonDepth.
void WriteJsonFile(const std::string& path, const nlohmann::json& j);

// Checks j["format"] == format and j["format_version"] == version; the
// error names the file and the field.
void RequireJsonFormat(const nlohmann::json& j, const std::string& path, const std::string& format,
                       int version);

}  // namespace roadprof::io
