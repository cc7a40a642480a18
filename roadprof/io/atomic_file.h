#pragma once
// Output files that appear whole or not at all, and bounded input files.
//
// Outputs. The data is written to a temporary file beside the target and
// renamed over it on Commit(); if the writer is destroyed without Commit()
// (an exception on the way), the temporary is removed and any existing target
// is left untouched. The target is resolved first (ResolveOutput):
//  - "-" and "/dev/stdout" mean standard output: the data is buffered and
//    written to stdout on Commit(), so a failed run still writes nothing;
//  - a symbolic link is followed to its final target, and the temporary file
//    is made beside that target and renamed onto it (the link stays a link);
//  - a target that exists and is not a regular file (a device, a folder, a
//    pipe) is refused: renaming over it would replace the device by a file;
//  - an existing target keeps its permission bits (a mode-600 file stays 600);
//  - an empty path names nothing and is refused.
// Temporary files are registered while they exist; SIGINT, SIGTERM, SIGHUP,
// SIGPIPE and SIGXFSZ (file size limit) remove them before the process dies
// with the same signal, so a killed run leaves no `*.tmp.PID` behind.
//
// Inputs. ReadFile refuses what is not a regular file (a device such as
// /dev/zero, a pipe or a folder: they cannot be sized, and could be endless)
// and files above kMaxInputFileBytes, before reading anything.
// ReadTextFile adds the text checks every text format shares: UTF-16 and
// binary files are refused with a message saying so (never echoing their
// bytes), invalid UTF-8 is refused with its line, and a UTF-8 byte-order mark
// is dropped.
#include <cstdint>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

namespace roadprof::io {

// The largest file any reader accepts: 256 MiB (about 4 million rows of a
// road CSV, or 1 million rows of a run CSV). Larger inputs are refused before
// they are read, so that memory stays bounded (a CSV is parsed into about as
// many bytes of doubles as it has bytes of text).
inline constexpr std::uint64_t kMaxInputFileBytes = 256ull << 20;

struct OutputTarget {
  std::string path;        // final regular file to replace (links resolved)
  bool to_stdout = false;  // "-" or /dev/stdout
};

// Resolves an output path as described above; throws InputError naming the
// path if it is empty, a link loop, or an existing non-regular file.
OutputTarget ResolveOutput(const std::string& path);

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return *out_; }
  // Flushes, checks for write errors, and renames into place (or writes the
  // buffer to stdout). Throws InputError naming the path if it cannot.
  void Commit();

 private:
  std::string path_;  // as given, for messages
  OutputTarget target_;
  std::string tmp_path_;
  std::ofstream file_;
  std::ostringstream buffer_;  // stdout only
  std::ostream* out_ = nullptr;
  int slot_ = -1;  // signal-cleanup registration
  bool committed_ = false;
};

// Registers `path` for removal if the process is killed by SIGINT, SIGTERM,
// SIGHUP, SIGPIPE or SIGXFSZ while the guard lives (for temporary files made
// by others, such as gnuplot's figure beside its target). Installs the
// handlers on first use, leaving alone a signal the parent set to be ignored.
class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& path);
  ~TempFileGuard();
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  int slot_ = -1;
};

// Renames a finished temporary file onto a resolved target, keeping the
// target's permission bits if it exists, or copies it to stdout.
void CommitTempFile(const std::string& tmp_path, const OutputTarget& target,
                    const std::string& path_for_messages);

// Writes `contents` to `path` atomically.
void WriteFileAtomic(const std::string& path, const std::string& contents);

// Reads a whole regular file of at most kMaxInputFileBytes; throws
// InputError naming the path otherwise.
std::string ReadFile(const std::string& path);
// ReadFile plus the text checks above (UTF-8, no UTF-16, no binary, BOM dropped).
std::string ReadTextFile(const std::string& path);
// The same checks on text already in memory (`source` names it in messages).
void RequireUtf8Text(std::string_view text, const std::string& source);

// Creates a directory and its parents if missing; throws InputError on failure.
void MakeDirectories(const std::string& path);

// Names that become file names (study road names): [A-Za-z0-9_.-]+, not
// starting with '.', at most 64 characters. kSafeNameRule says so in words.
bool IsSafeName(std::string_view name);
inline constexpr const char* kSafeNameRule =
    "must be 1 to 64 characters from A-Z a-z 0-9 _ . - and not start with '.'";

}  // namespace roadprof::io
