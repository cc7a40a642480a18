#pragma once
// A run file read in blocks of rows (io::CsvStream): what an estimator that
// works through a long run in order needs, with memory bounded by the block
// and no limit on the file's size (io::kMaxInputFileBytes is the whole
// readers' bound, since they hold the file and its table).
//
// The checks are the run reader's (RunFromCsvTable): the columns on
// opening (t_s, the seven acc_* unless `accelerations` is false, road_* all
// four or none, lat_deg and lon_deg both or neither), then per row t_s
// evenly spaced, speed_m_per_s > 0, x_m following the speed
// (RequireDistanceFollowsSpeed), the track's ranges and jumps (gps.h), with
// the same messages (file, line, column). A file with one fault is reported
// as the whole reader reports it; a file with several may be reported at
// another one (the first in the file's order, where the whole reader checks
// column by column).
//
// The sample rate. The whole reader's rate is (n - 1) / (t_last - t_0) and
// its spacing check compares each step with that mean: opening counts the
// rows and reads the last one (one pass through the file without parsing,
// about 1 GB/s), so the rate is known before the first block and is the
// whole reader's to the bit. A step that is not within a third of the
// tolerance of the mean sends the check to the whole reader's own
// (io::RequireUniformSpacing over the t_s column, read once more: 12 bytes
// a row), which either names the line as it does or accepts the file.
//
// Positions. A block's lat_deg, lon_deg are the file's values, checked;
// held fixes are not interpolated here (that needs the next fix, maybe in
// the next block: vehicle::HeldTrackStream does it row by row), and a run
// with neither x_m nor a speed gets no x from its track (x_from_track()
// says so): the callers that need that x read the run whole. track()
// (held fixes, their median interval) is complete after the last block;
// it keeps one number per fix for the median.
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/io/csv.h"
#include "roadprof/vehicle/gps.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {

class RunStream {
 public:
  explicit RunStream(const std::string& path, bool accelerations = true);

  const std::string& source() const { return path_; }
  const std::vector<std::string>& comments() const { return data_.header().comments; }
  long rows() const { return rows_; }
  double rate_hz() const { return rate_hz_; }  // Run::rate_hz() of the whole run
  bool has_x() const { return has_x_; }
  bool has_speed() const { return has_speed_; }
  bool has_track() const { return has_track_; }
  bool has_road() const { return has_road_; }
  // The whole reader would set x_m from the track (no x_m, no speed).
  bool x_from_track() const { return has_track_ && !has_x_ && !has_speed_; }
  // The first and last rows' x_m (read on opening; 0 without x_m).
  double first_x_m() const { return first_x_; }
  double last_x_m() const { return last_x_; }

  // The next block of at most max_rows rows (t_s, x_m, speed_m_per_s,
  // lat_deg, lon_deg when the file has them, acc, road), checked; its
  // first row's index into *first_row and the rows' file lines into *lines
  // when given. False (block untouched) at the end.
  bool Next(long max_rows, Run* block, long* first_row = nullptr,
            std::vector<int>* lines = nullptr);
  // How the track was read (held fixes); complete after the last block.
  const TrackInfo& track() const { return track_; }

 private:
  void CheckBlock(const io::CsvTable& t, const Run& b);
  void WholeTimeCheck();

  std::string path_;
  io::CsvStream data_;
  bool accelerations_;
  long rows_ = 0, next_row_ = 0;
  double rate_hz_ = 0, t0_ = 0, mean_step_ = 0, first_x_ = 0, last_x_ = 0;
  bool has_x_ = false, has_speed_ = false, has_track_ = false, has_road_ = false;
  bool time_checked_ = false;  // the whole reader's spacing check has passed
  // The previous row's values (the checks run across blocks).
  double prev_t_ = 0, prev_v_ = 0, prev_x_ = 0, x0_ = 0, integral_ = 0;
  // The track's last fix and the gaps between fixes.
  double fix_lat_ = 0, fix_lon_ = 0, fix_t_ = 0;
  int fix_line_ = 0;
  long fixes_ = 0;
  std::vector<double> gaps_;
  TrackInfo track_;
  io::CsvTable table_;  // the block's cells (reused)
};

}  // namespace roadprof::vehicle
