#pragma once
// Errors: three outcomes besides success, each with its type and exit code.
//  - Bad input (InputError, exit 2): a file, an option or a parameter that
//    cannot be used (Drake's rule: exceptions report bad input). Whatever a
//    user's value can cause is this.
//  - A sound computation that failed (ComputationError, exit 4): valid
//    input, working code, no usable result - every restart of a training
//    collapsed, a result overflowed to a non-finite number. Expected
//    outcomes of algorithms (iteration limits, early stops) are results,
//    not exceptions; this is for the case where no result can be written.
//  - A broken invariant of roadprof's own code (a bug, not bad input):
//    ROADPROF_CHECK's InternalError, exit 3: the CLI says "internal error"
//    and where, so that a bug is never reported as the user's bad input.
// Anything else (std::bad_alloc, an error of the system) exits 1.
//
// InputError carries where the problem is (file, line, field) so that the CLI
// can print one precise line:
//   road.csv:17: field 'left_m': not a number: "abc"
#include <stdexcept>
#include <string>
#include <string_view>

namespace roadprof {

struct InputLocation {
  std::string file;   // path as given by the user; empty if not from a file
  int line = 0;       // 1-based line number; 0 if not known / not applicable
  std::string field;  // column, key or option name; empty if none
};

class InputError : public std::runtime_error {
 public:
  InputError(InputLocation where, std::string_view what);
  explicit InputError(std::string_view what) : InputError(InputLocation{}, what) {}

  const InputLocation& where() const { return where_; }
  const std::string& bare_message() const { return bare_; }

 private:
  InputLocation where_;
  std::string bare_;
};

// Formats "file:line: field 'f': what" leaving out the parts that are empty.
// Every part goes through SanitizeForMessage: control bytes are escaped and
// the field is cut to 64 characters, so no input can put raw bytes, a line
// break or megabytes of text into a message.
std::string FormatInputError(const InputLocation& where, std::string_view what);

// Text echoed from an input, made safe for a one-line message: control bytes
// (line breaks, escape sequences) and bytes that are not UTF-8 become \xNN,
// and text beyond `max_chars` bytes is cut (at a character boundary) with
// "..." appended. `max_chars` 0 means no cut. `keep_newlines` lets '\n'
// through (a message that lists several problems on several lines).
std::string SanitizeForMessage(std::string_view text, size_t max_chars = 0,
                               bool keep_newlines = false);
// A cell or value quoted for a message: "text", cut to 40 characters.
std::string QuoteForMessage(std::string_view text);

// Throws InputError{{"", 0, field}, message} when `condition` is false. Used by
// the Validate() methods of Options and Params structs.
inline void Require(bool condition, std::string_view field, std::string_view message) {
  if (!condition) throw InputError(InputLocation{"", 0, std::string(field)}, message);
}

// A sound computation on valid input that gave no usable result (see the
// top of this file); the CLI prints "failed: ..." and exits 4.
class ComputationError : public std::runtime_error {
 public:
  explicit ComputationError(const std::string& what) : std::runtime_error(what) {}
};

// A failed ROADPROF_CHECK: what failed and where in roadprof's source.
class InternalError : public std::logic_error {
 public:
  InternalError(std::string_view condition, std::string_view message, const char* file, int line);
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

[[noreturn]] void FailCheck(const char* condition, std::string_view message, const char* file,
                            int line);

}  // namespace roadprof

// Checks an invariant of roadprof's own code (sizes a caller inside
// roadprof must get right, states an algorithm guarantees). Never for what
// a user gave: that is InputError.
#define ROADPROF_CHECK(condition, message)                                            \
  do {                                                                                \
    if (!(condition)) ::roadprof::FailCheck(#condition, message, __FILE__, __LINE__); \
  } while (0)
