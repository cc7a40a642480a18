#pragma once
// The estimate file (DESIGN.md, "Files"): t_s,x_m,road_fl..road_rr (x_m
// when the run had it), '#' comment lines first: what made it, then the
// fields below, the last line the run's identity (run_identity.h) so that
// `evaluate` scores it against its own truth only. Written by every
// estimator (`estimate` and the studies) through this one writer, read by
// `evaluate` through this one reader.
//
// Fields (comment lines of their own):
//  - "feedback: truth ..." for an open-loop diagnostic (the TRUE road_*
//    columns fed back: not an estimate from accelerations alone). Absent:
//    closed loop (own estimates fed back, or no feedback). Files written
//    before this field are read as closed loop unless they carry the old
//    "OPEN LOOP DIAGNOSTIC" comment of `roadprof estimate --open-loop`;
//  - "run identity: ..." (run_identity.h);
//  - "road identity: ..." (run_identity.h): the road the run was driven
//    over, copied from the run file when it has one.
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/score/run_identity.h"

namespace roadprof::score {

struct EstimateFile {
  Vec t_s;                             // [n] (read: empty if the file has no t_s)
  Vec x_m;                             // [n] or empty
  std::vector<std::string> channels;   // output column names (road_fl..road_rr)
  Mat road_m;                          // [n x channels]
  std::vector<std::string> comments;   // what made it (without '#'), fields excluded
  std::optional<RunIdentity> run;      // of the accelerations it came from
  bool open_loop = false;              // the "feedback: truth" field (see above)
  std::optional<RoadIdentity> road{};  // of the road under the run, if the run file said

  // Filled by the reader, for messages that name a file line (default
  // initialised, so that writers may leave them out).
  std::string source{};
  std::vector<int> line_of_row{};  // 1-based file line of each row
  int header_line = 0;
  bool run_identity_malformed = false;   // a run identity line that did not parse
  bool road_identity_malformed = false;  // a road identity line that did not parse
  int LineOf(int row) const;
};

// The comment line of the open-loop field.
extern const char kOpenLoopField[];

// Atomic; refuses non-finite values (io::WriteCsv).
void WriteEstimateFile(const std::string& path, const EstimateFile& file);

// Reads an estimate file: the road_fl..road_rr columns are required (an
// InputError names the file, header line and column), and x_m when
// require_x_m; t_s and x_m are read when present.
EstimateFile ReadEstimateFile(const std::string& path, bool require_x_m = false);

}  // namespace roadprof::score
