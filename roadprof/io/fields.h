#pragma once
// One field list per options struct (Drake's Serialize(Archive*) pattern).
// An options struct names each of its fields once, with its key and help
// text, in a member template
//
//   template <class V> void VisitFields(V& v) {
//     v(io::FieldInfo{"epochs", "Maximum epochs per restart"}, epochs);
//     v.Text(io::FieldInfo{"input_delays", "..."}, input_delays, ParseDelays, DelaysText);
//   }
//
// and that one list drives reading a TOML table (ReadTomlFields), writing
// one (WriteTomlFields) and the command-line flags (apps/roadprof/flags.h).
// The key is the TOML key and, with '_' read as '-', the flag ("--" + key);
// Validate() names a field by the same key, so a bad value names the key of
// whichever form it came from.
//
// Field types: int, double, std::uint64_t (seeds), bool, std::string,
// std::vector<int> (a TOML array of integers; "6,6" on the command line),
// and any type with a text form (enums, delay lists) through Text(): a
// parse(text, field) that throws InputError naming `field`, and a
// format(value) that parse reads back.
#include <charconv>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "roadprof/io/toml_file.h"

namespace roadprof::io {

// Where a field is read and written: in definition files, on the command
// line, or both.
enum FieldScope : unsigned { kInFile = 1u, kOnCommandLine = 2u, kEverywhere = 3u };

struct FieldInfo {
  std::string_view key;   // TOML key; the flag is "--" + key with '_' -> '-'
  std::string_view help;  // one line, with the unit
  unsigned scope = kEverywhere;
  // Integers (and the entries of an integer list) are refused outside
  // [min, max] when read, so that a value is never narrowed silently.
  long long min = std::numeric_limits<int>::min();
  long long max = std::numeric_limits<int>::max();
  bool required = false;    // reading: a table without the key is refused
  bool omit_empty = false;  // writing: left out when "" or 0 (a value that means "not given")
};

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string TomlQuote(std::string_view text);
// The shortest text that reads back to the same double (0.05, not 0.05000000000000000277).
std::string ShortestNumber(double v);

// Reads the fields in `scope` that a TOML table gives; fields left out keep
// their values. Bad values throw InputError naming file:line:key (a text
// field's parse error is re-raised at its key's line).
class TomlFieldReader {
 public:
  TomlFieldReader(TomlSection& section, unsigned scope) : section_(section), scope_(scope) {}

  template <class T>
  void operator()(const FieldInfo& f, T& value) {
    if ((f.scope & scope_) == 0) return;
    const std::string_view k = f.key;
    if (f.required && !section_.Has(k))
      section_.Fail("", "missing required key '" + std::string(k) + "'");
    if constexpr (std::is_same_v<T, bool>) {
      value = section_.Bool(k, value);
    } else if constexpr (std::is_same_v<T, int>) {
      value = section_.Int(k, value, static_cast<int>(f.min), static_cast<int>(f.max));
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      value = section_.Seed(k, value);
    } else if constexpr (std::is_same_v<T, double>) {
      value = section_.Number(k, value);
    } else if constexpr (std::is_same_v<T, std::string>) {
      value = section_.String(k, value);
    } else {
      static_assert(std::is_same_v<T, std::vector<int>>, "unsupported field type");
      value = IntList(f, value);
    }
  }

  template <class T, class Parse, class Format>
  void Text(const FieldInfo& f, T& value, Parse parse, Format format) {
    if ((f.scope & scope_) == 0) return;
    const std::string text = section_.String(f.key, format(value));
    if (!section_.Has(f.key)) return;
    try {
      value = parse(text, f.key);
    } catch (const InputError& e) {
      section_.Fail(f.key, e.bare_message());
    }
  }

 private:
  std::vector<int> IntList(const FieldInfo& f, const std::vector<int>& fallback);

  TomlSection& section_;
  unsigned scope_;
};

// Writes "key = value" lines for the fields in `scope`, in the list's
// order; keys in `skip` are left out.
class TomlFieldWriter {
 public:
  TomlFieldWriter(unsigned scope, std::vector<std::string_view> skip = {})
      : scope_(scope), skip_(std::move(skip)) {}

  template <class T>
  void operator()(const FieldInfo& f, const T& value) {
    if (f.omit_empty && value == T{}) return;
    if constexpr (std::is_same_v<T, bool>) {
      Line(f, value ? "true" : "false");
    } else if constexpr (std::is_same_v<T, double>) {
      Line(f, ShortestNumber(value));
    } else if constexpr (std::is_same_v<T, std::string>) {
      Line(f, TomlQuote(value));
    } else if constexpr (std::is_same_v<T, std::vector<int>>) {
      std::string list = "[";
      for (size_t i = 0; i < value.size(); ++i) list += (i ? ", " : "") + std::to_string(value[i]);
      Line(f, list + "]");
    } else {
      static_assert(std::is_integral_v<T>, "unsupported field type");
      Line(f, std::to_string(value));
    }
  }

  template <class T, class Parse, class Format>
  void Text(const FieldInfo& f, const T& value, Parse, Format format) {
    if (f.omit_empty && value == T{}) return;
    Line(f, TomlQuote(format(value)));
  }

  const std::string& text() const { return text_; }

 private:
  void Line(const FieldInfo& f, const std::string& value);

  unsigned scope_;
  std::vector<std::string_view> skip_;
  std::string text_;
};

// Reads the fields of `options` (a struct with VisitFields) in `scope` from
// a TOML table; does not call RejectUnknown (the caller may read more keys).
template <class Options>
void ReadTomlFields(TomlSection& section, Options* options, unsigned scope = kInFile) {
  TomlFieldReader reader(section, scope);
  options->VisitFields(reader);
}

// The "key = value\n" lines of the fields of `options` in `scope`.
template <class Options>
std::string WriteTomlFields(const Options& options, unsigned scope = kInFile,
                            std::vector<std::string_view> skip = {}) {
  TomlFieldWriter writer(scope, std::move(skip));
  // The visit only reads: the field list is written once for both directions.
  const_cast<Options&>(options).VisitFields(writer);
  return writer.text();
}

}  // namespace roadprof::io
