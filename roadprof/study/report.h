#pragma once
// Writing a study's results: table3.csv / table3.json (the paper's Table 3
// per combination and wheel, with the paper's values alongside), figures,
// and report.md that embeds them and says where roadprof beats or misses
// the paper. table3.csv holds no timings, so two runs of the same study
// give identical files.
#include <string>

#include "roadprof/study/results.h"

namespace roadprof::study {

std::string Table3Csv(const StudyResult& result);
void WriteTable3(const StudyResult& result, const std::string& out_dir);
void WriteReport(const StudyResult& result, const std::string& out_dir);
// timings.json: wall-clock times of the run (kept out of the other files so
// that two runs of one study give identical results).
void WriteTimings(const StudyResult& result, const std::string& out_dir);

}  // namespace roadprof::study
