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
// Every network the study trains is a training job (PlanTrainingJobs): one
// per distinct training set and network (paper_narx_*, default_*), the
// sensitivity row and each trainer-comparison variant. A job can run alone,
// in its own process (RunTrainingJob: a Slurm array task, a GNU parallel
// line), and a merge (ReproduceOptions::merge) then runs the study taking
// each trained network from the jobs folder instead of training it. A job's
// training is the same computation as in the single-process run (the same
// simulated runs, options and seeds; training is single-threaded), and a
// model file reads back bit-exactly, so the merged results are byte-identical
// to the single-process ones (timings.json aside).
//
// The test road is never part of training (StudyDefinition::Validate()), and
// estimation never reads the test run's road_* columns.
#include <string>
#include <vector>

#include "roadprof/nn/narx_trainer.h"
#include "roadprof/study/definition.h"
#include "roadprof/study/field_definition.h"
#include "roadprof/study/field_results.h"
#include "roadprof/study/results.h"

namespace roadprof::study {

struct ReproduceOptions {
  std::string out_dir = "results";  // created if missing
  bool progress = true;             // progress lines on stderr
  bool write_figures = true;
  int threads = 0;  // networks trained at once; 0: one per core; <= kMaxThreads
  static constexpr int kMaxThreads = 256;
  // Training jobs (RunTrainingJob, merge): the folder each job writes its
  // trained network into, one subfolder per job; empty: out_dir + ".jobs",
  // beside the results folder (which is replaced whole at the end, so it
  // cannot hold them).
  std::string jobs_dir;
  // Take every trained network from jobs_dir instead of training it;
  // refused before any output if a job's output is missing, was made from
  // another study definition (StudyIdentity), or holds a model that is not
  // the one the job wrote (its content hash) or not the job's network.
  bool merge = false;
  std::string JobsDir() const;  // jobs_dir, or its default
  void Validate() const;
};

// out_dir with `suffix` appended to its own name: ("results/", ".plan") ->
// "results.plan". InputError naming --out if out_dir does not name a folder
// by its own name (".", "..").
std::string BesideOut(const std::string& out_dir, const std::string& suffix);

// One network a study trains, runnable on its own.
struct TrainingJob {
  std::string name;         // [a-z0-9_]+: "default_1", "paper_narx_2_3", "compare_scg", ...
  std::string description;  // one line, e.g. "the default network on road2 (combinations 2, 3)"
};

// The study's training jobs, in the order Reproduce starts them. Reads the
// vehicle files (a missing sensitivity vehicle means no sensitivity job).
std::vector<TrainingJob> PlanTrainingJobs(const StudyDefinition& study);

// The identity a job records and a merge checks: "fnv1a64 " and 16 hex
// digits of FNV-1a 64 over StudyToToml(study) followed by the bytes of each
// vehicle file the study names (or "absent"), since a job trains on runs
// simulated with them.
std::string StudyIdentity(const StudyDefinition& study);

struct TrainingJobSummary {
  std::string name;
  std::string folder;            // JobsDir()/name: model.json, job.json, study.toml
  train::TrainSummary training;  // open loop (closed-loop fine-tuning, if any, in job.json)
  bool healthy = true;  // false: every restart collapsed (still written, as the study does)
  double train_time_s = 0;
};

// Simulates the roads the job needs and trains its network exactly as
// Reproduce does, and writes options.JobsDir()/NAME/ whole or not at all
// (built in a hidden temporary folder beside it and renamed; a killed job
// leaves only that hidden folder, removed by the job's next run). An
// existing output of the job is replaced if it is roadprof's (it holds the
// marker of results_folder.h, or only model.json, job.json and study.toml),
// else refused before the training. job.json records the content hash of
// model.json, which a merge checks. Throws InputError naming --only for a
// name that is not one of PlanTrainingJobs(study).
TrainingJobSummary RunTrainingJob(const StudyDefinition& study, const std::string& job,
                                  const ReproduceOptions& options);

// Runs the study and writes every output into options.out_dir: roads/,
// runs/, models/, estimates/ (CSV and JSON), table3.csv, table3.json,
// figures/ (PNG and SVG), report.md, study.toml, timings.json (the only
// file that differs between two runs). The folder appears whole at the end
// (results_folder.h): a failed or killed run leaves an existing one as it
// was; a second run into the same folder at the same time is refused.
// Returns the results.
StudyResult Reproduce(const StudyDefinition& study, const ReproduceOptions& options);

// The field study (field_definition.h, field_study.cc), with the same options.
// Writes into options.out_dir (whole at the end, results_folder.h):
// models/field.json, runs/, estimates/, field_table.csv, field_table.json,
// report.md, figures/, study.toml, timings.json.
FieldStudyResult RunFieldStudy(const FieldStudyDefinition& study, const ReproduceOptions& options);

}  // namespace roadprof::study
