#pragma once
// TOML definition files (vehicles, studies). TomlSection reads typed fields
// with defaults, remembers which keys it was asked for, and RejectUnknown()
// refuses any other key, so a typo ("stifness") is an error that names the
// file, line and key rather than a silently ignored line.
#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/error.h"

namespace roadprof::io {

// Parses a TOML file; syntax errors name the file and line.
toml::table ParseTomlFile(const std::string& path);
toml::table ParseTomlText(std::string_view text, const std::string& source);

class TomlSection {
 public:
  // `prefix` is the dotted path of this table ("" at the top), for messages.
  TomlSection(const toml::table& table, std::string source, std::string prefix = "");

  bool Has(std::string_view key) const;
  // Numbers must be finite (TOML's inf and nan are refused with file:line:key).
  double Number(std::string_view key, double fallback);
  double Number(std::string_view key);  // required
  // Integers are refused outside [min, max] (file:line:key), so that a value
  // is never narrowed silently: use Int() for an int field, Seed() for a seed.
  long long Integer(std::string_view key, long long fallback,
                    long long min = std::numeric_limits<long long>::min(),
                    long long max = std::numeric_limits<long long>::max());
  int Int(std::string_view key, int fallback, int min = std::numeric_limits<int>::min(),
          int max = std::numeric_limits<int>::max());
  std::uint64_t Seed(std::string_view key, std::uint64_t fallback);
  std::string String(std::string_view key, std::string fallback);
  std::string String(std::string_view key);  // required
  bool Bool(std::string_view key, bool fallback);
  std::vector<double> NumberArray(std::string_view key, std::vector<double> fallback);
  std::vector<std::string> StringArray(std::string_view key, std::vector<std::string> fallback);
  std::optional<TomlSection> Table(std::string_view key);
  std::vector<TomlSection> TableArray(std::string_view key);

  // Throws InputError for the first key that no accessor asked for.
  void RejectUnknown() const;
  // Location of `key` (or of this table when key is empty), for messages.
  InputLocation Where(std::string_view key = "") const;
  // Throws InputError at `key` with `message`.
  [[noreturn]] void Fail(std::string_view key, std::string_view message) const;
  const std::string& source() const { return source_; }

 private:
  const toml::node* Get(std::string_view key);
  std::string FieldName(std::string_view key) const;

  const toml::table* table_;
  std::string source_;
  std::string prefix_;
  std::vector<std::string> used_;
};

}  // namespace roadprof::io
