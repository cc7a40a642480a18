#include "roadprof/study/results_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "roadprof/common/error.h"

namespace fs = std::filesystem;

namespace roadprof::study {
namespace {

bool IsResultsFolder(const fs::path& p) {
  return (fs::exists(p / "table3.csv") || fs::exists(p / "field_table.csv")) &&
         fs::exists(p / "study.toml");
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
    if (fs::exists(fs::symlink_status(t))) {
      if (fs::is_symlink(fs::symlink_status(t)) || !fs::is_directory(t))
        fail("'" + target_ + "' exists and is not a folder");
      if (!fs::is_empty(t) && !IsResultsFolder(t))
        fail("'" + target_ +
             "' exists and is not a roadprof results folder (no table3.csv and study.toml); "
             "refusing to replace it: choose another folder or empty it");
    }
    // Temporary folders of runs that were killed (the lock says none is running).
    const std::string stale = "." + name + ".tmp.";
    for (const auto& e : fs::directory_iterator(parent))
      if (e.path().filename().string().rfind(stale, 0) == 0) fs::remove_all(e.path());
    tmp_ = (parent / (stale + std::to_string(::getpid()))).string();
    fs::create_directory(tmp_);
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
