#pragma once
// A results folder that is always one whole run (issue 9.8). The study is
// written into a fresh hidden folder beside the target (".NAME.tmp.PID")
// and swapped in by rename at the end, so a killed or failing run leaves
// the target as it was, and a new run never mixes its files with an old
// one's. A lock (flock on ".NAME.lock" beside the target) refuses a second
// run into the same target while one is running.
//
// An existing target is replaced only if it is empty or is a roadprof
// results folder (holds table3.csv and study.toml): `--out $HOME` must not
// delete a home folder.
#include <string>

namespace roadprof::study {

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
