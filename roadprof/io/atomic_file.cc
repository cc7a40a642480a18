#include "roadprof/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"

namespace roadprof::io {
namespace {

// ---- Signal cleanup of temporary files -------------------------------------
// A fixed table (no allocation in the handler): a slot is free (0), being
// filled (1) or holds a live path (2). The handler only reads live slots and
// calls unlink(), which is async-signal-safe.
constexpr int kSlots = 64;
constexpr size_t kSlotPathBytes = 4096;
struct Slot {
  std::atomic<int> state{0};
  char path[kSlotPathBytes];
};
Slot g_slots[kSlots];
constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXFSZ};

extern "C" void RemoveTempFilesAndDie(int sig) {
  for (Slot& s : g_slots)
    if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
  // SA_RESETHAND restored the default action; the raised signal is delivered
  // when the handler returns, so the process dies of the same signal.
  ::raise(sig);
}

void InstallHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kCleanupSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      // A signal the parent set to be ignored (nohup, SIGPIPE in some shells)
      // or one the program handles itself is left alone.
      if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = RemoveTempFilesAndDie;
      sigemptyset(&sa.sa_mask);
      for (int other : kCleanupSignals) sigaddset(&sa.sa_mask, other);
      sa.sa_flags = SA_RESETHAND;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

int RegisterTemp(const std::string& path) {
  InstallHandlers();
  if (path.size() >= kSlotPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(2, std::memory_order_release);
      return i;
    }
  }
  return -1;  // table full: still correct, only not cleaned up on a signal
}

void UnregisterTemp(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0, std::memory_order_release);
}

std::string ParentOf(const std::string& p) {
  const size_t slash = p.rfind('/');
  if (slash == std::string::npos) return "";
  return p.substr(0, slash + 1);
}

// Keeps an existing target's permission bits on the file that replaces it.
void CopyMode(const std::string& from, const std::string& to) {
  struct stat st {};
  if (::stat(from.c_str(), &st) == 0) ::chmod(to.c_str(), st.st_mode & 07777);
}

}  // namespace

OutputTarget ResolveOutput(const std::string& path) {
  if (path.empty())
    throw InputError({"", 0, ""},
                     "an output path is empty: it names no file (give a file, or - "
                     "for standard output)");
  if (path == "-" || path == "/dev/stdout") return {path, true};
  std::string p = path;
  for (int hops = 0;; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) return {p, false};  // new file (or open() says why not)
    if (S_ISLNK(st.st_mode)) {
      if (hops >= 40) throw InputError({path, 0, ""}, "too many levels of symbolic links");
      std::string target(4096, '\0');
      const ssize_t n = ::readlink(p.c_str(), target.data(), target.size());
      if (n < 0 || static_cast<size_t>(n) >= target.size())
        throw InputError({path, 0, ""}, "cannot read the symbolic link");
      target.resize(static_cast<size_t>(n));
      p = target.front() == '/' ? target : ParentOf(p) + target;
      continue;
    }
    if (S_ISDIR(st.st_mode)) throw InputError({path, 0, ""}, "is a directory, not a file");
    if (!S_ISREG(st.st_mode))
      throw InputError({path, 0, ""},
                       "is not a regular file (a device, pipe or socket): roadprof replaces only "
                       "regular files; use - for standard output");
    return {p, false};
  }
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  target_ = ResolveOutput(path_);
  if (target_.to_stdout) {
    out_ = &buffer_;
    return;
  }
  tmp_path_ = target_.path + ".tmp." + std::to_string(::getpid());
  slot_ = RegisterTemp(tmp_path_);
  file_.open(tmp_path_, std::ios::binary | std::ios::trunc);
  if (!file_) {
    UnregisterTemp(slot_);
    slot_ = -1;
    throw InputError({path_, 0, ""},
                     std::string("cannot open for writing: ") + std::strerror(errno));
  }
  out_ = &file_;
}

AtomicFile::~AtomicFile() {
  if (!committed_ && !target_.to_stdout) {
    file_.close();
    std::remove(tmp_path_.c_str());
  }
  UnregisterTemp(slot_);
}

void CommitTempFile(const std::string& tmp_path, const OutputTarget& target,
                    const std::string& path_for_messages) {
  if (target.to_stdout) {
    const std::string data = ReadFile(tmp_path);
    if (std::fwrite(data.data(), 1, data.size(), stdout) != data.size() || std::fflush(stdout) != 0)
      throw InputError({path_for_messages, 0, ""}, "cannot write to standard output");
    std::remove(tmp_path.c_str());
    return;
  }
  CopyMode(target.path, tmp_path);
  std::error_code ec;
  std::filesystem::rename(tmp_path, target.path, ec);
  if (ec) throw InputError({path_for_messages, 0, ""}, "cannot rename into place: " + ec.message());
}

void AtomicFile::Commit() {
  if (target_.to_stdout) {
    const std::string data = buffer_.str();
    if (std::fwrite(data.data(), 1, data.size(), stdout) != data.size() || std::fflush(stdout) != 0)
      throw InputError({path_, 0, ""}, "cannot write to standard output");
    committed_ = true;
    return;
  }
  file_.flush();
  const bool ok = static_cast<bool>(file_);
  file_.close();
  if (!ok || file_.fail()) throw InputError({path_, 0, ""}, "write failed (disk full?)");
  CopyMode(target_.path, tmp_path_);
  std::error_code ec;
  std::filesystem::rename(tmp_path_, target_.path, ec);
  if (ec) throw InputError({path_, 0, ""}, "cannot rename into place: " + ec.message());
  committed_ = true;
}

TempFileGuard::TempFileGuard(const std::string& path) : slot_(RegisterTemp(path)) {}
TempFileGuard::~TempFileGuard() { UnregisterTemp(slot_); }

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  AtomicFile f(path);
  f.stream() << contents;
  f.Commit();
}

std::string ReadFile(const std::string& path) {
  if (path.empty()) throw InputError({"", 0, ""}, "an input path is empty: it names no file");
  // O_NONBLOCK: opening a pipe must not wait for a writer; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
    throw InputError({path, 0, ""},
                     std::string("cannot open for reading: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError({path, 0, ""}, "cannot read the file's size");
  if (S_ISDIR(st.st_mode)) throw InputError({path, 0, ""}, "is a directory");
  if (!S_ISREG(st.st_mode))
    throw InputError({path, 0, ""},
                     "is not a regular file (a device, pipe or socket): roadprof reads only "
                     "regular files, whose size it can check first; save the data to a file");
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > kMaxInputFileBytes)
    throw InputError({path, 0, ""}, "is " + FormatNumber(static_cast<double>(size) / (1 << 20), 4) +
                                        " MiB, above roadprof's input limit of " +
                                        std::to_string(kMaxInputFileBytes >> 20) + " MiB");
  std::string data(static_cast<size_t>(size), '\0');
  size_t got = 0;
  while (got < data.size()) {
    const ssize_t n = ::read(fd, data.data() + got, data.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError({path, 0, ""}, std::string("read failed: ") + std::strerror(errno));
    if (n == 0) break;  // the file shrank while being read
    got += static_cast<size_t>(n);
  }
  data.resize(got);
  return data;
}

namespace {

// The length of the valid multi-byte UTF-8 sequence at text[i]: lead byte,
// then 1..3 continuation bytes; no overlong forms, no surrogates, nothing
// above U+10FFFF. 0 if there is none.
size_t Utf8SequenceLength(std::string_view text, size_t i) {
  const auto u = [&](size_t at) { return static_cast<unsigned char>(text[at]); };
  const unsigned char c = u(i);
  int extra = 0;
  unsigned min = 0;
  if (c >= 0xC2 && c <= 0xDF) {
    extra = 1;
    min = 0x80;
  } else if (c >= 0xE0 && c <= 0xEF) {
    extra = 2;
    min = 0x800;
  } else if (c >= 0xF0 && c <= 0xF4) {
    extra = 3;
    min = 0x10000;
  } else {
    return 0;
  }
  if (i + static_cast<size_t>(extra) >= text.size()) return 0;
  unsigned cp = c & (extra == 1 ? 0x1F : extra == 2 ? 0x0F : 0x07);
  for (int k = 1; k <= extra; ++k) {
    if ((u(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (u(i + k) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return static_cast<size_t>(extra) + 1;
}

// Why the control byte at text[i] (not a text one) makes the file no text.
std::string ControlByteMessage(std::string_view text, size_t i) {
  const auto u = [&](size_t at) { return static_cast<unsigned char>(text[at]); };
  if (u(i) == 0) {
    // ASCII stored as UTF-16 has a NUL beside every character.
    const bool utf16 = (i + 1 < text.size() && u(i + 1) != 0 && u(i + 1) < 0x80) ||
                       (i > 0 && u(i - 1) != 0 && u(i - 1) < 0x80);
    return utf16 ? "UTF-16 text (NUL bytes between the characters): save the file as UTF-8"
                 : "not UTF-8 text (a NUL byte: a binary file?)";
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "not UTF-8 text (control byte 0x%02X: a binary file?)", u(i));
  return buf;
}

}  // namespace

void RequireUtf8Text(std::string_view text, const std::string& source) {
  const auto u = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
  if (text.size() >= 2 && ((u(0) == 0xFF && u(1) == 0xFE) || (u(0) == 0xFE && u(1) == 0xFF)))
    throw InputError({source, 1, ""}, "UTF-16 text: save the file as UTF-8");
  auto fail = [&](size_t pos, const std::string& what) {
    int line = 1;
    for (size_t i = 0; i < pos; ++i) line += text[i] == '\n';
    throw InputError({source, line, ""}, what);
  };
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = u(i);
    if ((c >= 0x20 && c < 0x7F) || c == '\n' || c == '\r' || c == '\t' || c == '\f') {
      ++i;
      continue;
    }
    if (c < 0x20 || c == 0x7F) fail(i, ControlByteMessage(text, i));
    const size_t length = Utf8SequenceLength(text, i);
    if (length == 0) {
      char buf[120];
      std::snprintf(buf, sizeof buf,
                    "not UTF-8 text (invalid byte 0x%02X): save the file as UTF-8 text", c);
      fail(i, buf);
    }
    i += length;
  }
}

std::string ReadTextFile(const std::string& path) {
  std::string text = ReadFile(path);
  RequireUtf8Text(text, path);
  // A UTF-8 byte-order mark (spreadsheet exports) is not part of the content.
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  return text;
}

void MakeDirectories(const std::string& path) {
  if (path.empty()) throw InputError({"", 0, ""}, "a folder path is empty: it names nothing");
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw InputError({path, 0, ""}, "cannot create directory: " + ec.message());
}

bool IsSafeName(std::string_view name) {
  if (name.empty() || name.size() > 64 || name.front() == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace roadprof::io
