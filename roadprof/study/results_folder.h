#pragma once
// A results folder that is always one whole run. The study is
// written into a fresh hidden folder beside the target (".NAME.tmp.PID")
// and swapped in by rename at the end, so a killed or failing run leaves
// the target as it was, and a new run never mixes its files with an old
// one's. A lock (flock on ".NAME.lock" beside the target) refuses a second
// run into the same target while one is running.
//
// An existing target is replaced only if it is empty or holds the marker
// file .roadprof-results, which only roadprof writes (the first thing it
// writes into the temporary folder): `--out $HOME`, or `--out proj` on a
// project that happens to hold a table3.csv and a study.toml, must not
// delete anything. A results folder of a roadprof older than the marker
// (table3.csv or field_table.csv and study.toml, no marker) is refused too,
// with a message saying to remove it by hand: roadprof cannot tell it from
// a user's folder with those names, so it never deletes one. Temporary
// folders of killed runs are removed only when they hold the marker (or
// nothing). Everything inside a marked folder is replaced.
#include <string>

namespace roadprof::study {

// The marker file and the first line it holds ("roadprof results 1").
inline constexpr const char* kFolderMarker = ".roadprof-results";
inline constexpr int kResultsFormatVersion = 1;
// Writes the marker into `folder`, for `kind` ("results", "job"): its first
// line "roadprof KIND VERSION", then a line saying what replaces the folder.
void WriteFolderMarker(const std::string& folder, const std::string& kind);
// True if `folder` holds a marker of `kind` of this format version; a marker
// of a newer version is an InputError naming `field` (this roadprof cannot
// know what such a folder holds).
bool HasFolderMarker(const std::string& folder, const std::string& kind, const std::string& field);

class ResultsFolder {
 public:
  // Takes the lock, checks the target, removes temporary folders left by
  // killed runs, creates the temporary folder. Throws InputError naming
  // `field` (e.g. "--out") when the target cannot be used or is locked.
  ResultsFolder(std::string target, std::string field);
  // Without Commit(): removes the temporary folder; always releases the lock.
  ~ResultsFolder();
  ResultsFolder(const ResultsFolder&) = delete;
  ResultsFolder& operator=(const ResultsFolder&) = delete;

  // Where to write: the temporary folder.
  const std::string& path() const { return tmp_; }
  // Swaps the temporary folder in as the target (the old target, if any, is
  // removed afterwards).
  void Commit();

 private:
  std::string target_, field_, tmp_, lock_path_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

}  // namespace roadprof::study
