#pragma once
// One field list per options struct (Drake's Serialize(Archive*) pattern).
// An options struct names each of its fields once, with its key and help
// text, in a member template
//
//   template <class V> void VisitFields(V& v) {
//     v(io::FieldInfo{"epochs", "Maximum epochs per restart"}, epochs);
//     v.Text(io::FieldInfo{"input_delays", "..."}, input_delays, ParseDelays, DelaysText);
//     v.Table(io::FieldInfo{"tyre", "..."}, tyre);  // a nested table, its own VisitFields
//   }
//
// and that one list drives reading and writing a TOML table
// (ReadTomlFields, WriteTomlFields), a JSON object (ReadJsonFields,
// WriteJsonFields) and the command-line flags (apps/roadprof/flags.h).
// The key is the TOML and JSON key and, with '_' read as '-', the flag
// ("--" + key); Validate() names a field by the same key (dotted below a
// table: "front.track_m"), so a bad value names the key of whichever form
// it came from.
//
// Field types: int, double, std::uint64_t (seeds), bool, std::string,
// std::vector<int> (a TOML array of integers; "6,6" on the command line),
// std::vector<double> (files only), and any type with a text form (enums,
// delay lists) through Text(): a parse(text, field) that throws InputError
// naming `field`, and a format(value) that parse reads back. A double is
// refused outside its quantity's range (FieldInfo::range, from
// roadprof/common/quantities.h) by every reader and flag.
//
// Nested tables: Table(info, sub) visits sub's own VisitFields under the
// table `info.key` ("[tyre]" in TOML, "tyre": {...} in JSON). A form may lay
// the same fields out differently: json_key, when given, is the JSON key
// instead, and an empty key (TOML) or json_key (JSON) puts the table's
// fields inline into the enclosing one. A sub may be a view: a small struct
// of references with a VisitFields (vehicle/params.h's curves).
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/quantities.h"
#include "roadprof/io/field_info.h"
#include "roadprof/io/toml_file.h"

namespace roadprof::io {

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string TomlQuote(std::string_view text);
// The shortest text that reads back to the same double (0.05, not 0.05000000000000000277).
std::string ShortestNumber(double v);

// The one reader of numbers given as text (flags): ASCII spaces around the
// number are ignored (" 5" and "5 " read as 5), a leading '+' is allowed,
// and nothing else: no hexadecimal ("0x10"), no trailing text, no inf or
// nan. Throws InputError naming `field`.
double ParseNumberText(std::string_view text, std::string_view field);
// An integer in [min, max] written in decimal digits (optional sign), with
// the same spacing rule.
long long ParseIntegerText(std::string_view text, long long min, long long max,
                           std::string_view field);
// A seed: decimal digits in [0, 2^64 - 1], with the same spacing rule.
std::uint64_t ParseSeedText(std::string_view text, std::string_view field);
// `text` without the ASCII spaces and tabs around it.
std::string_view TrimSpaces(std::string_view text);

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
      if (section_.Has(k)) CheckRange(f, value);
    } else if constexpr (std::is_same_v<T, std::string>) {
      value = section_.String(k, value);
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      value = section_.StringArray(k, value);
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      value = section_.NumberArray(k, value);
      for (const double x : value) CheckRange(f, x);
    } else {
      static_assert(std::is_same_v<T, std::vector<int>>, "unsupported field type");
      value = IntList(f, value);
    }
  }

  template <class T, class Parse, class Format>
  void Text(const FieldInfo& f, T& value, Parse parse, Format format) {
    if ((f.scope & scope_) == 0) return;
    if (f.required && !section_.Has(f.key))
      section_.Fail("", "missing required key '" + std::string(f.key) + "'");
    const std::string text = section_.String(f.key, format(value));
    if (!section_.Has(f.key)) return;
    try {
      value = parse(text, f.key);
    } catch (const InputError& e) {
      section_.Fail(f.key, e.bare_message());
    }
  }

  // A list of values with a text form (an array of strings).
  template <class T, class Parse, class Format>
  void TextList(const FieldInfo& f, std::vector<T>& values, Parse parse, Format format) {
    if ((f.scope & scope_) == 0) return;
    std::vector<std::string> names;
    for (const T& x : values) names.push_back(format(x));
    names = section_.StringArray(f.key, names);
    if (!section_.Has(f.key)) return;
    values.clear();
    for (const std::string& n : names) {
      try {
        values.push_back(parse(n, f.key));
      } catch (const InputError& e) {
        section_.Fail(f.key, e.bare_message());
      }
    }
  }

  // An array of tables ([[key]]), each element read from a default
  // element; when the key is given, it replaces the list.
  template <class E>
  void TableArray(const FieldInfo& f, std::vector<E>& elements) {
    if ((f.scope & scope_) == 0) return;
    if (!section_.Has(f.key)) {
      section_.TableArray(f.key);  // marks the key as known
      return;
    }
    elements.clear();
    for (TomlSection& t : section_.TableArray(f.key)) {
      E e;
      TomlFieldReader reader(t, scope_);
      e.VisitFields(reader);
      t.RejectUnknown();
      elements.push_back(std::move(e));
    }
  }

  // A nested table: [key] (required: refused when missing), or inline when
  // the key is empty; its unknown keys are refused.
  template <class Sub>
  void Table(const FieldInfo& f, Sub&& sub) {
    if ((f.scope & scope_) == 0) return;
    if (f.key.empty()) {
      sub.VisitFields(*this);
      return;
    }
    std::optional<TomlSection> t = section_.Table(f.key);
    if (!t) {
      if (f.required) section_.Fail("", "missing required table [" + std::string(f.key) + "]");
      return;
    }
    TomlFieldReader reader(*t, scope_);
    sub.VisitFields(reader);
    t->RejectUnknown();
  }

 private:
  std::vector<int> IntList(const FieldInfo& f, const std::vector<int>& fallback);
  void CheckRange(const FieldInfo& f, double v);

  TomlSection& section_;
  unsigned scope_;
};

// Writes "key = value" lines for the fields in `scope`, in the list's
// order, then each nested table ("[path]" and its lines); keys in `skip`
// are left out (in nested tables too).
class TomlFieldWriter {
 public:
  TomlFieldWriter(unsigned scope, std::vector<std::string_view> skip = {}, std::string path = "")
      : scope_(scope), skip_(std::move(skip)), path_(std::move(path)) {}

  template <class T>
  void operator()(const FieldInfo& f, const T& value) {
    if (f.omit_empty && value == T{}) return Omitted();
    if constexpr (std::is_same_v<T, bool>) {
      Line(f, value ? "true" : "false");
    } else if constexpr (std::is_same_v<T, double>) {
      if (f.omit_negative && value < 0) return Omitted();
      Line(f, Number(f, value));
    } else if constexpr (std::is_same_v<T, std::string>) {
      Line(f, TomlQuote(value));
    } else if constexpr (std::is_same_v<T, std::vector<int>>) {
      std::string list = "[";
      for (size_t i = 0; i < value.size(); ++i) list += (i ? ", " : "") + std::to_string(value[i]);
      Line(f, list + "]");
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      std::string list = "[";
      for (size_t i = 0; i < value.size(); ++i) list += (i ? ", " : "") + Number(f, value[i]);
      Line(f, list + "]");
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      std::string list = "[";
      for (size_t i = 0; i < value.size(); ++i) list += (i ? ", " : "") + TomlQuote(value[i]);
      Line(f, list + "]");
    } else {
      static_assert(std::is_integral_v<T>, "unsupported field type");
      Line(f, std::to_string(value));
    }
  }

  template <class T, class Parse, class Format>
  void Text(const FieldInfo& f, const T& value, Parse, Format format) {
    if (f.omit_empty && value == T{}) return Omitted();
    Line(f, TomlQuote(format(value)));
  }

  template <class T, class Parse, class Format>
  void TextList(const FieldInfo& f, const std::vector<T>& values, Parse, Format format) {
    std::string list = "[";
    for (size_t i = 0; i < values.size(); ++i)
      list += (i ? ", " : "") + TomlQuote(format(values[i]));
    Line(f, list + "]");
  }

  template <class E>
  void TableArray(const FieldInfo& f, const std::vector<E>& elements) {
    if ((f.scope & scope_) == 0) return;
    for (const E& e : elements) {
      TomlFieldWriter writer(scope_, skip_, Path(f));
      const_cast<E&>(e).VisitFields(writer);
      tables_ += "\n[[" + Path(f) + "]]\n" + writer.text();
    }
  }

  // A table with omit_empty is left out when its first field is (a table
  // that only means something when, say, its file is given).
  template <class Sub>
  void Table(const FieldInfo& f, Sub&& sub) {
    if ((f.scope & scope_) == 0) return;
    if (f.key.empty()) {
      const_cast<std::remove_cvref_t<Sub>&>(sub).VisitFields(*this);
      return;
    }
    if (std::find(skip_.begin(), skip_.end(), f.key) != skip_.end()) return;  // as Line()
    TomlFieldWriter writer(scope_, skip_, Path(f));
    const_cast<std::remove_cvref_t<Sub>&>(sub).VisitFields(writer);
    if (f.omit_empty && writer.first_omitted_) return;
    tables_ += "\n[" + Path(f) + "]\n" + writer.text();
  }

  // The lines, then the nested tables.
  std::string text() const { return text_ + tables_; }

 private:
  void Line(const FieldInfo& f, const std::string& value);
  static std::string Number(const FieldInfo& f, double v) {
    return f.digits > 0 ? FormatNumber(v, f.digits) : ShortestNumber(v);
  }
  std::string Path(const FieldInfo& f) const {
    return path_.empty() ? std::string(f.key) : path_ + "." + std::string(f.key);
  }
  // Omitted(): the field was left out (omit_empty); first_omitted_ records
  // it for the first field of the table.
  void Omitted() {
    if (fields_ == 0) first_omitted_ = true;
    ++fields_;
  }

  unsigned scope_;
  std::vector<std::string_view> skip_;
  std::string path_;
  int fields_ = 0;
  bool first_omitted_ = false;
  std::string text_;
  std::string tables_;
};

// Reads the fields in `scope` from a JSON object; fields left out keep their
// values; RejectUnknown() refuses keys no field asked for. Errors name the
// source and the dotted key.
class JsonFieldReader {
 public:
  JsonFieldReader(const nlohmann::json& object, std::string source, unsigned scope,
                  std::string prefix = "");

  template <class T>
  void operator()(const FieldInfo& f, T& value) {
    if ((f.scope & scope_) == 0) return;
    const nlohmann::json* j = Get(f);
    if (j == nullptr) return;
    if constexpr (std::is_same_v<T, bool>) {
      if (!j->is_boolean()) Fail(f, "expected true or false");
      value = j->get<bool>();
    } else if constexpr (std::is_same_v<T, int>) {
      value = static_cast<int>(Integer(f, *j, f.min, f.max));
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      if (!j->is_number_unsigned()) Fail(f, "expected a whole number >= 0 (a seed)");
      value = j->get<std::uint64_t>();
    } else if constexpr (std::is_same_v<T, double>) {
      value = Number(f, *j);
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!j->is_string()) Fail(f, "expected a string");
      value = j->get<std::string>();
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      value.clear();
      for (const nlohmann::json& x : Array(f, *j)) {
        if (!x.is_string()) Fail(f, "expected an array of strings");
        value.push_back(x.get<std::string>());
      }
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      value.clear();
      for (const nlohmann::json& x : Array(f, *j)) value.push_back(Number(f, x));
    } else {
      static_assert(std::is_same_v<T, std::vector<int>>, "unsupported field type");
      value.clear();
      for (const nlohmann::json& x : Array(f, *j))
        value.push_back(static_cast<int>(Integer(f, x, f.min, f.max)));
    }
  }

  template <class T, class Parse, class Format>
  void Text(const FieldInfo& f, T& value, Parse parse, Format) {
    if ((f.scope & scope_) == 0) return;
    const nlohmann::json* j = Get(f);
    if (j == nullptr) return;
    if (!j->is_string()) Fail(f, "expected a string");
    try {
      value = parse(j->get<std::string>(), f.JsonKey());
    } catch (const InputError& e) {
      Fail(f, e.bare_message());
    }
  }

  template <class T, class Parse, class Format>
  void TextList(const FieldInfo& f, std::vector<T>& values, Parse parse, Format) {
    if ((f.scope & scope_) == 0) return;
    const nlohmann::json* j = Get(f);
    if (j == nullptr) return;
    values.clear();
    for (const nlohmann::json& x : Array(f, *j)) {
      if (!x.is_string()) Fail(f, "expected an array of strings");
      try {
        values.push_back(parse(x.get<std::string>(), f.JsonKey()));
      } catch (const InputError& e) {
        Fail(f, e.bare_message());
      }
    }
  }

  template <class E>
  void TableArray(const FieldInfo& f, std::vector<E>& elements) {
    if ((f.scope & scope_) == 0) return;
    const nlohmann::json* j = Get(f);
    if (j == nullptr) return;
    elements.clear();
    for (const nlohmann::json& x : Array(f, *j)) {
      E e;
      JsonFieldReader reader(x, source_, scope_,
                             Name(f.JsonKey()) + "[" + std::to_string(elements.size()) + "]");
      e.VisitFields(reader);
      reader.RejectUnknown();
      elements.push_back(std::move(e));
    }
  }

  template <class Sub>
  void Table(const FieldInfo& f, Sub&& sub) {
    if ((f.scope & scope_) == 0) return;
    if (f.JsonKey().empty()) {
      sub.VisitFields(*this);
      return;
    }
    const nlohmann::json* j = Get(f);
    if (j == nullptr) return;
    if (!j->is_object()) Fail(f, "expected an object");
    JsonFieldReader reader(*j, source_, scope_, Name(f.JsonKey()));
    sub.VisitFields(reader);
    reader.RejectUnknown();
  }

  void RejectUnknown() const;

 private:
  const nlohmann::json* Get(const FieldInfo& f);
  double Number(const FieldInfo& f, const nlohmann::json& j) const;
  long long Integer(const FieldInfo& f, const nlohmann::json& j, long long min,
                    long long max) const;
  const nlohmann::json& Array(const FieldInfo& f, const nlohmann::json& j) const;
  std::string Name(std::string_view key) const;
  [[noreturn]] void Fail(const FieldInfo& f, std::string_view message) const;

  const nlohmann::json& object_;
  std::string source_;
  unsigned scope_;
  std::string prefix_;
  std::vector<std::string> used_;
};

// Writes the fields in `scope` into a JSON object.
class JsonFieldWriter {
 public:
  JsonFieldWriter(nlohmann::json* object, unsigned scope) : object_(*object), scope_(scope) {}

  template <class T>
  void operator()(const FieldInfo& f, const T& value) {
    if ((f.scope & scope_) == 0) return;
    if (f.omit_empty && value == T{}) return;
    if constexpr (std::is_same_v<T, double>)
      if (f.omit_negative && value < 0) return;
    object_[std::string(f.JsonKey())] = value;
  }

  template <class T, class Parse, class Format>
  void Text(const FieldInfo& f, const T& value, Parse, Format format) {
    if ((f.scope & scope_) == 0) return;
    if (f.omit_empty && value == T{}) return;
    object_[std::string(f.JsonKey())] = format(value);
  }

  template <class T, class Parse, class Format>
  void TextList(const FieldInfo& f, const std::vector<T>& values, Parse, Format format) {
    if ((f.scope & scope_) == 0) return;
    nlohmann::json a = nlohmann::json::array();
    for (const T& x : values) a.push_back(format(x));
    object_[std::string(f.JsonKey())] = a;
  }

  template <class E>
  void TableArray(const FieldInfo& f, const std::vector<E>& elements) {
    if ((f.scope & scope_) == 0) return;
    nlohmann::json a = nlohmann::json::array();
    for (const E& e : elements) {
      nlohmann::json child = nlohmann::json::object();
      JsonFieldWriter writer(&child, scope_);
      const_cast<E&>(e).VisitFields(writer);
      a.push_back(child);
    }
    object_[std::string(f.JsonKey())] = a;
  }

  template <class Sub>
  void Table(const FieldInfo& f, Sub&& sub) {
    if ((f.scope & scope_) == 0) return;
    auto& s = const_cast<std::remove_cvref_t<Sub>&>(sub);
    if (f.JsonKey().empty()) {
      s.VisitFields(*this);
      return;
    }
    nlohmann::json& child = object_[std::string(f.JsonKey())];
    child = nlohmann::json::object();
    JsonFieldWriter writer(&child, scope_);
    s.VisitFields(writer);
  }

 private:
  nlohmann::json& object_;
  unsigned scope_;
};

// Reads the fields of `options` (a struct with VisitFields) in `scope` from
// a TOML table; does not call RejectUnknown (the caller may read more keys).
template <class Options>
void ReadTomlFields(TomlSection& section, Options* options, unsigned scope = kInFile) {
  TomlFieldReader reader(section, scope);
  options->VisitFields(reader);
}

// The "key = value\n" lines of the fields of `options` in `scope` (then
// its nested tables).
template <class Options>
std::string WriteTomlFields(const Options& options, unsigned scope = kInFile,
                            std::vector<std::string_view> skip = {}) {
  TomlFieldWriter writer(scope, std::move(skip));
  // The visit only reads: the field list is written once for both directions.
  const_cast<Options&>(options).VisitFields(writer);
  return writer.text();
}

// Reads the fields of `options` in `scope` from a JSON object, refusing
// keys that are no field's.
template <class Options>
void ReadJsonFields(const nlohmann::json& object, const std::string& source, Options* options,
                    unsigned scope = kInFile) {
  JsonFieldReader reader(object, source, scope);
  options->VisitFields(reader);
  reader.RejectUnknown();
}

// The JSON object of the fields of `options` in `scope`.
template <class Options>
nlohmann::json WriteJsonFields(const Options& options, unsigned scope = kInFile) {
  nlohmann::json j = nlohmann::json::object();
  JsonFieldWriter writer(&j, scope);
  const_cast<Options&>(options).VisitFields(writer);
  return j;
}

}  // namespace roadprof::io
