#include "roadprof/vehicle/speed_profile.h"

#include <algorithm>
#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/io/csv.h"

namespace roadprof::vehicle {

double SpeedProfile::At(double x) const {
  const Eigen::Index k = x_m.size();
  if (x <= x_m[0]) return speed_m_per_s[0];
  if (x >= x_m[k - 1]) return speed_m_per_s[k - 1];
  const Eigen::Index i = std::upper_bound(x_m.data(), x_m.data() + k, x) - x_m.data() - 1;
  const double f = (x - x_m[i]) / (x_m[i + 1] - x_m[i]);
  return speed_m_per_s[i] + f * (speed_m_per_s[i + 1] - speed_m_per_s[i]);
}

void SpeedProfile::Validate() const {
  Require(x_m.size() >= 2, "x_m",
          "a speed profile needs at least two rows, got " + std::to_string(x_m.size()));
  Require(speed_m_per_s.size() == x_m.size(), "speed_m_per_s",
          "must have as many rows as x_m (" + std::to_string(x_m.size()) + "), got " +
              std::to_string(speed_m_per_s.size()));
  for (Eigen::Index i = 0; i < x_m.size(); ++i) {
    const std::string row = "row " + std::to_string(i);
    Require(std::isfinite(x_m[i]), "x_m", row + " is not finite");
    Require(i == 0 || x_m[i] > x_m[i - 1], "x_m",
            "must increase strictly, but " + row + " (" + FormatNumber(x_m[i]) + ") <= row " +
                std::to_string(i - 1) + " (" + FormatNumber(x_m[std::max<Eigen::Index>(i - 1, 0)]) +
                ")");
    const double v = speed_m_per_s[i];
    Require(std::isfinite(v) && v > 0 && v <= kMaxSpeed_m_per_s, "speed_m_per_s",
            "must be in (0, " + FormatNumber(kMaxSpeed_m_per_s) + "] m/s, but " + row + " is " +
                FormatNumber(v));
  }
}

SpeedProfile ReadSpeedProfileCsv(const std::string& path) {
  const io::CsvTable t = io::ReadCsv(path);
  SpeedProfile p;
  p.x_m = t.Column("x_m");
  p.speed_m_per_s = t.Column("speed_m_per_s");
  if (t.rows() < 2)
    throw InputError({path, t.LineOf(0), "x_m"}, "a speed profile needs at least two rows");
  io::RequireIncreasing(t, "x_m");
  for (int i = 0; i < t.rows(); ++i) {
    const double v = p.speed_m_per_s[i];
    if (!(v > 0 && v <= kMaxSpeed_m_per_s))
      throw InputError(
          {path, t.LineOf(i), "speed_m_per_s"},
          "must be in (0, " + FormatNumber(kMaxSpeed_m_per_s) + "] m/s, got " + FormatNumber(v));
  }
  p.Validate();
  return p;
}

void RequireDistanceFollowsSpeed(const Vec& t, const Vec& x, const Vec& v,
                                 const std::string& source, const std::vector<int>& line_of_row) {
  const Eigen::Index n = x.size();
  const bool with_speed = v.size() == n;
  auto line = [&](Eigen::Index i) {
    return i < static_cast<Eigen::Index>(line_of_row.size()) ? line_of_row[static_cast<size_t>(i)]
                                                             : 0;
  };
  if (with_speed)
    for (Eigen::Index i = 0; i < n; ++i)
      if (!(v[i] <= kMaxSpeed_m_per_s))
        throw InputError({source, line(i), "speed_m_per_s"},
                         FormatNumber(v[i]) + " m/s is above roadprof's limit of " +
                             FormatNumber(kMaxSpeed_m_per_s) + " m/s for a vehicle's speed");
  double integral = 0;  // of the speed (or of the limit) from row 0, trapezoids
  for (Eigen::Index i = 1; i < n; ++i) {
    if (!(x[i] >= x[i - 1]))
      throw InputError({source, line(i), "x_m"},
                       "x_m decreases from " + FormatNumber(x[i - 1], 10) + " to " +
                           FormatNumber(x[i], 10) + " m: a run's distance never goes back");
    const double dt = t[i] - t[i - 1];
    integral += with_speed ? 0.5 * (v[i] + v[i - 1]) * dt : kMaxSpeed_m_per_s * dt;
    const double travelled = x[i] - x[0];
    const double tol = kRunDistanceRelTol * integral + kRunDistanceAbsTol_m;
    if (with_speed && !(std::abs(travelled - integral) <= tol))
      throw InputError({source, line(i), "x_m"},
                       "x_m has advanced " + FormatNumber(travelled) + " m from the first row, " +
                           "but speed_m_per_s integrated over t_s gives " + FormatNumber(integral) +
                           " m (allowed: 2 % + 1 m)");
    if (!with_speed && !(travelled <= integral + tol))
      throw InputError({source, line(i), "x_m"},
                       "x_m has advanced " + FormatNumber(travelled) + " m in " +
                           FormatNumber(t[i] - t[0]) + " s, faster than roadprof's limit of " +
                           FormatNumber(kMaxSpeed_m_per_s) + " m/s for a vehicle's speed");
  }
}

DriveKinematics::DriveKinematics(double start_m, double speed_m_per_s)
    : x_(Vec::Constant(1, start_m)),
      v_(Vec::Constant(1, speed_m_per_s)),
      g_(Vec::Zero(1)),
      t_(Vec::Zero(1)) {}

DriveKinematics::DriveKinematics(double start_m, const SpeedProfile& p) {
  const Eigen::Index k = p.x_m.size();
  // Knots after the start; the first segment starts at the start itself.
  const Eigen::Index first =
      std::upper_bound(p.x_m.data(), p.x_m.data() + k, start_m) - p.x_m.data();
  const Eigen::Index m = 1 + (k - first);
  x_.resize(m);
  v_.resize(m);
  g_.resize(m);
  t_.resize(m);
  auto slope_after = [&](Eigen::Index knot) {  // of the interval starting at knot
    if (knot < 0 || knot >= k - 1) return 0.0;
    return (p.speed_m_per_s[knot + 1] - p.speed_m_per_s[knot]) / (p.x_m[knot + 1] - p.x_m[knot]);
  };
  x_[0] = start_m;
  v_[0] = p.At(start_m);
  g_[0] = slope_after(first - 1);
  t_[0] = 0;
  for (Eigen::Index j = 1; j < m; ++j) {
    const Eigen::Index knot = first + j - 1;
    x_[j] = p.x_m[knot];
    v_[j] = p.speed_m_per_s[knot];
    g_[j] = slope_after(knot);
    const double dv = v_[j] - v_[j - 1], g = g_[j - 1];
    t_[j] = t_[j - 1] + (g != 0 ? std::log1p(dv / v_[j - 1]) / g : (x_[j] - x_[j - 1]) / v_[j - 1]);
  }
}

Eigen::Index DriveKinematics::Segment(double t_s) const {
  const Eigen::Index m = t_.size();
  if (m == 1 || t_s < t_[1]) return 0;
  return std::upper_bound(t_.data(), t_.data() + m, t_s) - t_.data() - 1;
}

double DriveKinematics::PositionAt(double t_s) const {
  const Eigen::Index j = Segment(t_s);
  const double tau = t_s - t_[j], g = g_[j];
  return g != 0 ? x_[j] + v_[j] * std::expm1(g * tau) / g : x_[j] + v_[j] * tau;
}

double DriveKinematics::SpeedAt(double t_s) const {
  const Eigen::Index j = Segment(t_s);
  return g_[j] != 0 ? v_[j] * std::exp(g_[j] * (t_s - t_[j])) : v_[j];
}

void DriveKinematics::At(double t_s, double& x, double& v) const {
  const Eigen::Index j = Segment(t_s);
  const double tau = t_s - t_[j], g = g_[j];
  if (g == 0) {
    x = x_[j] + v_[j] * tau;
    v = v_[j];
  } else {
    const double e = std::expm1(g * tau);
    x = x_[j] + v_[j] * e / g;
    v = v_[j] + v_[j] * e;
  }
}

double DriveKinematics::TimeAt(double x) const {
  const Eigen::Index m = x_.size();
  Eigen::Index j = std::upper_bound(x_.data(), x_.data() + m, x) - x_.data() - 1;
  if (j < 0) j = 0;
  const double dx = x - x_[j], g = g_[j];
  return t_[j] + (g != 0 ? std::log1p(g * dx / v_[j]) / g : dx / v_[j]);
}

}  // namespace roadprof::vehicle
