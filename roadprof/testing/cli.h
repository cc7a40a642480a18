#pragma once
// Helpers for tests that go through the real `roadprof` binary, as a user
// would: run it with arguments, capture exit code, stdout and stderr; make
// and clean up temporary folders and files.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace roadprof::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh temporary folder, removed (with its contents) on destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "roadprof_test_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) std::abort();
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Writes `contents` into `name` and returns its path.
  std::string Write(const std::string& name, const std::string& contents) const {
    std::ofstream(File(name), std::ios::binary) << contents;
    return File(name);
  }
  // Names of the entries in the folder (to check nothing half-written is left).
  std::vector<std::string> List() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_))
      names.push_back(e.path().filename().string());
    return names;
  }

 private:
  std::string path_;
};

// True in a build with AddressSanitizer, which reserves terabytes of address
// space: `ulimit -v` cannot be used there (the binary would not start).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

#ifdef ROADPROF_CLI
// Runs `roadprof args...` with at most `memory_kib` KiB of address space
// (ulimit -v; not under AddressSanitizer) and, if `timeout_s` > 0, killed
// after that many seconds (timeout -s KILL). exit_code is 128 + the signal
// if a signal ended it (the kill of the timeout included).
inline CliResult RunCliLimited(long memory_kib, int timeout_s,
                               const std::vector<std::string>& args) {
  TempDir io;
  std::string cmd;
  if (!kAddressSanitizer) cmd = "ulimit -v " + std::to_string(memory_kib) + " && ";
  cmd += "exec ";
  if (timeout_s > 0) cmd += "timeout -s KILL " + std::to_string(timeout_s) + " ";
  cmd += ShellQuote(ROADPROF_CLI);
  for (const auto& a : args) cmd += " " + ShellQuote(a);
  cmd += " >" + ShellQuote(io.File("out")) + " 2>" + ShellQuote(io.File("err")) + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = Slurp(io.File("out"));
  r.err = Slurp(io.File("err"));
  return r;
}

// Runs `roadprof args...` and captures its outputs.
inline CliResult RunCli(const std::vector<std::string>& args) {
  TempDir io;
  std::string cmd = ShellQuote(ROADPROF_CLI);
  for (const auto& a : args) cmd += " " + ShellQuote(a);
  cmd += " >" + ShellQuote(io.File("out")) + " 2>" + ShellQuote(io.File("err")) + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  r.out = Slurp(io.File("out"));
  r.err = Slurp(io.File("err"));
  return r;
}
#endif

inline bool Exists(const std::string& path) { return std::filesystem::exists(path); }

// Whether `text` (a message, a file) contains `part`.
inline bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The lines of a text after its leading '#' comments (a file's rows, when
// two files differ only in what their comments name).
inline std::string AfterComments(const std::string& text) {
  size_t at = 0;
  while (at < text.size() && text[at] == '#') at = text.find('\n', at) + 1;
  return text.substr(at);
}

}  // namespace roadprof::testing
