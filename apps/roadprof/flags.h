#pragma once
// Command-line flags from an options struct's field list (roadprof/io/fields.h):
// one flag per field in the io::kOnCommandLine scope, named "--" + key with
// '_' read as '-', its help the field's, its default the struct's own value
// (shown in --help). Every flag but a switch (bool) is bound as text and
// converted by the function AddFlags returns, which the command calls first
// in its callback: numbers by io::ParseNumberText and its kin (" 5" and
// "5 " alike, no hexadecimal), checked against the field's range or
// integer bounds; integer lists ("6,6") and text forms (enums, delay lists)
// by their parsers. A bad value names the flag. A nested table's fields
// become flags of their own keys.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/io/fields.h"

namespace roadprof::cli {

// "6,6" -> {6, 6}: integers in [f.min, f.max] separated by commas; throws
// InputError naming `flag` otherwise.
inline std::vector<int> ParseIntList(const std::string& text, const io::FieldInfo& f,
                                     const std::string& flag) {
  std::vector<int> v;
  for (size_t start = 0; start <= text.size();) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    std::string part = text.substr(start, comma - start);
    part.erase(0, part.find_first_not_of(' '));
    part.erase(part.find_last_not_of(' ') + 1);
    if (part.size() > 1 && part[0] == '+') part.erase(0, 1);
    long long n = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), n);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size() || n < f.min ||
        n > f.max)
      throw InputError({"", 0, flag}, "expected integers in [" + std::to_string(f.min) + ", " +
                                          std::to_string(f.max) +
                                          "] separated by commas, like 6,6: \"" + text + "\"");
    v.push_back(static_cast<int>(n));
    start = comma + 1;
  }
  return v;
}
inline std::string FormatIntList(const std::vector<int>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

class FlagAdder {
 public:
  // Flags for the fields whose keys are not in `keys` (only: those in it).
  explicit FlagAdder(CLI::App& app, std::vector<std::string_view> keys = {}, bool only = false)
      : app_(app), keys_(std::move(keys)), only_(only) {}

  template <class T>
  void operator()(const io::FieldInfo& f, T& value) {
    if (!Wanted(f)) return;
    const std::string flag = OptionName(std::string(f.FlagKey()));
    if constexpr (std::is_same_v<T, bool>) {
      app_.add_flag(flag, value, std::string(f.help));
    } else if constexpr (std::is_same_v<T, std::vector<int>>) {
      Bind(f, flag, FormatIntList(value), "TEXT",
           [&value, f, flag](const std::string& t) { value = ParseIntList(t, f, flag); });
    } else if constexpr (std::is_same_v<T, double>) {
      // A value that means "not given" (omit_empty) is no default to show.
      Bind(f, flag, f.omit_empty && value == 0 ? "" : io::ShortestNumber(value), "FLOAT",
           [&value, f, flag](const std::string& t) {
             const double v = io::ParseNumberText(t, flag);
             RequireIn(v, f.range, flag);
             value = v;
           });
    } else if constexpr (std::is_same_v<T, int>) {
      Bind(f, flag, std::to_string(value), "INT", [&value, f, flag](const std::string& t) {
        value = static_cast<int>(io::ParseIntegerText(t, f.min, f.max, flag));
      });
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      Bind(f, flag, std::to_string(value), "UINT",
           [&value, flag](const std::string& t) { value = io::ParseSeedText(t, flag); });
    } else {
      static_assert(std::is_same_v<T, std::string>, "no flag for this field type");
      app_.add_option(flag, value, std::string(f.help))->capture_default_str();
    }
  }

  template <class T, class Parse, class Format>
  void Text(const io::FieldInfo& f, T& value, Parse parse, Format format) {
    if (!Wanted(f)) return;
    const std::string flag = OptionName(std::string(f.FlagKey()));
    Bind(f, flag, format(value), "TEXT",
         [&value, parse, flag](const std::string& t) { value = parse(t, flag); });
  }

  template <class Sub>
  void Table(const io::FieldInfo& f, Sub&& sub) {
    if ((f.scope & io::kOnCommandLine) == 0) return;
    sub.VisitFields(*this);
  }

  // Lists of tables and of text values live in files only.
  template <class T, class Parse, class Format>
  void TextList(const io::FieldInfo& f, std::vector<T>&, Parse, Format) {
    ROADPROF_CHECK((f.scope & io::kOnCommandLine) == 0, "a list field has no flag");
  }
  template <class E>
  void TableArray(const io::FieldInfo& f, std::vector<E>&) {
    ROADPROF_CHECK((f.scope & io::kOnCommandLine) == 0, "a list field has no flag");
  }

  // Converts the text flags into their fields (the texts stay alive with it).
  std::function<void()> Converter() {
    return [texts = texts_, conversions = conversions_] {
      for (const auto& convert : conversions) convert();
    };
  }

 private:
  bool Wanted(const io::FieldInfo& f) const {
    const bool listed = std::find(keys_.begin(), keys_.end(), f.key) != keys_.end();
    return (f.scope & io::kOnCommandLine) != 0 && listed == only_;
  }

  // A flag read as text and converted only when given (a default stays the
  // struct's own value, bit for bit).
  void Bind(const io::FieldInfo& f, const std::string& flag, std::string shown, const char* type,
            std::function<void(const std::string&)> convert) {
    std::string& text = texts_->emplace_back();
    // A number's range is shown with its help (the limit every reader checks).
    const std::string help =
        std::string(f.help) +
        (std::string_view(type) == "FLOAT" && f.range.Bounded() ? ", in " + f.range.Text() : "");
    CLI::Option* opt = app_.add_option(flag, text, help);
    opt->type_name(type);
    if (!shown.empty()) opt->default_str(shown);
    conversions_.push_back([&text, opt, convert] {
      if (opt->count() > 0) convert(text);
    });
  }

  CLI::App& app_;
  std::vector<std::string_view> keys_;
  bool only_;
  std::shared_ptr<std::list<std::string>> texts_ = std::make_shared<std::list<std::string>>();
  std::vector<std::function<void()>> conversions_;
};

// Adds the flags of *options (which must outlive the app's callback), but
// those whose keys are in `skip` (a command that has no use for them);
// returns the converter to call at the start of the callback.
template <class Options>
std::function<void()> AddFlags(CLI::App& app, Options* options,
                               std::vector<std::string_view> skip = {}) {
  FlagAdder adder(app, std::move(skip));
  options->VisitFields(adder);
  return adder.Converter();
}

// The flags of the fields of *options whose keys are in `keys` only (a
// command that places its own flags between them in --help).
template <class Options>
std::function<void()> AddFlagsOnly(CLI::App& app, Options* options,
                                   std::vector<std::string_view> keys) {
  FlagAdder adder(app, std::move(keys), /*only=*/true);
  options->VisitFields(adder);
  return adder.Converter();
}

// Runs each converter in turn (flags added in several groups).
inline std::function<void()> Converters(std::vector<std::function<void()>> all) {
  return [all = std::move(all)] {
    for (const auto& convert : all) convert();
  };
}

// The flag of the field whose key is `key` in the list of Options ("" if
// none): a visit that only compares keys.
class FlagFinder {
 public:
  explicit FlagFinder(std::string_view key) : key_(key) {}
  template <class T>
  void operator()(const io::FieldInfo& f, T&) {
    Match(f);
  }
  template <class T, class Parse, class Format>
  void Text(const io::FieldInfo& f, T&, Parse, Format) {
    Match(f);
  }
  template <class Sub>
  void Table(const io::FieldInfo& f, Sub&& sub) {
    if ((f.scope & io::kOnCommandLine) != 0) sub.VisitFields(*this);
  }
  template <class T, class Parse, class Format>
  void TextList(const io::FieldInfo&, std::vector<T>&, Parse, Format) {}
  template <class E>
  void TableArray(const io::FieldInfo&, std::vector<E>&) {}
  const std::string& flag() const { return flag_; }

 private:
  void Match(const io::FieldInfo& f) {
    if ((f.scope & io::kOnCommandLine) != 0 && f.key == key_ && flag_.empty())
      flag_ = OptionName(std::string(f.FlagKey()));
  }
  std::string_view key_;
  std::string flag_;
};

template <class Options>
std::string FlagOf(const Options& options, const std::string& key) {
  FlagFinder finder(key);
  const_cast<Options&>(options).VisitFields(finder);
  return finder.flag().empty() ? OptionName(key) : finder.flag();
}

// Re-raises a Validate() error of an options struct under the flag of its
// field (the key's flag in the field list: "max_fail" -> "--max-fail",
// "length_m" -> "--length").
template <class Options>
void ValidateFlags(const Options& options) {
  try {
    options.Validate();
  } catch (const InputError& e) {
    if (!e.where().file.empty()) throw;
    throw InputError({"", 0, FlagOf(options, e.where().field)}, e.bare_message());
  }
}

}  // namespace roadprof::cli
