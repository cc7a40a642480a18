#pragma once
// The field study's outputs: model, test runs, robustness table (CSV, JSON),
// report.md with the field targets, figures (IRI per segment,
// profile traces), study.toml, timings.json.
#include <string>
#include <vector>

#include "roadprof/field/field_model.h"
#include "roadprof/study/field_results.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::study {

// Writes every file into `dir` (the results folder's temporary path).
void WriteFieldResults(const FieldStudyResult& r, const field::FieldModel& model,
                       const std::vector<std::string>& run_names,
                       const std::vector<vehicle::Run>& test_runs, const std::string& dir,
                       bool figures);

// The robustness table as CSV text (one row per test row and estimator).
std::string FieldTableCsv(const FieldStudyResult& r);

}  // namespace roadprof::study
