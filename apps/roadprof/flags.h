#pragma once
// Command-line flags from an options struct's field list (roadprof/io/fields.h):
// one flag per field in the io::kOnCommandLine scope, named "--" + key with
// '_' read as '-', its help the field's, its default the struct's own value
// (shown in --help). Fields with a text form (enums, delay lists) and integer
// lists ("6,6") are bound as text and converted by the function AddFlags
// returns, which the command calls first in its callback; a bad value names
// the flag.
#include <CLI/CLI.hpp>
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
      throw InputError({"", 0, flag}, "expected " +
                                          (f.min == 1 ? std::string("positive integers")
                                                      : "integers in [" + std::to_string(f.min) +
                                                            ", " + std::to_string(f.max) + "]") +
                                          " separated by commas, like 6,6: \"" + text + "\"");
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
  explicit FlagAdder(CLI::App& app) : app_(app) {}

  template <class T>
  void operator()(const io::FieldInfo& f, T& value) {
    if ((f.scope & io::kOnCommandLine) == 0) return;
    const std::string flag = OptionName(std::string(f.key));
    if constexpr (std::is_same_v<T, std::vector<int>>) {
      std::string& text = texts_->emplace_back(FormatIntList(value));
      app_.add_option(flag, text, std::string(f.help))->capture_default_str();
      conversions_.push_back([&text, &value, f, flag] { value = ParseIntList(text, f, flag); });
    } else {
      app_.add_option(flag, value, std::string(f.help))->capture_default_str();
    }
  }

  template <class T, class Parse, class Format>
  void Text(const io::FieldInfo& f, T& value, Parse parse, Format format) {
    if ((f.scope & io::kOnCommandLine) == 0) return;
    const std::string flag = OptionName(std::string(f.key));
    std::string& text = texts_->emplace_back(format(value));
    app_.add_option(flag, text, std::string(f.help))->capture_default_str();
    conversions_.push_back([&text, &value, parse, flag] { value = parse(text, flag); });
  }

  // Converts the text flags into their fields (the texts stay alive with it).
  std::function<void()> Converter() {
    return [texts = texts_, conversions = conversions_] {
      for (const auto& convert : conversions) convert();
    };
  }

 private:
  CLI::App& app_;
  std::shared_ptr<std::list<std::string>> texts_ = std::make_shared<std::list<std::string>>();
  std::vector<std::function<void()>> conversions_;
};

// Adds the flags of *options (which must outlive the app's callback);
// returns the converter to call at the start of the callback.
template <class Options>
std::function<void()> AddFlags(CLI::App& app, Options* options) {
  FlagAdder adder(app);
  options->VisitFields(adder);
  return adder.Converter();
}

// Re-raises a Validate() error of an options struct under the flag of its
// field ("max_fail" -> "--max-fail").
template <class Options>
void ValidateFlags(const Options& options) {
  try {
    options.Validate();
  } catch (const InputError& e) {
    throw InputError({"", 0, OptionName(e.where().field)}, e.bare_message());
  }
}

}  // namespace roadprof::cli
