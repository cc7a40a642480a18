#include "apps/roadprof/command.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"

namespace roadprof::cli {

std::vector<Command>& Commands() {
  static std::vector<Command> commands;
  return commands;
}

bool RegisterCommand(Command command) {
  Commands().push_back(std::move(command));
  return true;
}

std::FILE* SummaryStream(std::initializer_list<std::string> data_paths) {
  for (const std::string& p : data_paths)
    if (!p.empty() && io::ResolveOutput(p).to_stdout) return stderr;
  return stdout;
}

namespace {

bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// "" if `text` is a decimal integer in [0, 2^64 - 1], else the reason.
std::string CheckUnsigned(const std::string& text) {
  std::uint64_t v = 0;
  if (!AllDigits(text))
    return "must be a whole number >= 0 written in digits, got " + QuoteForMessage(text);
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size())
    return "must be at most 18446744073709551615 (2^64 - 1), got " + QuoteForMessage(text);
  return "";
}

std::string CheckSigned(const std::string& text) {
  std::string_view s = text;
  if (!s.empty() && s.front() == '-') s.remove_prefix(1);
  if (!AllDigits(s))
    return "must be a whole number written in digits, got " + QuoteForMessage(text);
  return "";
}

std::string CheckFinite(const std::string& text) {
  std::string_view s = text;
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && !std::isfinite(v)))
    return "not a finite number: " + QuoteForMessage(text);
  if (ec != std::errc() || p != s.data() + s.size())
    return "not a number: " + QuoteForMessage(text);
  return "";
}

int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// Lower case, leading dashes and any "=value" dropped, '_' read as '-'.
std::string Normalise(std::string s) {
  s.erase(0, s.find_first_not_of('-'));
  if (const size_t eq = s.find('='); eq != std::string::npos) s.erase(eq);
  for (char& c : s) {
    if (c == '_') c = '-';
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

}  // namespace

std::uint64_t ParseSeed(const std::string& text, const std::string& field) {
  const std::string why = CheckUnsigned(text);
  if (!why.empty()) throw InputError({"", 0, field}, why);
  std::uint64_t v = 0;
  std::from_chars(text.data(), text.data() + text.size(), v);
  return v;
}

void HardenNumberOptions(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({})) {
    for (CLI::Option* opt : sub->get_options()) {
      const std::string type = opt->get_type_name();
      std::function<std::string(const std::string&)> check;
      static const char* const kPathOptions[] = {"in",      "out",   "json",    "plot",
                                                 "road",    "data",  "model",   "study",
                                                 "vehicle", "truth", "estimate"};
      const bool is_path = std::any_of(std::begin(kPathOptions), std::end(kPathOptions),
                                       [&](const char* n) { return opt->check_lname(n); });
      if (is_path)
        check = [](const std::string& v) {
          return v.empty() ? std::string("an empty path names no file") : std::string();
        };
      else if (type.rfind("UINT", 0) == 0)
        check = CheckUnsigned;
      else if (type.rfind("INT", 0) == 0)
        check = CheckSigned;
      else if (type.rfind("FLOAT", 0) == 0)
        check = CheckFinite;
      else
        continue;
      opt->check(CLI::Validator([check](std::string& v) { return check(v); }, ""));
    }
    HardenNumberOptions(*sub);
  }
}

void RefuseEmptyAndControlValues(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({})) {
    for (CLI::Option* opt : sub->get_options()) {
      if (opt->get_expected_min() == 0) continue;  // a flag: no value
      opt->check(CLI::Validator(
          [](std::string& v) -> std::string {
            if (v.empty())
              return "an empty value names nothing (leave the option out for its default)";
            for (const char c : v) {
              const auto u = static_cast<unsigned char>(c);
              if (u < 0x20 || u == 0x7F)
                return "has a control character (a line break, tab or escape): values are "
                       "written into files and messages";
            }
            return "";
          },
          ""));
    }
    RefuseEmptyAndControlValues(*sub);
  }
}

std::string NearestCommand(const CLI::App& app, const std::string& arg) {
  std::string best;
  int best_d = 1 << 30;
  for (const CLI::App* sub : app.get_subcommands({})) {
    const int d = EditDistance(Normalise(arg), sub->get_name());
    if (d < best_d) {
      best_d = d;
      best = sub->get_name();
    }
  }
  return best;
}

std::string SuggestOption(const CLI::App& command, const std::string& arg) {
  const std::string want = Normalise(arg);
  if (want.empty()) return "";
  std::string best;
  int best_d = 1 << 30;
  for (const CLI::Option* opt : command.get_options()) {
    for (const std::string& name : opt->get_lnames()) {
      const std::string have = Normalise(name);
      int d = EditDistance(want, have);
      // A prefix or an extension of a name is close too (segment_length -> segment).
      if (std::min(want.size(), have.size()) >= 4 &&
          (want.rfind(have, 0) == 0 || have.rfind(want, 0) == 0))
        d = std::min(d, 1);
      if (d < best_d) {
        best_d = d;
        best = "--" + name;
      }
    }
  }
  // Close means at most a third of the name changed (and at most 3 edits).
  const int limit = std::min<int>(3, std::max<int>(1, static_cast<int>(want.size()) / 3));
  return best_d <= limit ? best : "";
}

std::string OptionName(const std::string& field) {
  std::string s = "--" + field;
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

}  // namespace roadprof::cli
