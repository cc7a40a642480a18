#include "apps/roadprof/command.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/fields.h"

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

// "" if `text` is a number of the kind, else the reason (the messages of
// io::ParseNumberText and its kin, the one reader of numbers as text).
template <class Parse>
std::string Why(Parse parse) {
  try {
    parse();
  } catch (const InputError& e) {
    return e.bare_message();
  }
  return "";
}

std::string CheckUnsigned(const std::string& text) {
  return Why([&] { io::ParseSeedText(text, ""); });
}

std::string CheckSigned(const std::string& text) {
  return Why([&] {
    io::ParseIntegerText(text, std::numeric_limits<long long>::min(),
                         std::numeric_limits<long long>::max(), "");
  });
}

std::string CheckFinite(const std::string& text) {
  return Why([&] { io::ParseNumberText(text, ""); });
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
  return io::ParseSeedText(text, field);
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
      // Spaces around a number are dropped first (" 5" and "5 " read alike),
      // in place, so that CLI11 converts the same text that was checked.
      opt->transform(CLI::Validator(
          [check, is_path](std::string& v) {
            if (!is_path) v = std::string(io::TrimSpaces(v));
            return check(v);
          },
          ""));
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
