#include "roadprof/vehicle/gps.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"

namespace roadprof::vehicle {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// A longitude difference in (-180, 180].
double WrapDelta(double d) {
  while (d > 180) d -= 360;
  while (d <= -180) d += 360;
  return d;
}

// A longitude in [-180, 180].
double WrapLongitude(double lon) {
  while (lon > 180) lon -= 360;
  while (lon < -180) lon += 360;
  return lon;
}

}  // namespace

double GreatCircleDistance_m(const LatLon& a, const LatLon& b) {
  const double p1 = a.lat_deg * kRadPerDeg, p2 = b.lat_deg * kRadPerDeg;
  const double dp = p2 - p1, dl = WrapDelta(b.lon_deg - a.lon_deg) * kRadPerDeg;
  const double s = std::sin(0.5 * dp), c = std::sin(0.5 * dl);
  const double h = std::min(1.0, s * s + std::cos(p1) * std::cos(p2) * c * c);
  return 2.0 * kEarthMeanRadius_m * std::asin(std::sqrt(h));
}

Vec TrackDistance_m(const Vec& lat_deg, const Vec& lon_deg) {
  ROADPROF_CHECK(lat_deg.size() == lon_deg.size(), "track columns of unequal length");
  Vec x(lat_deg.size());
  if (x.size() == 0) return x;
  x[0] = 0;
  for (Eigen::Index k = 1; k < x.size(); ++k)
    x[k] = x[k - 1] +
           GreatCircleDistance_m({lat_deg[k - 1], lon_deg[k - 1]}, {lat_deg[k], lon_deg[k]});
  return x;
}

LatLon PositionAtDistance(const Vec& x_m, const Vec& lat_deg, const Vec& lon_deg, double x) {
  const Eigen::Index n = x_m.size();
  ROADPROF_CHECK(n > 0 && lat_deg.size() == n && lon_deg.size() == n, "track of unequal length");
  if (n == 1 || x <= x_m[0]) return {lat_deg[0], lon_deg[0]};
  if (x >= x_m[n - 1]) return {lat_deg[n - 1], lon_deg[n - 1]};
  const Eigen::Index b = std::upper_bound(x_m.data(), x_m.data() + n, x) - x_m.data();
  const Eigen::Index a = b - 1;
  const double span = x_m[b] - x_m[a];
  const double f = span > 0 ? (x - x_m[a]) / span : 0.0;
  return PositionBetween({lat_deg[a], lon_deg[a]}, {lat_deg[b], lon_deg[b]}, f);
}

LatLon PositionBetween(const LatLon& a, const LatLon& b, double f) {
  return {a.lat_deg + f * (b.lat_deg - a.lat_deg),
          WrapLongitude(a.lon_deg + f * WrapDelta(b.lon_deg - a.lon_deg))};
}

LatLon PositionOnward(const LatLon& before, const LatLon& last, double f) {
  return {std::clamp(last.lat_deg + f * (last.lat_deg - before.lat_deg), -90.0, 90.0),
          WrapLongitude(last.lon_deg + f * WrapDelta(last.lon_deg - before.lon_deg))};
}

void HeldTrackStream::Push(double t, double x, double lat, double lon) {
  if (fixes_ > 0 && lat == row_.lat_deg && lon == row_.lon_deg) {
    held_.push_back({t, x});
    return;
  }
  // A new fix: the rows since the last one, as ReadTrack interpolates them.
  if (fixes_ > 0) {
    for (const Pending& r : held_)
      sink_(r.x_m, PositionBetween(fix_, {lat, lon}, (r.t_s - fix_t_) / (t - fix_t_)));
    held_.clear();
  }
  before_ = fix_;
  before_t_ = fix_t_;
  fix_ = row_ = {lat, lon};
  fix_t_ = t;
  ++fixes_;
  sink_(x, fix_);
}

void HeldTrackStream::Finish() {
  // After the last fix: on at the last fix-to-fix velocity (with one fix, held).
  for (const Pending& r : held_)
    sink_(r.x_m, fixes_ < 2
                     ? fix_
                     : PositionOnward(before_, fix_, (r.t_s - fix_t_) / (fix_t_ - before_t_)));
  held_.clear();
}

std::string TrackInfo::Comment() const {
  std::string s;
  if (held)
    s = "lat_deg, lon_deg hold their values in steps (one fix per " + FormatNumber(update_s) +
        " s, as from a GPS receiver): interpolated linearly in time between fixes";
  if (x_from_track)
    s += std::string(s.empty() ? "" : "; ") +
         "the run has neither x_m nor a speed: x is the great-circle distance along its track "
         "from 0 (sphere of the WGS 84 mean radius 6371008.8 m)";
  return s;
}

bool ReadTrack(const io::CsvTable& t, Vec* lat_deg, Vec* lon_deg, TrackInfo* info) {
  *info = TrackInfo{};
  const bool has_lat = t.Has(kLatitudeColumn), has_lon = t.Has(kLongitudeColumn);
  if (!has_lat && !has_lon) return false;
  if (!has_lat || !has_lon)
    throw InputError(
        {t.source, t.header_line, std::string(has_lat ? kLongitudeColumn : kLatitudeColumn)},
        "a position needs both lat_deg and lon_deg (WGS 84, degrees)");
  Vec la = t.Column(kLatitudeColumn), lo = t.Column(kLongitudeColumn);
  const Vec time = t.Column(kTimeColumn);
  const int n = t.rows();
  for (int k = 0; k < n; ++k) {
    if (!(la[k] >= -90 && la[k] <= 90))
      throw InputError(
          {t.source, t.LineOf(k), std::string(kLatitudeColumn)},
          "must be a WGS 84 latitude in [-90, 90] degrees, got " + FormatNumber(la[k]));
    if (!(lo[k] >= -180 && lo[k] <= 180))
      throw InputError(
          {t.source, t.LineOf(k), std::string(kLongitudeColumn)},
          "must be a WGS 84 longitude in [-180, 180] degrees, got " + FormatNumber(lo[k]));
  }
  // Fixes: the first row and every row where the position changes.
  std::vector<int> fixes{0};
  for (int k = 1; k < n; ++k)
    if (la[k] != la[k - 1] || lo[k] != lo[k - 1]) fixes.push_back(k);
  for (size_t i = 1; i < fixes.size(); ++i) {
    const int a = fixes[i - 1], b = fixes[i];
    const double d = GreatCircleDistance_m({la[a], lo[a]}, {la[b], lo[b]});
    const double dt = time[b] - time[a];
    if (d > kMaxGpsSpeed_m_per_s * dt)
      throw InputError({t.source, t.LineOf(b), std::string(kLatitudeColumn)},
                       "the track jumps " + FormatNumber(d) + " m in " + FormatNumber(dt) +
                           " s from line " + std::to_string(t.LineOf(a)) + " (implied speed " +
                           FormatNumber(d / dt) + " m/s > " + FormatNumber(kMaxGpsSpeed_m_per_s) +
                           " m/s): a receiver fault or a spliced file, not a vehicle");
  }
  const int m = static_cast<int>(fixes.size());
  if (m >= 2 && m < n) {
    info->held = true;
    std::vector<double> gaps;
    for (int i = 1; i < m; ++i) gaps.push_back(time[fixes[i]] - time[fixes[i - 1]]);
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    info->update_s = gaps[gaps.size() / 2];
    const Vec held_lat = la, held_lon = lo;
    for (int i = 0; i + 1 < m; ++i) {
      const int a = fixes[i], b = fixes[i + 1];
      for (int k = a + 1; k < b; ++k) {
        const LatLon q = PositionBetween({held_lat[a], held_lon[a]}, {held_lat[b], held_lon[b]},
                                         (time[k] - time[a]) / (time[b] - time[a]));
        la[k] = q.lat_deg;
        lo[k] = q.lon_deg;
      }
    }
    // After the last fix: on at the last fix-to-fix velocity.
    const int p = fixes[m - 2], l = fixes[m - 1];
    for (int k = l + 1; k < n; ++k) {
      const LatLon q = PositionOnward({held_lat[p], held_lon[p]}, {held_lat[l], held_lon[l]},
                                      (time[k] - time[l]) / (time[l] - time[p]));
      la[k] = q.lat_deg;
      lo[k] = q.lon_deg;
    }
  }
  *lat_deg = std::move(la);
  *lon_deg = std::move(lo);
  return true;
}

Route ReadRouteCsv(const std::string& path) {
  const io::CsvTable t = io::ReadCsv(path);
  Route r;
  r.source = path;
  r.lat_deg = t.Column(kLatitudeColumn);
  r.lon_deg = t.Column(kLongitudeColumn);
  r.line_of_vertex = t.line_of_row;
  if (t.rows() < 2)
    throw InputError({path, t.header_line, std::string(kLatitudeColumn)},
                     "a route needs at least two vertices");
  for (int k = 0; k < t.rows(); ++k) {
    if (!(r.lat_deg[k] >= -90 && r.lat_deg[k] <= 90))
      throw InputError(
          {path, t.LineOf(k), std::string(kLatitudeColumn)},
          "must be a WGS 84 latitude in [-90, 90] degrees, got " + FormatNumber(r.lat_deg[k]));
    if (!(r.lon_deg[k] >= -180 && r.lon_deg[k] <= 180))
      throw InputError(
          {path, t.LineOf(k), std::string(kLongitudeColumn)},
          "must be a WGS 84 longitude in [-180, 180] degrees, got " + FormatNumber(r.lon_deg[k]));
  }
  r.x_m = TrackDistance_m(r.lat_deg, r.lon_deg);
  for (int k = 1; k < t.rows(); ++k)
    if (!(r.x_m[k] > r.x_m[k - 1]))
      throw InputError({path, t.LineOf(k), std::string(kLatitudeColumn)},
                       "repeats the previous vertex (a route's vertices must be distinct)");
  return r;
}

void PlaceOnRoute(const Route& route, const Vec& x_m, Vec* lat_deg, Vec* lon_deg) {
  const Eigen::Index n = x_m.size();
  lat_deg->resize(n);
  lon_deg->resize(n);
  const double length = route.x_m[route.x_m.size() - 1];
  for (Eigen::Index k = 0; k < n; ++k) {
    if (x_m[k] > length + 1e-9 * length || x_m[k] < 0)
      throw InputError({route.source, route.line_of_vertex.back(), std::string(kLatitudeColumn)},
                       "the route is " + FormatNumber(length) +
                           " m long, and the run reaches x = " + FormatNumber(x_m[k]) +
                           " m: extend the route");
    const LatLon p = PositionAtDistance(route.x_m, route.lat_deg, route.lon_deg, x_m[k]);
    (*lat_deg)[k] = p.lat_deg;
    (*lon_deg)[k] = p.lon_deg;
  }
}

void HoldFixes(const Vec& t_s, double rate_hz, Vec* lat_deg, Vec* lon_deg) {
  if (!(rate_hz > 0) || t_s.size() == 0) return;
  long update = -1;
  Eigen::Index fix = 0;
  for (Eigen::Index k = 0; k < t_s.size(); ++k) {
    // The receiver's update count at this row (1e-9: rows on an update instant).
    const long u = static_cast<long>(std::floor((t_s[k] - t_s[0]) * rate_hz + 1e-9));
    if (u != update) {
      update = u;
      fix = k;
    }
    (*lat_deg)[k] = (*lat_deg)[fix];
    (*lon_deg)[k] = (*lon_deg)[fix];
  }
}

}  // namespace roadprof::vehicle
