#include "roadprof/io/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>
#include <set>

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

// ---- Temporaries -----------------------------------------------------------
constexpr std::string_view kTempPrefix = ".roadprof-tmp-";
constexpr size_t kRandomChars = 12;
constexpr std::string_view kAlphabet = "abcdefghijklmnopqrstuvwxyz0123456789";

std::string RandomChars() {
  unsigned char bytes[kRandomChars];
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  if (got < sizeof bytes) {  // no getrandom (old kernel, seccomp): still unpredictable enough
    std::random_device rd;
    for (auto& b : bytes) b = static_cast<unsigned char>(rd());
  }
  std::string s;
  for (unsigned char b : bytes) s += kAlphabet[b % kAlphabet.size()];
  return s;
}

// Removes the orphaned temporaries in `dir` (once per folder and process):
// regular files of this user, of roadprof's naming, older than
// kOrphanTemporaryAge_s. Best effort: a folder that cannot be listed is skipped.
void CleanOrphans(const std::string& dir) {
  static std::mutex mutex;
  static std::set<std::string> cleaned;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (!cleaned.insert(dir).second) return;
  }
  DIR* d = ::opendir(dir.empty() ? "." : dir.c_str());
  if (d == nullptr) return;
  const int dfd = ::dirfd(d);
  const time_t now = ::time(nullptr);
  while (const dirent* e = ::readdir(d)) {
    if (!IsTemporaryName(e->d_name)) continue;
    struct stat st {};
    if (::fstatat(dfd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0) continue;
    if (!S_ISREG(st.st_mode) || st.st_uid != ::geteuid()) continue;
    if (static_cast<double>(now - st.st_mtime) <= kOrphanTemporaryAge_s) continue;
    ::unlinkat(dfd, e->d_name, 0);
  }
  ::closedir(d);
}

// Creates a fresh temporary beside `target_path`; returns its descriptor and
// sets *tmp_path and *slot. O_EXCL | O_NOFOLLOW: an existing name (a planted
// file or link) fails the open and another random name is tried. Each name is
// registered for signal cleanup before the file exists: a signal may be
// delivered to any thread (OpenBLAS starts its own at load), so holding the
// signals in this thread alone left a window in which a SIGTERM, taken by
// another thread, found the new file not yet registered.
int CreateTemp(const std::string& target_path, const std::string& path_for_messages,
               std::string* tmp_path, int* slot) {
  const std::string dir = ParentOf(target_path);
  CleanOrphans(dir);
  std::string base = target_path.substr(dir.size());
  // Room for the prefix and random part within NAME_MAX (255).
  if (base.size() > 200) base.resize(200);
  int err = 0;
  for (int attempt = 0; attempt < 100; ++attempt) {
    *tmp_path = dir + std::string(kTempPrefix) + RandomChars() + "-" + base;
    *slot = RegisterTemp(*tmp_path);
    const int fd =
        ::open(tmp_path->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    err = errno;
    UnregisterTemp(*slot);
    *slot = -1;
    if (err != EEXIST) break;
  }
  throw InputError({path_for_messages, 0, ""},
                   std::string("cannot open for writing: ") + std::strerror(err));
}

bool WriteAll(int fd, const char* data, size_t size, int* error) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      *error = n < 0 ? errno : EIO;
      return false;
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

void WriteStdout(const std::string& data, const std::string& path_for_messages) {
  if (std::fwrite(data.data(), 1, data.size(), stdout) != data.size() || std::fflush(stdout) != 0)
    throw InputError({path_for_messages, 0, ""},
                     std::string("cannot write to standard output: ") + std::strerror(errno));
}

void RenameIntoPlace(const std::string& tmp_path, const OutputTarget& target,
                     const std::string& path_for_messages) {
  CopyMode(target.path, tmp_path);
  std::error_code ec;
  std::filesystem::rename(tmp_path, target.path, ec);
  if (ec) throw InputError({path_for_messages, 0, ""}, "cannot rename into place: " + ec.message());
}

thread_local OutputSet* g_current_set = nullptr;

}  // namespace

bool IsTemporaryName(std::string_view name) {
  if (name.size() < kTempPrefix.size() + kRandomChars + 1 ||
      name.substr(0, kTempPrefix.size()) != kTempPrefix)
    return false;
  const std::string_view random = name.substr(kTempPrefix.size(), kRandomChars);
  return random.find_first_not_of(kAlphabet) == std::string_view::npos &&
         name[kTempPrefix.size() + kRandomChars] == '-';
}

FdStreamBuf::int_type FdStreamBuf::overflow(int_type c) {
  if (!Drain()) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

int FdStreamBuf::sync() { return Drain() ? 0 : -1; }

bool FdStreamBuf::Drain() {
  const size_t n = static_cast<size_t>(pptr() - pbase());
  setp(buffer_, buffer_ + sizeof buffer_);
  if (error_ != 0) return false;
  if (n == 0) return true;
  if (fd_ < 0) {
    error_ = EBADF;
    return false;
  }
  return WriteAll(fd_, buffer_, n, &error_);
}

std::string MakeTempFileBeside(const std::string& target_path,
                               const std::string& path_for_messages) {
  std::string tmp;
  int slot = -1;
  ::close(CreateTemp(target_path, path_for_messages, &tmp, &slot));
  UnregisterTemp(slot);  // the caller's TempFileGuard takes it over
  return tmp;
}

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
  fd_ = CreateTemp(target_.path, path_, &tmp_path_, &slot_);
  file_buf_.reset(fd_);
  out_ = &file_;
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !target_.to_stdout) ::unlink(tmp_path_.c_str());
  if (!committed_) UnregisterTemp(slot_);
}

void CommitTempFile(const std::string& tmp_path, const OutputTarget& target,
                    const std::string& path_for_messages) {
  if (OutputSet* set = OutputSet::Claiming(target)) {
    if (target.to_stdout) {
      set->StageStdout(ReadFile(tmp_path));
      std::remove(tmp_path.c_str());
    } else {
      set->StageFile(target, tmp_path, RegisterTemp(tmp_path));
    }
    return;
  }
  if (target.to_stdout) {
    WriteStdout(ReadFile(tmp_path), path_for_messages);
    std::remove(tmp_path.c_str());
    return;
  }
  RenameIntoPlace(tmp_path, target, path_for_messages);
}

void AtomicFile::Commit() {
  OutputSet* set = OutputSet::Claiming(target_);
  if (target_.to_stdout) {
    if (set != nullptr)
      set->StageStdout(buffer_.str());
    else
      WriteStdout(buffer_.str(), path_);
    committed_ = true;
    return;
  }
  file_.flush();
  const int err = file_buf_.error();
  const int fd = fd_;
  fd_ = -1;
  const bool closed = ::close(fd) == 0;
  if (!file_ || err != 0 || !closed)
    throw InputError({path_, 0, ""},
                     std::string("write failed: ") + std::strerror(err != 0 ? err : errno));
  if (set != nullptr) {
    set->StageFile(target_, tmp_path_, slot_);
  } else {
    RenameIntoPlace(tmp_path_, target_, path_);
    UnregisterTemp(slot_);
  }
  committed_ = true;
}

// ---- OutputSet ---------------------------------------------------------------

namespace {

bool HasControlCharacter(std::string_view s) {
  return std::any_of(s.begin(), s.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 || u == 0x7F;
  });
}

// The same file for two resolved targets: the same canonical path (links in
// the folders and ".." resolved), or, for files that exist, the same inode
// (hard links).
std::string CanonicalKey(const OutputTarget& t) {
  if (t.to_stdout) return "-";
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(t.path, ec);
  if (ec) return t.path;
  const std::filesystem::path canon = std::filesystem::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal().string() : canon.string();
}

bool SameInode(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

// The folder a new or replaced file goes into: it must exist, be a folder
// and be writable (a temporary is created there and renamed).
void RequireWritableFolder(const std::string& option, const std::string& path,
                           const OutputTarget& t) {
  const std::string parent = ParentOf(t.path);
  const std::string dir = parent.empty() ? "." : parent;
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0)
    throw InputError({path, 0, option}, "the folder " + SanitizeForMessage(dir) +
                                            " does not exist (" + std::strerror(errno) +
                                            "); roadprof does not create it");
  if (!S_ISDIR(st.st_mode))
    throw InputError({path, 0, option}, SanitizeForMessage(dir) + " is not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw InputError({path, 0, option}, "the folder " + SanitizeForMessage(dir) +
                                            " cannot be written: " + std::strerror(errno));
}

}  // namespace

OutputSet::OutputSet(std::vector<Output> outputs) {
  for (Output& o : outputs) {
    if (o.path.empty()) continue;
    if (HasControlCharacter(o.path))
      throw InputError({"", 0, o.option},
                       "the path " + QuoteForMessage(o.path) +
                           " has a control character (a line break, tab or escape): it would be "
                           "written into files and messages; rename the file");
    OutputTarget t;
    try {
      t = ResolveOutput(o.path);
    } catch (const InputError& e) {
      throw InputError({o.path, 0, o.option}, e.bare_message());
    }
    if (!t.to_stdout) RequireWritableFolder(o.option, o.path, t);
    Declared d{o.option, o.path, t, CanonicalKey(t)};
    for (const Declared& other : declared_) {
      const bool same = other.key == d.key || (!t.to_stdout && !other.target.to_stdout &&
                                               SameInode(other.target.path, t.path));
      if (!same) continue;
      throw InputError({"", 0, ""},
                       t.to_stdout
                           ? other.option + " and " + o.option +
                                 " both name standard output: at most one output can go there; "
                                 "give the other a file"
                           : other.option + " and " + o.option + " name the same file " +
                                 QuoteForMessage(o.path) +
                                 ": one would overwrite the other; give each its own file");
    }
    declared_.push_back(std::move(d));
  }
  previous_ = g_current_set;
  g_current_set = this;
}

OutputSet::~OutputSet() {
  if (!committed_) RemoveStaged();
  g_current_set = previous_;
}

void OutputSet::RemoveStaged() {
  for (const Staged& s : staged_) {
    ::unlink(s.tmp_path.c_str());
    UnregisterTemp(s.slot);
  }
  staged_.clear();
}

const OutputSet::Declared* OutputSet::Find(const OutputTarget& target) const {
  const std::string key = CanonicalKey(target);
  for (const Declared& d : declared_)
    if (d.key == key) return &d;
  return nullptr;
}

OutputSet* OutputSet::Claiming(const OutputTarget& target) {
  for (OutputSet* set = g_current_set; set != nullptr; set = set->previous_)
    if (set->Find(target) != nullptr) return set;
  return nullptr;
}

void OutputSet::StageFile(const OutputTarget& target, std::string tmp_path, int slot) {
  const Declared* d = Find(target);
  ROADPROF_CHECK(d != nullptr, "an output staged in a set that does not declare it");
  // A second write of the same output replaces the first.
  for (Staged& s : staged_)
    if (s.target.path == target.path) {
      ::unlink(s.tmp_path.c_str());
      UnregisterTemp(s.slot);
      s.tmp_path = std::move(tmp_path);
      s.slot = slot;
      return;
    }
  staged_.push_back({target, d->path, std::move(tmp_path), slot});
}

void OutputSet::StageStdout(std::string data) {
  stdout_data_ = std::move(data);
  has_stdout_data_ = true;
}

void OutputSet::Commit() {
  ROADPROF_CHECK(!committed_, "an output set committed twice");
  if (has_stdout_data_) {
    std::string option = "-";
    for (const Declared& d : declared_)
      if (d.target.to_stdout) option = d.option;
    WriteStdout(stdout_data_, option);
  }
  // Renames cannot fail for a checked, writable folder short of the disk
  // going away; should one fail, the ones before it stay done.
  for (Staged& s : staged_) {
    RenameIntoPlace(s.tmp_path, s.target, s.path);
    UnregisterTemp(s.slot);
    s.slot = -1;
  }
  staged_.clear();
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
