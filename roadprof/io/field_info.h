#pragma once
// What a field list (roadprof/io/fields.h) says about one field: its key,
// help, scope and limits. Light on purpose: a settings struct includes this
// header for its VisitFields, and only the code that reads or writes (the
// CLI, the file readers) includes fields.h with its TOML and JSON visitors.
#include <limits>
#include <optional>
#include <string_view>

#include "roadprof/common/quantities.h"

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
  // Doubles (and the entries of a list of doubles) are refused outside it.
  Range range = kFinite;
  // The JSON key when it differs from the TOML key ("" = inline).
  std::optional<std::string_view> json_key = std::nullopt;
  bool omit_negative = false;  // writing: left out when < 0 (-1 means "none")
  // The flag's name (without "--", '_' read as '-') when it differs from the
  // key: a file's "length_m" is `roadprof road --length`.
  std::optional<std::string_view> flag = std::nullopt;
  // Writing TOML: this many significant digits (%.17g) instead of the
  // shortest form that reads back (0: shortest); for files that have always
  // been written so.
  int digits = 0;

  std::string_view JsonKey() const { return json_key ? *json_key : key; }
  std::string_view FlagKey() const { return flag ? *flag : key; }
};

// A group of fields visited by a callable (a generic lambda over the
// visitor): a table whose fields live in the enclosing struct, or a view
// that gives another struct's fields keys of its own.
//
//   v.Table(FieldInfo{.key = "body"}, io::FieldGroup{[this](auto& w) { w(..., wheelbase_m); }});
template <class F>
struct FieldGroup {
  F visit;
  template <class V>
  void VisitFields(V& v) {
    visit(v);
  }
};
template <class F>
FieldGroup(F) -> FieldGroup<F>;

}  // namespace roadprof::io
