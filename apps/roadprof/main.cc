// roadprof: road profile estimation from vehicle accelerations.
// Exit codes (roadprof/common/error.h; printed by --help): 0 success, 2 bad
// input or usage (InputError), 3 an internal error (a failed ROADPROF_CHECK:
// a bug in roadprof), 4 a sound computation that gave no usable result
// (ComputationError), 1 anything else (out of memory, the system).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "apps/roadprof/command.h"
#include "roadprof/common/error.h"
#include "roadprof/common/version.h"

namespace {

// Data on stdout that could not be written (a full disk, a closed pipe) is a
// failed run: the last buffered bytes reach the file only here, so the exit
// code is decided after this flush.
bool StdoutFailed() {
  std::cout.flush();
  return !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout) != 0;
}

int CheckStdout(int code) {
  if (!StdoutFailed()) return code;
  std::fprintf(stderr, "roadprof: error: cannot write to standard output: %s\n",
               std::strerror(errno));
  return code == 0 ? 2 : code;
}

// `roadprof estimat`: the first argument, when it is no option, must be a
// command; CLI11 alone says only "A subcommand is required".
bool RefuseUnknownCommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string arg = argv[1];
  for (const CLI::App* sub : app.get_subcommands({}))
    if (sub->check_name(arg)) return false;
  std::string names;
  for (const CLI::App* sub : app.get_subcommands({}))
    names += (names.empty() ? "" : ", ") + sub->get_name();
  std::fprintf(stderr,
               "roadprof: unknown command %s; the nearest is %s (the commands: %s; roadprof "
               "--help)\n",
               roadprof::QuoteForMessage(arg).c_str(),
               roadprof::cli::NearestCommand(app, arg).c_str(), names.c_str());
  return true;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "roadprof: estimate the road profile under each wheel of a vehicle from its "
      "accelerometers (ISO 8608 roads, a full-vehicle ride model, NARX networks).",
      "roadprof"};
  app.set_version_flag("--version", std::string("roadprof ") + roadprof::kVersion);
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 success; 2 bad input or usage (the message names the file, line and field, "
      "or the option); 3 internal error (a bug in roadprof: please report it); 4 a computation "
      "on sound input gave no usable result (e.g. every training restart collapsed); 1 any other "
      "failure (out of memory, the system).");
  app.get_formatter()->column_width(40);

  auto& commands = roadprof::cli::Commands();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    sub->get_formatter()->column_width(40);
    c.setup(*sub);
  }
  roadprof::cli::HardenNumberOptions(app);
  roadprof::cli::RefuseEmptyAndControlValues(app);
  if (RefuseUnknownCommand(app, argc, argv)) return 2;

  try {
    app.parse(argc, argv);
  } catch (const CLI::ExtrasError& e) {
    // An unknown option: name the nearest valid one of the command.
    const auto subs = app.get_subcommands();
    CLI::App* sub = subs.empty() ? nullptr : subs.front();
    const std::vector<std::string> extras = sub != nullptr ? sub->remaining() : app.remaining();
    std::string msg;
    for (const std::string& arg : extras) {
      const std::string hint = sub != nullptr ? roadprof::cli::SuggestOption(*sub, arg) : "";
      if (arg.empty() || (arg[0] != '-' && hint.empty())) continue;
      msg += "roadprof " + (sub != nullptr ? sub->get_name() : std::string()) +
             ": unknown option " + roadprof::QuoteForMessage(arg) +
             (hint.empty() ? "" : "; did you mean " + hint + "?") + "\n";
    }
    if (msg.empty()) return app.exit(e) == 0 ? 0 : 2;
    std::fputs(msg.c_str(), stderr);
    std::fprintf(stderr, "Run with --help for more information.\n");
    return 2;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const roadprof::InputError& e) {
    std::fprintf(stderr, "roadprof: error: %s\n", e.what());
    return 2;
  } catch (const roadprof::cli::PartialFailure& e) {
    std::fprintf(stderr, "roadprof: %s\n", e.what());
    return roadprof::cli::kPartialFailureExit;
  } catch (const roadprof::InternalError& e) {
    std::fprintf(stderr,
                 "roadprof: internal error (a bug in roadprof, not in your input; please report "
                 "it with the command line): %s\n",
                 e.what());
    return 3;
  } catch (const roadprof::ComputationError& e) {
    std::fprintf(stderr, "roadprof: failed: %s\n", e.what());
    return 4;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "roadprof: failed: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roadprof: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return CheckStdout(Main(argc, argv)); }
