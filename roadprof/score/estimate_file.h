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
//    over, copied from the run file when it has one;
//  - "estimated: tracks=left,right|mean; rear=own|tied (...)": what the
//    run's sensor set could tell apart (EstimatedTracks), written by the
//    estimators on a sensor set. Absent: all four wheels (the seven
//    channels). `evaluate` scores what is estimated (ScoredTracks).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/vehicle/sensors.h"

namespace roadprof::score {

// What a sensor set lets an estimator tell apart (docs/sensors.md).
struct EstimatedTracks {
  // False: one body point, nothing across the vehicle: the mean of the left
  // and right tracks, written under both wheels of each axle.
  bool left_right = true;
  // False: no channel on either axle: the rear wheels' estimate is the
  // front's track a wheelbase later, nothing of its own.
  bool rear_own = true;
  bool operator==(const EstimatedTracks&) const = default;
};
EstimatedTracks EstimatedBy(const vehicle::SensorSet& sensors);
// The field's comment line, and its reader (nullopt: not that field; an
// InputError naming `where` for a line that starts like it and does not parse).
std::string EstimatedComment(const EstimatedTracks& tracks);
std::optional<EstimatedTracks> ParseEstimatedComment(const std::string& comment,
                                                     const std::string& where);

// The truth and the wheels an estimate of `tracks` is scored on: the rear
// wheels only when they are estimated on their own (tied, they roll over the
// front's tracks a wheelbase later and would score the same road twice);
// against the mean of the true left and right tracks when only the mean is
// estimated. wheels: column indices into the four (kRoadChannels order).
struct ScoredTracks {
  std::vector<int> wheels;
  Mat truth_m;  // [n x 4], the truth as scored
};
ScoredTracks ScoredTracksOf(const Mat& truth_m, const EstimatedTracks& tracks);

struct EstimateFile {
  Vec t_s;                                     // [n] (read: empty if the file has no t_s)
  Vec x_m;                                     // [n] or empty
  std::vector<std::string> channels;           // output column names (road_fl..road_rr)
  Mat road_m;                                  // [n x channels]
  std::vector<std::string> comments;           // what made it (without '#'), fields excluded
  std::optional<RunIdentity> run;              // of the accelerations it came from
  bool open_loop = false;                      // the "feedback: truth" field (see above)
  std::optional<RoadIdentity> road{};          // of the road under the run, if the run file said
  std::optional<EstimatedTracks> estimated{};  // the "estimated:" field; absent: all four wheels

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

// The estimate file written row by row (a long run streamed through an
// estimator): the rows go to a temporary beside the target as they come
// (the header's run identity and summary are known only at the end);
// Commit writes the header and then the rows through the atomic writer
// (io::AtomicFile, inside the command's OutputSet), so the file appears
// whole or not at all and its bytes are WriteEstimateFile's. Destroyed
// without Commit, it leaves nothing behind.
class EstimateFileStream {
 public:
  // `channels`: the road columns; with_x: an x_m column.
  EstimateFileStream(const std::string& path, bool with_x, std::vector<std::string> channels);
  ~EstimateFileStream();
  EstimateFileStream(const EstimateFileStream&) = delete;
  EstimateFileStream& operator=(const EstimateFileStream&) = delete;
  // One row: t_s, x_m (ignored without an x_m column), channels.size() values.
  void Row(double t_s, double x_m, const double* road);
  long rows() const { return rows_; }
  // `meta`'s comments and fields (its columns are not read) as the header.
  void Commit(const EstimateFile& meta);

 private:
  void Flush();
  std::string path_, spool_path_;
  std::vector<std::string> names_;
  bool with_x_;
  std::string chunk_;
  std::vector<double> row_;
  long rows_ = 0;
  int fd_ = -1;
  struct Guard;
  std::unique_ptr<Guard> guard_;
};

// Reads an estimate file: the road_fl..road_rr columns are required (an
// InputError names the file, header line and column), and x_m when
// require_x_m; t_s and x_m are read when present.
EstimateFile ReadEstimateFile(const std::string& path, bool require_x_m = false);

}  // namespace roadprof::score
