#include "roadprof/study/results_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"

namespace fs = std::filesystem;

namespace roadprof::study {
namespace {

// What results folders of roadprof before the marker held (to say why one
// is refused; never a reason to delete it).
bool LooksLikeOldResults(const fs::path& p) {
  return (fs::exists(p / "table3.csv") || fs::exists(p / "field_table.csv")) &&
         fs::exists(p / "study.toml");
}

// The marker's first line, "roadprof KIND VERSION", without the version.
std::string MarkerPrefix(const std::string& kind) { return "roadprof " + kind + " "; }

// Why `target` cannot be replaced, or "" if it can (absent, empty, marked).
std::string WhyNotReplaceable(const fs::path& t, const std::string& shown,
                              const std::string& field) {
  if (!fs::exists(fs::symlink_status(t))) return "";
  if (fs::is_symlink(fs::symlink_status(t)) || !fs::is_directory(t))
    return "'" + shown + "' exists and is not a folder";
  if (fs::is_empty(t) || HasFolderMarker(t.string(), "results", field)) return "";
  const std::string what =
      LooksLikeOldResults(t)
          ? "holds a table3.csv (or field_table.csv) and a study.toml but no " +
                std::string(kFolderMarker) +
                " marker: it may be the results of a roadprof older than the marker, or "
                "anything else with those names, and roadprof deletes only folders it marked; "
                "if it is old results, remove it yourself (rm -r " +
                shown + ") or"
          : "exists and is not a roadprof results folder (no " + std::string(kFolderMarker) +
                " marker); refusing to replace it:";
  return "'" + shown + "' " + what + " choose another folder";
}

// A temporary folder of a killed run: roadprof's own if marked, or if all it
// holds are files of the atomic writer's temporary naming (empty, or killed
// while its marker was being written: nothing of anyone else's in it).
bool IsOwnTemporary(const fs::path& p, const std::string& field) {
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(p, ec)) || !fs::is_directory(p, ec)) return false;
  if (HasFolderMarker(p.string(), "results", field)) return true;
  for (const auto& e : fs::directory_iterator(p, ec))
    if (!io::IsTemporaryName(e.path().filename().string()) || !e.is_regular_file(ec)) return false;
  return !ec;
}

// Takes the exclusive lock of `lock_path` (created if absent) and returns
// its descriptor; retries if the lock file was replaced between open and
// flock (a finishing run unlinks it while holding the lock).
int AcquireLock(const std::string& lock_path, const std::string& target, const std::string& field) {
  auto fail = [&](const std::string& why) { throw InputError({"", 0, field}, why); };
  int lock_fd = -1;
  for (int attempt = 0; attempt < 100 && lock_fd < 0; ++attempt) {
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) fail("cannot create the lock file " + lock_path + ": " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(fd);
      if (e == EWOULDBLOCK)
        fail("'" + target + "' is being written by another roadprof reproduce (it holds " +
             lock_path + "); wait for it to finish or choose another folder");
      fail("cannot lock " + lock_path + ": " + std::strerror(e));
    }
    struct stat a {
    }, b{};
    if (::fstat(fd, &a) == 0 && ::stat(lock_path.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
        a.st_dev == b.st_dev)
      lock_fd = fd;
    else
      ::close(fd);
  }
  if (lock_fd < 0) fail("cannot lock " + lock_path);
  return lock_fd;
}

}  // namespace

void WriteFolderMarker(const std::string& folder, const std::string& kind) {
  io::WriteFileAtomic(folder + "/" + kFolderMarker,
                      MarkerPrefix(kind) + std::to_string(kResultsFormatVersion) +
                          "\nWritten by roadprof. A later run writing into this folder replaces "
                          "it whole, everything in it included.\n");
}

bool HasFolderMarker(const std::string& folder, const std::string& kind, const std::string& field) {
  const fs::path p = fs::path(folder) / kFolderMarker;
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(p, ec))) return false;
  std::string first;
  {
    std::ifstream in(p);
    std::getline(in, first);
  }
  const std::string prefix = MarkerPrefix(kind);
  if (first.rfind(prefix, 0) != 0) return false;
  const std::string version = first.substr(prefix.size());
  if (version == std::to_string(kResultsFormatVersion)) return true;
  throw InputError({"", 0, field},
                   "'" + folder + "' was written by another roadprof (" + kFolderMarker + " says " +
                       QuoteForMessage(SanitizeForMessage(first, 60)) + "; this roadprof writes " +
                       prefix + std::to_string(kResultsFormatVersion) +
                       "): refusing to replace it; choose another folder");
}

ResultsFolder::ResultsFolder(std::string target, std::string field)
    : target_(std::move(target)), field_(std::move(field)) {
  auto fail = [&](const std::string& why) { throw InputError({"", 0, field_}, why); };
  if (target_.empty()) fail("must name a folder");
  fs::path t = fs::path(target_).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();  // "out/" -> "out"
  const std::string name = t.filename().string();
  if (name.empty() || name == "." || name == "..")
    fail("'" + target_ + "' must name a folder by its own name (not . or ..)");
  const fs::path parent = t.has_parent_path() ? t.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) fail("cannot create the folder " + parent.string() + ": " + ec.message());
  lock_path_ = (parent / ("." + name + ".lock")).string();
  lock_fd_ = AcquireLock(lock_path_, target_, field_);
  target_ = t.string();
  try {
    if (const std::string why = WhyNotReplaceable(t, target_, field_); !why.empty()) fail(why);
    // Temporary folders of runs that were killed (the lock says none is running).
    const std::string stale = "." + name + ".tmp.";
    for (const auto& e : fs::directory_iterator(parent))
      if (e.path().filename().string().rfind(stale, 0) == 0 && IsOwnTemporary(e.path(), field_))
        fs::remove_all(e.path());
    tmp_ = (parent / (stale + std::to_string(::getpid()))).string();
    fs::create_directory(tmp_);
    WriteFolderMarker(tmp_, "results");
  } catch (const fs::filesystem_error& e) {
    ::unlink(lock_path_.c_str());
    ::close(lock_fd_);
    throw InputError({"", 0, field_},
                     std::string("cannot prepare the results folder: ") + e.what());
  } catch (...) {
    ::unlink(lock_path_.c_str());
    ::close(lock_fd_);
    throw;
  }
}

ResultsFolder::~ResultsFolder() {
  std::error_code ec;
  if (!committed_ && !tmp_.empty()) fs::remove_all(tmp_, ec);
  if (lock_fd_ >= 0) {
    ::unlink(lock_path_.c_str());  // while still holding the lock (see the constructor)
    ::close(lock_fd_);
  }
}

void ResultsFolder::Commit() {
  std::error_code ec;
  // Checked again: the lock keeps other roadprof runs out, not the user.
  if (const std::string why = WhyNotReplaceable(target_, target_, field_); !why.empty())
    throw InputError({"", 0, field_}, why + "; nothing written");
  if (fs::exists(fs::symlink_status(target_, ec))) {
    // Atomic swap where the file system allows it, else two renames.
    if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      const std::string old = tmp_ + ".old";
      fs::rename(target_, old);
      fs::rename(tmp_, target_);
      fs::remove_all(old, ec);
    } else {
      fs::remove_all(tmp_, ec);  // now the old target
    }
  } else {
    fs::rename(tmp_, target_);
  }
  committed_ = true;
}

}  // namespace roadprof::study
