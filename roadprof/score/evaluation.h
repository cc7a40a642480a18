#pragma once
// Scoring an estimate file against a truth file (`roadprof evaluate`): the
// true heights under the four wheels at the estimate's rows, from the run
// file the estimate came from or from a road file.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/io/csv.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/score/metrics.h"

namespace roadprof::score {

struct Truth {
  Mat road_m;                         // [n x 4] fl, fr, rl, rr at the estimate's rows
  std::vector<std::string> warnings;  // what could not be checked (for stderr)
};

// The truth under the estimate's rows. `truth_path` is either
//  - a run file (road_fl..road_rr on the same rows): it must have the
//    estimate's rows, t_s and x_m, and the accelerations of the estimate's
//    run identity (refused otherwise; a warning if it cannot be checked), or
//  - a road file (x_m,left_m,right_m): the tracks interpolated at x for the
//    front wheels and at x - wheelbase_m for the rear ones.
// The estimate must have x_m for a road file.
Truth TruthAt(const std::string& truth_path, const EstimateFile& estimate, double wheelbase_m);

// The truth from a run table in memory (a run file's, or the Python
// module's columns): the run check of TruthAt, naming `table.source`.
Truth TruthFromRunTable(const io::CsvTable& table, const EstimateFile& estimate);

// The metrics file (`evaluate --json`, format "roadprof.metrics" version
// 1): the files scored, the band, the skipped transient, the spacing, the
// scores of each wheel and their means.
// With `estimated` (the estimate's field), the wheels scored are those it
// estimates (ScoredTracks) and "estimated" says so.
nlohmann::json MetricsJson(const std::string& truth_path, const std::string& estimate_path,
                           const ScoreOptions& options, double skip_m, const WheelScores& scores,
                           const std::optional<EstimatedTracks>& estimated = std::nullopt);

}  // namespace roadprof::score
