#pragma once
// Running a study end to end (the paper's pipeline, honestly in closed loop):
//
//   for each road:        synthesise the ISO 8608 tracks (road module)
//                         and drive the vehicle over them (vehicle module);
//   for each combination: train a NARX network on the training roads' runs
//                         (each run its own sequence), estimate the test
//                         road's four profiles in closed loop from its seven
//                         accelerations alone, score against the truth after
//                         the start-up transient;
//   trainer comparison:   the chosen combination again with LM, BFGS, SCG.
//
// The test road is never part of training (StudyDefinition::Validate()), and
// estimation never reads the test run's road_* columns.
#include <string>

#include "roadprof/nn/narx_trainer.h"
#include "roadprof/study/definition.h"
#include "roadprof/study/results.h"

namespace roadprof::study {

struct ReproduceOptions {
  std::string out_dir = "results";  // created if missing
  bool progress = true;             // progress lines on stderr
  bool write_figures = true;
  int threads = 0;  // networks trained at once; 0: one per core; <= kMaxThreads
  static constexpr int kMaxThreads = 256;
  void Validate() const;
};

// The trainer options of a network spec (skip_s: start-up dropped per sequence).
nn::NarxOptions ToNarxOptions(const NetworkSpec& net, double skip_s);

// Runs the study and writes every output into options.out_dir: roads/,
// runs/, models/, estimates/ (CSV and JSON), table3.csv, table3.json,
// figures/ (PNG and SVG), report.md, study.toml, timings.json (the only
// file that differs between two runs). The folder appears whole at the end
// (results_folder.h): a failed or killed run leaves an existing one as it
// was; a second run into the same folder at the same time is refused.
// Returns the results.
StudyResult Reproduce(const StudyDefinition& study, const ReproduceOptions& options);

}  // namespace roadprof::study
