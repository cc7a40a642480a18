#pragma once
// Speed as a function of the front axle's distance, and the drive it gives.
//
// A speed profile v(x) is linear between its rows (x strictly increasing,
// v > 0). The front axle obeys dx/dt = v(x). On a row interval where
// v = v_i + g (x - x_i), g = (v_{i+1} - v_i) / (x_{i+1} - x_i), that
// equation has the exact solution
//   v(t) = v_i e^{g (t - T_i)},   x(t) = x_i + v_i (e^{g (t - T_i)} - 1) / g
// (x_i + v_i (t - T_i) when g = 0), reached at T_{i+1} = T_i + ln(v_{i+1} /
// v_i) / g. DriveKinematics tabulates the T_i once, so the position and speed
// at any instant (every RK4 stage, every located event) are exact and cost
// one exp: there is no integration error in x(t), and x_m in a run is the
// integral of its speed column to round-off.
#include <string>
#include <vector>

#include "roadprof/common/types.h"

namespace roadprof::vehicle {

inline constexpr double kMaxSpeed_m_per_s = 100;

struct SpeedProfile {
  Vec x_m;            // [k >= 2] front axle distance, strictly increasing
  Vec speed_m_per_s;  // [k] speed there, in (0, kMaxSpeed_m_per_s]
  // Linear between rows; held at the end values outside [x_m(0), x_m(k-1)].
  double At(double x) const;
  // Throws InputError naming the field ("x_m" or "speed_m_per_s") and row.
  void Validate() const;
  double min_speed() const { return speed_m_per_s.minCoeff(); }
  double max_speed() const { return speed_m_per_s.maxCoeff(); }
};

// How far a run's x_m may stray from the distance its speed gives: the
// trapezoid integral of speed_m_per_s over t_s from the first row, within
// kRunDistanceRelTol of that integral plus kRunDistanceAbsTol_m (2 % plus
// 1 m: a wheel-speed odometer's calibration error, a GPS fix's metre). A
// simulated run agrees to round-off.
inline constexpr double kRunDistanceRelTol = 0.02;
inline constexpr double kRunDistanceAbsTol_m = 1.0;

// Checks a run's distance against its time and speed (the run reader calls
// it): x_m [n] must not decrease; with speeds ([n], > 0) each speed must be
// at most kMaxSpeed_m_per_s and x_m - x_m[0] must agree with the integral of
// the speed as above; without them (speed empty) x_m may advance at most as
// kMaxSpeed_m_per_s would carry it (same tolerance). Throws InputError
// naming `source`, the first offending line (row i is on line_of_row[i]) and
// the column.
void RequireDistanceFollowsSpeed(const Vec& t_s, const Vec& x_m, const Vec& speed_m_per_s,
                                 const std::string& source, const std::vector<int>& line_of_row);

// Reads a CSV with columns x_m and speed_m_per_s ('#' comments at the top,
// other columns ignored). Errors name the file, line and field.
SpeedProfile ReadSpeedProfileCsv(const std::string& path);

// The front axle's motion from x(0) = start_m under a speed profile (or at a
// constant speed). Beyond the profile's last row the speed is held.
class DriveKinematics {
 public:
  DriveKinematics(double start_m, double speed_m_per_s);  // constant speed
  // Requires profile.x_m(0) <= start_m (the caller checks coverage).
  DriveKinematics(double start_m, const SpeedProfile& profile);

  double PositionAt(double t_s) const;
  double SpeedAt(double t_s) const;
  // Both at once (one segment look-up, one exponential).
  void At(double t_s, double& x_m, double& speed_m_per_s) const;
  // Time at which the front axle reaches x (>= start_m).
  double TimeAt(double x_m) const;
  bool constant() const { return x_.size() == 1; }

 private:
  Eigen::Index Segment(double t_s) const;
  Vec x_, v_, g_, t_;  // segment i starts at (t_[i], x_[i]) with speed v_[i], slope g_[i]
};

}  // namespace roadprof::vehicle
