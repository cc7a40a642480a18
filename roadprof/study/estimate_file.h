#pragma once
// The estimate file (DESIGN.md, "Files"): t_s,x_m,road_fl..road_rr (x_m
// when the run had it), '#' comment lines first, the last one the run's
// identity (run_identity.h) so that `evaluate` scores it against its own
// truth only. Written by every estimator (`estimate` and the studies)
// through this one writer.
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/study/run_identity.h"

namespace roadprof::study {

struct EstimateFile {
  Vec t_s;                            // [n]
  Vec x_m;                            // [n] or empty
  std::vector<std::string> channels;  // output column names (road_fl..road_rr)
  Mat road_m;                         // [n x channels]
  std::vector<std::string> comments;  // what made it (without '#')
  RunIdentity run;                    // of the accelerations it came from
};

// Atomic; refuses non-finite values (io::WriteCsv).
void WriteEstimateFile(const std::string& path, const EstimateFile& file);

}  // namespace roadprof::study
