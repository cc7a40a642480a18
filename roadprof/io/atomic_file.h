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
//
// Temporaries are created with O_CREAT | O_EXCL | O_NOFOLLOW under a name no
// one can predict, ".roadprof-tmp-RRRRRRRRRRRR-NAME" (12 random characters
// from getrandom), in the target's folder: a file or symbolic link planted in
// advance is never opened, followed or truncated. A temporary left behind by
// a killed run (SIGKILL, power loss) is removed by the next run that writes
// into the same folder, once it is older than kOrphanTemporaryAge_s and is a
// regular file of the same user with exactly that naming; nothing else is
// touched. Temporary files are registered while they exist; SIGINT, SIGTERM,
// SIGHUP, SIGPIPE and SIGXFSZ (file size limit) remove them before the
// process dies with the same signal.
//
// A command's outputs are one transaction (OutputSet): every output path is
// checked before anything is written, every output is staged to its own
// temporary, and all are committed only after all of them succeeded, so a
// failing command never replaces an existing file.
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
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

namespace roadprof::io {

// The largest file any reader accepts: 256 MiB (about 4 million rows of a
// road CSV, or 1 million rows of a run CSV). Larger inputs are refused before
// they are read, so that memory stays bounded (a CSV is parsed into about as
// many bytes of doubles as it has bytes of text).
inline constexpr std::uint64_t kMaxInputFileBytes = 256ull << 20;

// A temporary of roadprof's naming older than this (1 hour) belongs to no
// live run: a write runs from creating its temporary to renaming it, and the
// longest (a figure drawn by gnuplot, a command's staged outputs) take seconds.
inline constexpr double kOrphanTemporaryAge_s = 3600;

struct OutputTarget {
  std::string path;        // final regular file to replace (links resolved)
  bool to_stdout = false;  // "-" or /dev/stdout
};

// Resolves an output path as described above; throws InputError naming the
// path if it is empty, a link loop, or an existing non-regular file.
OutputTarget ResolveOutput(const std::string& path);

// An output stream over a file descriptor that remembers the first write
// error (errno), for temporaries opened with open(2) flags std::ofstream
// cannot give.
class FdStreamBuf : public std::streambuf {
 public:
  FdStreamBuf() { setp(buffer_, buffer_ + sizeof buffer_); }
  void reset(int fd) { fd_ = fd; }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override;
  int sync() override;

 private:
  bool Drain();
  int fd_ = -1;
  int error_ = 0;
  char buffer_[1 << 16];
};

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return *out_; }
  // Flushes, checks for write errors, and renames into place (or writes the
  // buffer to stdout); inside an OutputSet that declares this path, hands the
  // finished temporary to the set instead. Throws InputError naming the path
  // if it cannot.
  void Commit();

 private:
  std::string path_;  // as given, for messages
  OutputTarget target_;
  std::string tmp_path_;
  int fd_ = -1;
  FdStreamBuf file_buf_;
  std::ostream file_{&file_buf_};
  std::ostringstream buffer_;  // stdout only
  std::ostream* out_ = nullptr;
  int slot_ = -1;  // signal-cleanup registration
  bool committed_ = false;
};

// A name of the temporaries' own naming (".roadprof-tmp-" and 12 random
// characters): what a killed write may leave behind.
bool IsTemporaryName(std::string_view name);

// Creates an empty temporary file beside `target_path` (a resolved target,
// OutputTarget::path) as described above and returns its path, for programs
// that write to a path of their own (gnuplot). Registered for signal cleanup
// by the caller (TempFileGuard). Throws InputError naming
// `path_for_messages` if it cannot.
std::string MakeTempFileBeside(const std::string& target_path,
                               const std::string& path_for_messages);

// One command's outputs as one transaction. Construct it before computing or
// writing anything, with every output the command may write (option name and
// path; empty paths, outputs not asked for, are skipped). The constructor
// checks each path and refuses, naming the option:
//  - a control character in the path (it is written into files and messages);
//  - a folder, a device or other non-regular file, a link loop;
//  - a folder that does not exist or cannot be written;
//  - two outputs naming one file (after links and "..", or hard links), and
//    standard output ("-", /dev/stdout) named twice: naming both options.
// While the set lives, every AtomicFile and CommitTempFile of this thread
// whose target is one of its outputs stages the finished temporary (or the
// stdout data) here instead of replacing the target. Commit() writes the
// standard-output data first (the one output that can still fail, a full
// disk behind a pipe), then renames every staged temporary into place.
// Destroyed without Commit() (an exception on the way), it removes every
// staged temporary: no existing file is replaced.
class OutputSet {
 public:
  struct Output {
    std::string option;  // "--out"
    std::string path;    // as given; "" = not asked for
  };
  explicit OutputSet(std::vector<Output> outputs);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  void Commit();

  // The set of this thread in which a write to `target` is staged, or null.
  static OutputSet* Claiming(const OutputTarget& target);
  // Takes over a finished temporary (its signal-cleanup slot too) or stdout data.
  void StageFile(const OutputTarget& target, std::string tmp_path, int slot);
  void StageStdout(std::string data);

 private:
  struct Declared {
    std::string option, path;
    OutputTarget target;
    std::string key;  // canonical path, or "-" for standard output
  };
  struct Staged {
    OutputTarget target;
    std::string path;  // as given
    std::string tmp_path;
    int slot = -1;
  };
  const Declared* Find(const OutputTarget& target) const;
  void RemoveStaged();

  std::vector<Declared> declared_;
  std::vector<Staged> staged_;
  std::string stdout_data_;
  bool has_stdout_data_ = false;
  bool committed_ = false;
  OutputSet* previous_ = nullptr;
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
// target's permission bits if it exists, or copies it to stdout (staged in
// the OutputSet that declares the target, if any).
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
