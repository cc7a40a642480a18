#include "roadprof/vehicle/run_stream.h"

#include <algorithm>
#include <cmath>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/vehicle/speed_profile.h"

namespace roadprof::vehicle {

namespace {
constexpr double kTimeRelTol = 1e-6;  // io::RequireUniformSpacing's default, as the whole reader
}  // namespace

RunStream::RunStream(const std::string& path, bool accelerations)
    : path_(path), data_(path), accelerations_(accelerations) {
  const io::CsvTable& h = data_.header();
  const int t_col = h.Index(kTimeColumn);  // names a missing t_s as the whole reader
  {
    // The first row, then a count of the others and the last one's cells.
    io::CsvStream count(path);
    io::CsvTable first;
    count.Read(1, &first);  // refuses a file without data rows
    t0_ = first.data(0, t_col);
    std::vector<double> last;
    int last_line = 0;
    rows_ = 1 + count.CountToEnd(&last, &last_line);
    if (h.Has(kDistanceColumn)) {
      const int x_col = h.Index(kDistanceColumn);
      first_x_ = first.data(0, x_col);
      last_x_ = rows_ >= 2 ? last[static_cast<size_t>(x_col)] : first_x_;
    }
    if (rows_ >= 2) {
      const double t_last = last[static_cast<size_t>(t_col)];
      mean_step_ = (t_last - t0_) / static_cast<double>(rows_ - 1);
      // Run::rate_hz()'s own arithmetic: the whole run's rate to the bit.
      rate_hz_ = static_cast<double>(rows_ - 1) / (t_last - t0_);
    }
  }
  if (rows_ < 2)
    throw InputError({path, h.header_line, std::string(kTimeColumn)},
                     "needs at least two rows (samples) to know the sample rate");
  has_x_ = h.Has(kDistanceColumn);
  has_speed_ = h.Has(kSpeedColumn);
  if (accelerations)
    for (auto c : kAccChannels) h.Index(c);
  int road_cols = 0;
  for (auto c : kRoadChannels) road_cols += h.Has(c) ? 1 : 0;
  if (road_cols > 0)
    for (auto c : kRoadChannels) h.Index(c);  // names a missing one
  has_road_ = road_cols > 0;
  const bool has_lat = h.Has(kLatitudeColumn), has_lon = h.Has(kLongitudeColumn);
  if (has_lat != has_lon)
    throw InputError(
        {path, h.header_line, std::string(has_lat ? kLongitudeColumn : kLatitudeColumn)},
        "a position needs both lat_deg and lon_deg (WGS 84, degrees)");
  has_track_ = has_lat;
}

void RunStream::WholeTimeCheck() {
  // The whole reader's check on the t_s column alone (a file that is not
  // evenly spaced to a third of the tolerance: the median step decides).
  io::CsvStream again(path_);
  const int t_col = again.header().Index(kTimeColumn);
  std::vector<double> t;
  std::vector<int> lines;
  t.reserve(static_cast<size_t>(rows_));
  lines.reserve(static_cast<size_t>(rows_));
  io::CsvTable block;
  while (again.Read(65536, &block) > 0) {
    for (int i = 0; i < block.rows(); ++i) t.push_back(block.data(i, t_col));
    lines.insert(lines.end(), block.line_of_row.begin(), block.line_of_row.end());
  }
  io::RequireUniformSpacing(Eigen::Map<const Vec>(t.data(), static_cast<Eigen::Index>(t.size())),
                            path_, kTimeColumn, kTimeRelTol, lines);
  time_checked_ = true;
}

void RunStream::CheckBlock(const io::CsvTable& t, const Run& b) {
  const std::string& path = path_;
  const long n = b.t_s.size();
  const long base = next_row_;
  // t_s: within a third of the tolerance of the mean step (the whole
  // reader's fast acceptance), else its full check.
  for (long i = 0; i < n && !time_checked_; ++i) {
    if (base + i == 0) continue;
    const double prev = i > 0 ? b.t_s[i - 1] : prev_t_;
    const double d = b.t_s[i] - prev;
    if (!(mean_step_ > 0 && std::abs(d - mean_step_) <= kTimeRelTol * mean_step_ / 3))
      WholeTimeCheck();
  }
  if (has_speed_)
    for (long i = 0; i < n; ++i)
      if (!(b.speed_m_per_s[i] > 0))
        throw InputError({path, t.LineOf(static_cast<int>(i)), std::string(kSpeedColumn)},
                         "must be > 0 m/s, got " + FormatNumber(b.speed_m_per_s[i]));
  if (has_x_) {
    // RequireDistanceFollowsSpeed, row by row with the same arithmetic.
    if (has_speed_)
      for (long i = 0; i < n; ++i)
        if (!(b.speed_m_per_s[i] <= kMaxSpeed_m_per_s))
          throw InputError({path, t.LineOf(static_cast<int>(i)), "speed_m_per_s"},
                           FormatNumber(b.speed_m_per_s[i]) + " m/s is above roadprof's limit of " +
                               FormatNumber(kMaxSpeed_m_per_s) + " m/s for a vehicle's speed");
    for (long i = 0; i < n; ++i) {
      const long row = base + i;
      if (row == 0) {
        x0_ = b.x_m[0];
        continue;
      }
      const int line = t.LineOf(static_cast<int>(i));
      const double px = i > 0 ? b.x_m[i - 1] : prev_x_;
      const double pt = i > 0 ? b.t_s[i - 1] : prev_t_;
      if (!(b.x_m[i] >= px))
        throw InputError({path, line, "x_m"}, "x_m decreases from " + FormatNumber(px, 10) +
                                                  " to " + FormatNumber(b.x_m[i], 10) +
                                                  " m: a run's distance never goes back");
      const double dt = b.t_s[i] - pt;
      if (has_speed_) {
        const double pv = i > 0 ? b.speed_m_per_s[i - 1] : prev_v_;
        integral_ += 0.5 * (b.speed_m_per_s[i] + pv) * dt;
      } else {
        integral_ += kMaxSpeed_m_per_s * dt;
      }
      const double travelled = b.x_m[i] - x0_;
      const double tol = kRunDistanceRelTol * integral_ + kRunDistanceAbsTol_m;
      if (has_speed_ && !(std::abs(travelled - integral_) <= tol))
        throw InputError({path, line, "x_m"},
                         "x_m has advanced " + FormatNumber(travelled) + " m from the first row, " +
                             "but speed_m_per_s integrated over t_s gives " +
                             FormatNumber(integral_) + " m (allowed: 2 % + 1 m)");
      if (!has_speed_ && !(travelled <= integral_ + tol))
        throw InputError({path, line, "x_m"},
                         "x_m has advanced " + FormatNumber(travelled) + " m in " +
                             FormatNumber(b.t_s[i] - t0_) + " s, faster than roadprof's limit of " +
                             FormatNumber(kMaxSpeed_m_per_s) + " m/s for a vehicle's speed");
    }
  }
  if (has_track_) {
    // gps.h's ReadTrack: ranges, then the fixes (the first row and each
    // change of position) and the speed implied between them.
    for (long i = 0; i < n; ++i) {
      const int line = t.LineOf(static_cast<int>(i));
      const double la = b.lat_deg[i], lo = b.lon_deg[i];
      if (!(la >= -90 && la <= 90))
        throw InputError({path, line, std::string(kLatitudeColumn)},
                         "must be a WGS 84 latitude in [-90, 90] degrees, got " + FormatNumber(la));
      if (!(lo >= -180 && lo <= 180))
        throw InputError(
            {path, line, std::string(kLongitudeColumn)},
            "must be a WGS 84 longitude in [-180, 180] degrees, got " + FormatNumber(lo));
    }
    for (long i = 0; i < n; ++i) {
      const int line = t.LineOf(static_cast<int>(i));
      const double la = b.lat_deg[i], lo = b.lon_deg[i], ti = b.t_s[i];
      if (base + i > 0) {
        // The previous row holds the last fix's position.
        if (la == fix_lat_ && lo == fix_lon_) continue;
        const double d = GreatCircleDistance_m({fix_lat_, fix_lon_}, {la, lo});
        const double dt = ti - fix_t_;
        if (d > kMaxGpsSpeed_m_per_s * dt)
          throw InputError({path, line, std::string(kLatitudeColumn)},
                           "the track jumps " + FormatNumber(d) + " m in " + FormatNumber(dt) +
                               " s from line " + std::to_string(fix_line_) + " (implied speed " +
                               FormatNumber(d / dt) + " m/s > " +
                               FormatNumber(kMaxGpsSpeed_m_per_s) +
                               " m/s): a receiver fault or a spliced file, not a vehicle");
        gaps_.push_back(dt);
      }
      fix_lat_ = la;
      fix_lon_ = lo;
      fix_t_ = ti;
      fix_line_ = line;
      ++fixes_;
    }
  }
  prev_t_ = b.t_s[n - 1];
  if (has_x_) prev_x_ = b.x_m[n - 1];
  if (has_speed_) prev_v_ = b.speed_m_per_s[n - 1];
}

bool RunStream::Next(long max_rows, Run* b, long* first_row, std::vector<int>* lines) {
  if (next_row_ >= rows_) return false;
  const long got = data_.Read(std::max(1L, max_rows), &table_);
  if (got == 0) return false;  // the file shrank since it was counted
  const io::CsvTable& t = table_;
  b->t_s = t.Column(kTimeColumn);
  b->x_m = has_x_ ? Vec(t.Column(kDistanceColumn)) : Vec();
  b->speed_m_per_s = has_speed_ ? Vec(t.Column(kSpeedColumn)) : Vec();
  b->lat_deg = has_track_ ? Vec(t.Column(kLatitudeColumn)) : Vec();
  b->lon_deg = has_track_ ? Vec(t.Column(kLongitudeColumn)) : Vec();
  b->acc.resize(got, accelerations_ ? 7 : 0);
  for (int c = 0; c < b->acc.cols(); ++c) b->acc.col(c) = t.Column(kAccChannels[c]);
  b->road.resize(got, has_road_ ? 4 : 0);
  for (int c = 0; c < b->road.cols(); ++c) b->road.col(c) = t.Column(kRoadChannels[c]);
  CheckBlock(t, *b);
  if (first_row) *first_row = next_row_;
  if (lines) *lines = t.line_of_row;
  next_row_ += got;
  if (next_row_ >= rows_ && has_track_) {
    track_ = TrackInfo{};
    if (fixes_ >= 2 && fixes_ < rows_) {
      track_.held = true;
      std::nth_element(gaps_.begin(), gaps_.begin() + static_cast<long>(gaps_.size() / 2),
                       gaps_.end());
      track_.update_s = gaps_[gaps_.size() / 2];
    }
  }
  return true;
}

}  // namespace roadprof::vehicle
