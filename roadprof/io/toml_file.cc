#include "roadprof/io/toml_file.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "roadprof/io/atomic_file.h"

namespace roadprof::io {
namespace {

// Nesting limits, checked on the text before toml++ parses it. toml++ caps
// inline arrays and tables at 256 levels (TOML_MAX_NESTED_VALUES), but not
// tables made by dotted keys ([a.a.a...] or a.a.a... = 1), and it builds and
// destroys tables recursively: a key of 50 000 parts overflows the stack.
// roadprof's own files use two brackets and two key parts at most; these
// limits bound any table at 16 x 16 + 16 levels. (roadprof's TOML writers,
// StudyToToml and the field lists, write fixed, flat shapes.)
constexpr int kMaxTomlBrackets = 16;  // [ and { open at once, outside strings
constexpr int kMaxTomlKeyParts = 16;  // dotted parts of one key or header

// Refuses text nested beyond kMaxTomlBrackets or with a key of more than
// kMaxTomlKeyParts parts. A lexical scan: strings and comments are skipped;
// any other '.' counts towards the key (or value) it is in, which a ','
// '=', bracket or line break ends (a number or date holds one dot at most).
void CheckTomlNesting(std::string_view text, const std::string& source) {
  int line = 1, brackets = 0, dots = 0;
  auto fail = [&](const std::string& why) {
    throw InputError({source, line, ""}, "invalid TOML: " + why + " (roadprof's limit)");
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      dots = 0;
    } else if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      // Basic ("...", """...""") or literal ('...', '''...''') string;
      // only basic ones have escapes.
      const size_t quotes = text.compare(i, 3, std::string(3, c)) == 0 ? 3 : 1;
      const std::string close(quotes, c);
      size_t j = i + quotes;
      for (; j < text.size() && text.compare(j, quotes, close) != 0; ++j) {
        // A one-line string ends at its line's end at the latest (toml++
        // refuses it there): the scan goes on from the line break, as the
        // parser would.
        if (quotes == 1 && text[j] == '\n') break;
        if (c == '"' && text[j] == '\\' && j + 1 < text.size() &&
            !(quotes == 1 && text[j + 1] == '\n'))
          ++j;
        if (text[j] == '\n') ++line;
      }
      if (quotes == 1 && j < text.size() && text[j] == '\n') {
        i = j - 1;
        continue;
      }
      i = j + quotes - 1;  // the closing delimiter's last quote
      // A multi-line string may end in up to two more quotes (""""" is '""').
      for (int k = 0; k < 2 && quotes == 3 && i + 1 < text.size() && text[i + 1] == c; ++k) ++i;
    } else if (c == '[' || c == '{') {
      if (++brackets > kMaxTomlBrackets)
        fail("arrays and tables nested deeper than " + std::to_string(kMaxTomlBrackets));
      dots = 0;
    } else if (c == ']' || c == '}') {
      brackets = std::max(0, brackets - 1);
      dots = 0;
    } else if (c == '=' || c == ',') {
      dots = 0;
    } else if (c == '.' && ++dots >= kMaxTomlKeyParts) {
      fail("a key of more than " + std::to_string(kMaxTomlKeyParts) + " dotted parts");
    }
  }
}

}  // namespace

toml::table ParseTomlText(std::string_view text, const std::string& source) {
  CheckTomlNesting(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError({source, static_cast<int>(e.source().begin.line), ""},
                     "column " + std::to_string(e.source().begin.column) +
                         ": invalid TOML: " + std::string(e.description()));
  }
}

toml::table ParseTomlFile(const std::string& path) {
  return ParseTomlText(ReadTextFile(path), path);
}

TomlSection::TomlSection(const toml::table& table, std::string source, std::string prefix)
    : table_(&table), source_(std::move(source)), prefix_(std::move(prefix)) {}

std::string TomlSection::FieldName(std::string_view key) const {
  if (prefix_.empty()) return std::string(key);
  if (key.empty()) return prefix_;
  return prefix_ + "." + std::string(key);
}

InputLocation TomlSection::Where(std::string_view key) const {
  const toml::node* n = key.empty() ? table_ : table_->get(key);
  if (n == nullptr) n = table_;
  return {source_, static_cast<int>(n->source().begin.line), FieldName(key)};
}

void TomlSection::Fail(std::string_view key, std::string_view message) const {
  throw InputError(Where(key), message);
}

bool TomlSection::Has(std::string_view key) const { return table_->contains(key); }

const toml::node* TomlSection::Get(std::string_view key) {
  used_.emplace_back(key);
  return table_->get(key);
}

double TomlSection::Number(std::string_view key, double fallback) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
    // TOML has inf and nan literals; no roadprof value may be either.
    if (!std::isfinite(*v)) Fail(key, "not a finite number");
    return *v;
  }
  Fail(key, "expected a number");
}

double TomlSection::Number(std::string_view key) {
  if (!Has(key)) Fail("", "missing required key '" + std::string(key) + "'");
  return Number(key, 0.0);
}

long long TomlSection::Integer(std::string_view key, long long fallback, long long min,
                               long long max) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  if (!n->is_integer()) Fail(key, "expected an integer");
  const long long v = *n->value<long long>();
  if (v < min || v > max)
    Fail(key, "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                  "], got " + std::to_string(v));
  return v;
}

int TomlSection::Int(std::string_view key, int fallback, int min, int max) {
  return static_cast<int>(Integer(key, fallback, min, max));
}

std::uint64_t TomlSection::Seed(std::string_view key, std::uint64_t fallback) {
  // TOML integers are signed 64-bit: a seed from a file is in [0, 2^63 - 1].
  const long long v = Integer(key, -1, 0, std::numeric_limits<long long>::max());
  return Has(key) ? static_cast<std::uint64_t>(v) : fallback;
}

std::string TomlSection::String(std::string_view key, std::string fallback) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  if (!n->is_string()) Fail(key, "expected a string");
  return *n->value<std::string>();
}

std::string TomlSection::String(std::string_view key) {
  if (!Has(key)) Fail("", "missing required key '" + std::string(key) + "'");
  return String(key, "");
}

bool TomlSection::Bool(std::string_view key, bool fallback) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  if (!n->is_boolean()) Fail(key, "expected true or false");
  return *n->value<bool>();
}

std::vector<double> TomlSection::NumberArray(std::string_view key, std::vector<double> fallback) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  const toml::array* a = n->as_array();
  if (a == nullptr) Fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const auto& e : *a) {
    if (!(e.is_floating_point() || e.is_integer())) Fail(key, "expected an array of numbers");
    if (!std::isfinite(*e.value<double>())) Fail(key, "not a finite number in the array");
    out.push_back(*e.value<double>());
  }
  return out;
}

std::vector<std::string> TomlSection::StringArray(std::string_view key,
                                                  std::vector<std::string> fallback) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  const toml::array* a = n->as_array();
  if (a == nullptr) Fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& e : *a) {
    if (!e.is_string()) Fail(key, "expected an array of strings");
    out.push_back(*e.value<std::string>());
  }
  return out;
}

std::optional<TomlSection> TomlSection::Table(std::string_view key) {
  const toml::node* n = Get(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_table()) Fail(key, "expected a table");
  return TomlSection(*n->as_table(), source_, FieldName(key));
}

std::vector<TomlSection> TomlSection::TableArray(std::string_view key) {
  const toml::node* n = Get(key);
  std::vector<TomlSection> out;
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr) Fail(key, "expected an array of tables ([[" + FieldName(key) + "]])");
  int i = 0;
  for (const auto& e : *a) {
    if (!e.is_table()) Fail(key, "expected an array of tables");
    out.emplace_back(*e.as_table(), source_, FieldName(key) + "[" + std::to_string(i++) + "]");
  }
  return out;
}

void TomlSection::RejectUnknown() const {
  for (const auto& [k, v] : *table_) {
    const std::string_view key = k.str();
    if (std::find(used_.begin(), used_.end(), key) == used_.end())
      throw InputError({source_, static_cast<int>(k.source().begin.line), FieldName(key)},
                       "unknown key");
  }
}

}  // namespace roadprof::io
