#pragma once
// JSON files (models, metrics). Files are read with io::ReadTextFile (size
// cap, UTF-8); every parse error, including a number too large for a double
// (1e999), is an InputError naming the file, line and column.
#include <nlohmann/json.hpp>
#include <string>

namespace roadprof::io {

nlohmann::json ReadJsonFile(const std::string& path);
// Pretty-printed, written atomically.
void WriteJsonFile(const std::string& path, const nlohmann::json& j);

// Checks j["format"] == format and j["format_version"] == version; the
// error names the file and the field.
void RequireJsonFormat(const nlohmann::json& j, const std::string& path, const std::string& format,
                       int version);

}  // namespace roadprof::io
