#include "roadprof/study/survey_batch.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

#include "roadprof/common/error.h"
#include "roadprof/field/survey_map.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/study/parallel.h"
#include "roadprof/study/results_folder.h"

namespace fs = std::filesystem;

namespace roadprof::study {

bool IsBatch(const std::vector<std::string>& data, const std::string& out) {
  std::error_code ec;
  return data.size() > 1 || (data.size() == 1 && fs::is_directory(data[0], ec)) ||
         (!out.empty() && out.back() == '/');
}

std::vector<std::string> ListRunFiles(const std::vector<std::string>& data) {
  std::vector<std::string> files;
  for (const std::string& d : data) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) {
      files.push_back(d);
      continue;
    }
    std::vector<std::string> in;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const std::string name = e.path().filename().string();
      if (e.path().extension() == ".csv" && name[0] != '.' && e.is_regular_file(ec))
        in.push_back(e.path().string());
    }
    if (ec) throw InputError({d, 0, "--data"}, "cannot list the folder: " + ec.message());
    if (in.empty()) throw InputError({d, 0, "--data"}, "the folder holds no run (no *.csv file)");
    std::sort(in.begin(), in.end());
    files.insert(files.end(), in.begin(), in.end());
  }
  std::map<std::string, std::string> seen;
  for (const std::string& f : files) {
    const std::string name = fs::path(f).stem().string();
    if (!io::IsSafeName(name))
      throw InputError({f, 0, "--data"}, "a run's file name names its outputs, and '" + name +
                                             "' " + io::kSafeNameRule);
    if (name == "survey")
      throw InputError({f, 0, "--data"},
                       "a run named 'survey' would collide with the merged table");
    const auto [it, fresh] = seen.emplace(name, f);
    if (!fresh)
      throw InputError({f, 0, "--data"}, "two runs named '" + name + "' (" + it->second + " and " +
                                             f + "): their outputs would collide");
  }
  return files;
}

void CheckOutputFolder(const std::string& folder, bool force) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(folder, ec))) return;
  if (!fs::is_directory(folder, ec))
    throw InputError({"", 0, "--out"}, "'" + folder + "' exists and is not a folder");
  if (fs::is_empty(folder, ec) || force) return;
  throw InputError({"", 0, "--out"},
                   "'" + folder +
                       "' is not empty: choose a new folder, or --force to replace a folder "
                       "roadprof wrote (one holding its " +
                       kFolderMarker + " marker; nothing else is ever deleted)");
}

std::string BatchSummary::BriefReport() const {
  return std::to_string(runs - static_cast<int>(failures.size())) + " of " + std::to_string(runs) +
         " runs estimated -> " + folder +
         (failures.empty() ? "" : " (" + std::to_string(failures.size()) + " failed: failed.txt)");
}

BatchSummary RunBatch(const std::vector<std::string>& run_files, const std::string& out_folder,
                      bool force, int threads,
                      const std::function<BatchResult(const BatchRun&)>& estimate,
                      const std::vector<std::string>& comments,
                      const std::string& figure_extension) {
  ROADPROF_CHECK(
      figure_extension.empty() || figure_extension == ".png" || figure_extension == ".svg",
      "a figure is .png or .svg");
  CheckOutputFolder(out_folder, force);
  ResultsFolder folder(out_folder, "--out");
  const size_t n = run_files.size();
  std::vector<BatchRun> runs(n);
  std::vector<BatchResult> results(n);
  std::vector<std::string> errors(n);
  // An error that names no file is the command's (a flag), not a run's:
  // the whole batch stops on it, as a single run would.
  std::vector<std::optional<InputError>> fatal(n);
  std::vector<std::function<void()>> tasks;
  for (size_t i = 0; i < n; ++i) {
    BatchRun& r = runs[i];
    r.data = run_files[i];
    r.name = fs::path(r.data).stem().string();
    r.estimate = folder.path() + "/" + r.name + ".estimate.csv";
    r.estimate_name = r.name + ".estimate.csv";
    r.survey = folder.path() + "/" + r.name + ".survey.csv";
    r.geojson = folder.path() + "/" + r.name + ".geojson";
    if (!figure_extension.empty())
      r.figure = folder.path() + "/" + r.name + ".survey" + figure_extension;
    tasks.push_back([&, i] {
      try {
        results[i] = estimate(runs[i]);
        if (!results[i].map.is_null()) field::WriteGeoJson(runs[i].geojson, results[i].map);
      } catch (const InputError& e) {
        if (e.where().file.empty())
          fatal[i] = e;
        else
          errors[i] = e.what();
      } catch (const ComputationError& e) {
        errors[i] = e.what();
      }
    });
  }
  RunParallel(tasks, std::max(1, threads));
  for (const auto& f : fatal)
    if (f) throw *f;
  BatchSummary s;
  s.runs = static_cast<int>(n);
  s.folder = out_folder;
  std::vector<field::RunSurvey> surveys;
  std::vector<nlohmann::json> maps;
  std::string failed;
  for (size_t i = 0; i < n; ++i) {
    if (!errors[i].empty()) {
      s.failures.push_back(runs[i].data + ": " + errors[i]);
      failed += runs[i].data + "\t" + errors[i] + "\n";
      continue;
    }
    surveys.push_back({runs[i].name, results[i].segments});
    if (!results[i].map.is_null()) maps.push_back(results[i].map);
  }
  std::vector<std::string> c = comments;
  c.push_back(std::to_string(surveys.size()) + " of " + std::to_string(n) + " runs" +
              (s.failures.empty() ? "" : "; the failed ones are listed in failed.txt"));
  field::WriteMergedSurveyCsv(folder.path() + "/survey.csv", surveys, c);
  if (!maps.empty())
    field::WriteGeoJson(folder.path() + "/survey.geojson", field::MergeGeoJson(maps));
  if (!failed.empty()) io::WriteFileAtomic(folder.path() + "/failed.txt", failed);
  folder.Commit();
  return s;
}

}  // namespace roadprof::study
