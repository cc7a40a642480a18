#pragma once
// Command registry of the roadprof CLI. Each command is a file cmd_NAME.cc
// that defines how to add its options to a CLI11 subcommand and registers
// itself at static-initialisation time:
//
//   ROADPROF_COMMAND(20, "road", "Synthesise an ISO 8608 road profile", SetupRoad);
//
// The number orders the commands in `roadprof --help`. The CLI is thin: a
// command parses options, reads files, calls the library, writes files.
// Errors in input are thrown as roadprof::InputError and reported by main.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace roadprof::cli {

struct Command {
  int order;
  std::string name;
  std::string description;
  std::function<void(CLI::App&)> setup;  // adds options and a callback
};

bool RegisterCommand(Command command);
std::vector<Command>& Commands();

// Strict number options, for every command at once (main calls this after
// the commands have added their options). CLI11 alone turns "--seed -1" and
// "--seed 18446744073709551616" into the same seed and "--length 1e999" into
// inf. Checked on the text, before conversion:
//  - unsigned options (seeds, counts): digits only, at most 2^64 - 1 (and the
//    target type's own maximum, which CLI11 checks);
//  - signed integer options: an optional '-' then digits;
//  - floating-point options: a finite number ("not a finite number" for
//    1e999, inf, nan);
//  - path options (--in, --out, --json, --plot, --road, ...): not empty (an
//    empty --out would otherwise mean "the default", or name no file).
void HardenNumberOptions(CLI::App& app);

// Every option that takes a value, of every command: an empty value is
// refused ("--iri-out ''" would otherwise mean "not asked for", "--only ''"
// "every job"; omit an option to get its default), and so is a control
// character (a line break, tab or escape): values are written into files'
// comments, plans and messages, where a line break would forge a line.
void RefuseEmptyAndControlValues(CLI::App& app);

// "Did you mean" for an unknown command: the registered command nearest to
// `arg` by edit distance (always one: the message names it).
std::string NearestCommand(const CLI::App& app, const std::string& arg);

// Parses a seed: an integer in [0, 2^64 - 1] written in decimal digits;
// throws InputError naming `field` otherwise. The one seed parser of the CLI.
std::uint64_t ParseSeed(const std::string& text, const std::string& field);

// "Did you mean" for an unknown argument of `command`: the option of that
// command nearest to `arg` by edit distance (with '_' read as '-' and the
// leading dashes ignored, so "--gd_n0", "gd-n0" and "segment_length" find
// "--gd-n0" and "--segment"), or "" if none is close.
std::string SuggestOption(const CLI::App& command, const std::string& arg);

// Where a command prints its summary lines: stdout, unless one of its data
// outputs (`--out -`, `--json -`, ...) goes there, then stderr, so that the
// piped CSV or JSON stays clean. Empty paths (an output not asked for) are
// ignored.
std::FILE* SummaryStream(std::initializer_list<std::string> data_paths);

// A command that did part of its work: some of its runs failed, the
// others were written (estimate --data FOLDER). main prints the message and
// exits with kPartialFailureExit.
struct PartialFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};
inline constexpr int kPartialFailureExit = 5;

// The CLI option for a library field name: "gd_n0" -> "--gd-n0".
std::string OptionName(const std::string& field);

}  // namespace roadprof::cli

#define ROADPROF_CONCAT_INNER(a, b) a##b
#define ROADPROF_CONCAT(a, b) ROADPROF_CONCAT_INNER(a, b)
#define ROADPROF_COMMAND(order, name, description, setup)                     \
  static const bool ROADPROF_CONCAT(roadprof_command_registered_, __LINE__) = \
      ::roadprof::cli::RegisterCommand({order, name, description, setup})
