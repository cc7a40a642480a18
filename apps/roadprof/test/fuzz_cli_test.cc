// Mutated inputs for every reader, through the binary as a user (or an
// attacker) would give them: seeded byte and line mutations (truncation,
// duplicated, deleted and swapped lines, flipped digits, huge and tiny
// numbers, NaN and infinities, empty fields, deep nesting, binary bytes,
// very long lines) of the shipped data files and of small files the test
// makes, each run under a memory cap (ulimit -v) and a timeout. What must
// hold for every one: no signal (no crash, no kill by the cap or the
// timeout), never an internal error (exit 3), exit 0 or 2, and on exit 2 a
// message that names the mutated file.
//
// ROADPROF_FUZZ_RUNS sets the mutations per target (default 80, 12 under
// AddressSanitizer, where the binary is about 5x slower and ulimit -v cannot
// be used: ASan reserves terabytes of address space).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "roadprof/testing/cli.h"

namespace roadprof::cli {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

constexpr bool kSanitized = roadprof::testing::kAddressSanitizer;

// 1.5 GB of address space, and 60 s (the slowest accepted input measured
// here takes under 2 s; the cap is for a hang, not a measurement).
constexpr long kMemoryCapKiB = 1'500'000;
constexpr int kTimeoutS = 60;

int RunsPerTarget() {
  if (const char* env = std::getenv("ROADPROF_FUZZ_RUNS")) return std::max(1, std::atoi(env));
  return kSanitized ? 12 : 80;
}

struct Outcome {
  int exit_code = -1;  // the exit code, if the binary ended normally
  int signal = 0;      // the signal that ended it, if any (SIGKILL for the timeout)
  std::string err;
};

// Runs `roadprof args...` under the memory cap and timeout.
Outcome RunCapped(const std::vector<std::string>& args) {
  const testing::CliResult r = roadprof::testing::RunCliLimited(kMemoryCapKiB, kTimeoutS, args);
  Outcome o;
  o.err = r.err;
  if (r.exit_code > 128)
    o.signal = r.exit_code - 128;  // a signal (the shell's report of one, or the timeout's KILL)
  else if (r.exit_code == 124)
    o.signal = SIGKILL;  // timeout's own code
  else
    o.exit_code = r.exit_code;
  return o;
}

// ---- mutations -------------------------------------------------------------

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(pos, end - pos));
    pos = end + 1;
  }
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (size_t i = 0; i < lines.size(); ++i) s += lines[i] + (i + 1 < lines.size() ? "\n" : "");
  return s;
}

// Spans of the numbers in `text` (a digit run with its sign, point and exponent).
std::vector<std::pair<size_t, size_t>> Numbers(const std::string& text) {
  std::vector<std::pair<size_t, size_t>> spans;
  size_t i = 0;
  auto part = [](char c) {
    return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '-' || c == '+';
  };
  while (i < text.size()) {
    if (text[i] >= '0' && text[i] <= '9') {
      size_t a = i;
      if (a > 0 && (text[a - 1] == '-' || text[a - 1] == '.')) --a;
      size_t b = i;
      while (b < text.size() && part(text[b])) ++b;
      spans.emplace_back(a, b - a);
      i = b;
    } else {
      ++i;
    }
  }
  return spans;
}

using Rng = std::mt19937_64;

size_t Pick(Rng& rng, size_t n) {
  return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng);
}

std::string ReplaceNumber(const std::string& text, Rng& rng, const std::vector<std::string>& with) {
  const auto spans = Numbers(text);
  if (spans.empty()) return text;
  const auto [a, n] = spans[Pick(rng, spans.size())];
  std::string s = text;
  s.replace(a, n, with[Pick(rng, with.size())]);
  return s;
}

// One mutation of `text`; `kind` picks it (the caller cycles through them).
std::string Mutate(const std::string& text, int kind, Rng& rng) {
  std::vector<std::string> lines = Lines(text);
  switch (kind % 14) {
    case 0:  // truncated anywhere, also inside a number or a line
      return text.substr(0, Pick(rng, text.size() + 1));
    case 1: {  // a line duplicated
      const size_t i = Pick(rng, lines.size());
      lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
      return Join(lines);
    }
    case 2: {  // a line deleted
      lines.erase(lines.begin() + static_cast<long>(Pick(rng, lines.size())));
      return Join(lines);
    }
    case 3: {  // two lines swapped
      std::swap(lines[Pick(rng, lines.size())], lines[Pick(rng, lines.size())]);
      return Join(lines);
    }
    case 4: {  // digits flipped
      std::string s = text;
      for (int k = 0; k < 3; ++k) {
        std::vector<size_t> digits;
        for (size_t i = 0; i < s.size(); ++i)
          if (s[i] >= '0' && s[i] <= '9') digits.push_back(i);
        if (digits.empty()) break;
        s[digits[Pick(rng, digits.size())]] = static_cast<char>('0' + Pick(rng, 10));
      }
      return s;
    }
    case 5:  // a huge number
      return ReplaceNumber(text, rng,
                           {"1e308", "-1e308", "1e19", "9223372036854775808", "99999999999", "1e12",
                            "-1e13", "4294967296", "2147483648"});
    case 6:  // a tiny or zero number
      return ReplaceNumber(text, rng, {"1e-320", "0", "-0", "1e-300", "5e-324", "-1"});
    case 7:  // NaN and infinities
      return ReplaceNumber(text, rng, {"nan", "NaN", "inf", "-inf", "1e999", "0x10", "1,5"});
    case 8: {  // an empty field
      const auto spans = Numbers(text);
      if (spans.empty()) return text;
      const auto [a, n] = spans[Pick(rng, spans.size())];
      std::string s = text;
      s.erase(a, n);
      return s;
    }
    case 9: {  // deep nesting (JSON arrays, TOML inline arrays, CSV nonsense)
      const size_t i = Pick(rng, lines.size());
      const int depth = 100000;
      std::string v = std::string(depth, '[') + std::string(depth, ']');
      if (text.find('{') != std::string::npos) {  // JSON: nest a value in place
        const size_t colon = text.find(':', Pick(rng, text.size()));
        if (colon != std::string::npos) {
          std::string s = text;
          s.insert(colon + 1, std::string(depth, '['));
          const size_t end = s.find_first_of(",}", colon + 1 + depth);
          s.insert(end == std::string::npos ? s.size() : end, std::string(depth, ']'));
          return s;
        }
      }
      lines.insert(lines.begin() + static_cast<long>(i), "deep = " + v);
      return Join(lines);
    }
    case 10: {  // binary bytes
      std::string s = text;
      const size_t n = 1 + Pick(rng, 16);
      std::string bytes;
      for (size_t k = 0; k < n; ++k) bytes += static_cast<char>(Pick(rng, 256));
      s.insert(Pick(rng, s.size() + 1), bytes);
      return s;
    }
    case 11: {  // a very long line
      lines.insert(lines.begin() + static_cast<long>(Pick(rng, lines.size())),
                   std::string(200000, Pick(rng, 2) ? '7' : ','));
      return Join(lines);
    }
    case 12: {  // the whole text twice (a second header inside the data)
      return text + text;
    }
    default: {  // several of the above
      std::string s = text;
      for (int k = 0; k < 3; ++k) s = Mutate(s, static_cast<int>(Pick(rng, 12)), rng);
      return s;
    }
  }
}

// ---- targets ---------------------------------------------------------------

// A reader and the commands that use it: `args(path, out_dir)` gives the
// command line for the mutated file at `path`.
struct Target {
  std::string name;  // also the mutated file's name, so messages can be checked for it
  std::string seed;  // the text mutated
  std::vector<std::function<std::vector<std::string>(const std::string&, const std::string&)>>
      commands;
};

std::string Data(const std::string& rel) {
  return Slurp(std::string(ROADPROF_DATA_DIR) + "/" + rel);
}

class FuzzCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    road_ = dir_->File("base_road.csv");
    run_ = dir_->File("base_run.csv");
    model_ = dir_->File("base_model.json");
    auto ok = [](const testing::CliResult& r) { ASSERT_EQ(r.exit_code, 0) << r.err; };
    ok(RunCli({"road", "--class", "D", "--length", "60", "--seed", "3", "--out", road_}));
    ok(RunCli({"simulate", "--road", road_, "--speed", "20", "--duration", "1.5", "--out", run_}));
    ok(RunCli({"train", "--data", run_, "--hidden", "3", "--input-delays", "0:1",
               "--feedback-delays", "1", "--epochs", "3", "--skip-s", "0", "--out", model_}));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static std::vector<Target> Targets() {
    using Args = std::vector<std::string>;
    const std::string road = road_, run = run_, model = model_;
    std::vector<Target> t;
    t.push_back({"road.csv",
                 Slurp(road_),
                 {[](auto& f, auto&) {
                    return Args{"psd", "--in", f};
                  },
                  [](auto& f, auto& o) {
                    return Args{"road", "--from", f, "--out", o + "/r.csv"};
                  },
                  [](auto& f, auto& o) {
                    return Args{"simulate", "--road",      f, "--duration", "0.5",
                                "--out",    o + "/run.csv"};
                  },
                  [](auto& f, auto&) {
                    return Args{"classify", "--in", f};
                  },
                  [](auto& f, auto&) {
                    return Args{"iri", "--in", f, "--segment", "10"};
                  }}});
    t.push_back({"profile_1.txt",
                 Data("profile_1.txt"),
                 {[](auto& f, auto&) {
                    return Args{"iri", "--in", f};
                  },
                  [](auto& f, auto& o) {
                    return Args{"road", "--from", f, "--out", o + "/r.csv"};
                  },
                  [](auto& f, auto&) {
                    return Args{"psd", "--in", f};
                  }}});
    t.push_back({"run.csv",
                 Slurp(run_),
                 {[](auto& f, auto& o) {
                    return Args{"estimate",   "--method",  "kalman",     "--data",    f,   "--out",
                                o + "/e.csv", "--iri-out", o + "/s.csv", "--segment", "50"};
                  },
                  [model](auto& f, auto& o) {
                    return Args{"estimate", "--model", model, "--data", f, "--out", o + "/e.csv"};
                  },
                  [](auto& f, auto& o) {
                    return Args{"train",
                                "--data",
                                f,
                                "--hidden",
                                "2",
                                "--input-delays",
                                "0",
                                "--feedback-delays",
                                "1",
                                "--epochs",
                                "2",
                                "--skip-s",
                                "0",
                                "--out",
                                o + "/m.json"};
                  },
                  [](auto& f, auto&) {
                    return Args{"psd", "--in", f, "--column", "acc_fl"};
                  }}});
    t.push_back({"straight.crg", Data("roads/handmade_straight.crg"), {[](auto& f, auto& o) {
                   return Args{"road", "--from", f, "--out", o + "/r.csv"};
                 }}});
    t.push_back({"model.json", Slurp(model_), {[run](auto& f, auto& o) {
                   return Args{"estimate", "--model", f, "--data", run, "--out", o + "/e.csv"};
                 }}});
    for (const char* study : {"paper.toml", "paper_noise.toml"})
      t.push_back({study,
                   Data(std::string("studies/") + study),
                   {[](auto& f, auto&) {
                      return Args{"reproduce", "--study", f, "--print-study"};
                    },
                    [](auto& f, auto& o) {
                      return Args{"reproduce", "--study", f, "--plan", "--out", o + "/res"};
                    }}});
    t.push_back({"jeep.toml",
                 Data("vehicles/jeep.toml"),
                 {[](auto& f, auto&) {
                    return Args{"vehicle", "--vehicle", f};
                  },
                  [road](auto& f, auto& o) {
                    return Args{"simulate",   "--road", road,    "--vehicle",   f,
                                "--duration", "0.5",    "--out", o + "/run.csv"};
                  }}});
    t.push_back({"drive.csv", Data("drives/accelerate_brake.csv"), {[road](auto& f, auto& o) {
                   return Args{"simulate",   "--road", road,    "--speed",     f,
                               "--duration", "0.5",    "--out", o + "/run.csv"};
                 }}});
    return t;
  }

  static TempDir* dir_;
  static std::string road_, run_, model_;
};

TempDir* FuzzCliTest::dir_ = nullptr;
std::string FuzzCliTest::road_, FuzzCliTest::run_, FuzzCliTest::model_;

// Every mutated input ends in exit 0 or 2, never a signal or exit 3, and a
// refusal names the file.
TEST_F(FuzzCliTest, MutatedInputsAreReadOrRefusedNamingTheFile) {
  const int runs = RunsPerTarget();
  int tried = 0, refused = 0;
  std::vector<std::string> failures;
  const std::vector<Target> targets = Targets();
  for (size_t ti = 0; ti < targets.size(); ++ti) {
    const Target& target = targets[ti];
    for (int i = 0; i < runs; ++i) {
      Rng rng(1000003u * ti + static_cast<unsigned>(i));
      const std::string text = Mutate(target.seed, i, rng);
      TempDir work;
      const std::string path = work.Write(target.name, text);
      const auto& command = target.commands[static_cast<size_t>(i) % target.commands.size()];
      const std::vector<std::string> args = command(path, work.path());
      const Outcome o = RunCapped(args);
      ++tried;
      std::string what;
      if (o.signal != 0)
        what = "ended by signal " + std::to_string(o.signal);
      else if (o.exit_code != 0 && o.exit_code != 2)
        what = "exit " + std::to_string(o.exit_code);
      else if (o.exit_code == 2 && o.err.find(target.name) == std::string::npos)
        what = "exit 2 without the file's name";
      if (o.exit_code == 2) ++refused;
      if (!what.empty()) {
        std::string line = target.name + " mutation " + std::to_string(i) + " (kind " +
                           std::to_string(i % 14) + "), roadprof";
        for (const auto& a : args) line += " " + a;
        // Keep the input for a look (its folder goes at the end of the scope).
        const std::string kept =
            ::testing::TempDir() + "fuzz_" + target.name + "_" + std::to_string(i);
        std::ofstream(kept, std::ios::binary) << text;
        line += " (input kept in " + kept + ")";
        failures.push_back(line + ": " + what + ": " + o.err.substr(0, 300));
      }
    }
  }
  std::printf("fuzz: %d mutated inputs over %zu targets, %d refused (exit 2), %d read\n", tried,
              targets.size(), refused, tried - refused);
  for (const auto& f : failures) ADD_FAILURE() << f;
  EXPECT_TRUE(failures.empty()) << failures.size() << " of " << tried << " inputs failed";
}

}  // namespace
}  // namespace roadprof::cli
