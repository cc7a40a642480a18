#pragma once
// Many runs, one survey: `roadprof estimate --data A.csv B.csv ... --out DIR`
// (or --data FOLDER, every *.csv in it). Each run is estimated on its own
// (independent tasks on --threads threads, each writing only its own files,
// so the outcome does not depend on scheduling) into
//   DIR/NAME.estimate.csv   the estimate
//   DIR/NAME.survey.csv     IRI and class per segment and track
//   DIR/NAME.geojson        the survey on a map (runs with a track)
//   DIR/NAME.survey.png     its figure (with a figure format: .png or .svg)
// NAME the run's file name without .csv. Then, in the order of the runs
// (the command line's, or a folder's sorted by name):
//   DIR/survey.csv          every run's survey, a first column `run`
//   DIR/survey.geojson      every run's map (when any run has a track)
//   DIR/failed.txt          the runs that failed and why (when any did)
// A run that fails (bad input, a survey that cannot be made) is reported
// and left out; the others are still written. The folder is written as a
// whole (study/results_folder.h): a new folder, or an existing empty one,
// or with --force one that roadprof wrote before (its .roadprof-results
// marker); a folder with anything else in it is refused, and nothing is
// deleted that roadprof did not write.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/field/survey.h"

namespace roadprof::study {

struct BatchRun {
  std::string data;           // the run file
  std::string name;           // its file name without .csv
  std::string estimate;       // paths inside the (temporary) output folder
  std::string estimate_name;  // "NAME.estimate.csv": what files written into the folder call it
  std::string survey;
  std::string geojson;
  std::string figure;  // "" without a figure format
};

// What estimating one run gave (its files already written).
struct BatchResult {
  std::vector<field::SurveySegment> segments;
  nlohmann::json map;  // the run's FeatureCollection, or null without a track
};

struct BatchSummary {
  int runs = 0;
  std::vector<std::string> failures;  // "NAME.csv: message", in run order
  std::string folder;                 // where it was written
  std::string BriefReport() const;
};

// The runs of --data: files as given, and every *.csv of a folder (sorted
// by name; not recursive). Throws InputError naming the folder for a folder
// with no run, and naming --data for two runs of the same name (their
// outputs would collide).
std::vector<std::string> ListRunFiles(const std::vector<std::string>& data);

// True when --data names more than one run or a folder, or --out ends in
// '/' (a folder for one run: a job given a list of runs that happens to
// hold one still writes a folder).
bool IsBatch(const std::vector<std::string>& data, const std::string& out);

// Refuses (InputError naming --out) an output folder that exists and is not
// empty, unless `force`; with `force`, ResultsFolder still refuses one
// without roadprof's marker. Called before any run is read.
void CheckOutputFolder(const std::string& folder, bool force);

// Estimates every run with `estimate` (which writes run.estimate,
// run.survey, run.figure when it is set and, when it returns a map,
// nothing else: the map is written here) on `threads` threads and writes
// the folder as above. figure_extension: ".png", ".svg" or "" (no figures).
BatchSummary RunBatch(const std::vector<std::string>& run_files, const std::string& out_folder,
                      bool force, int threads,
                      const std::function<BatchResult(const BatchRun&)>& estimate,
                      const std::vector<std::string>& comments,
                      const std::string& figure_extension = "");

}  // namespace roadprof::study
