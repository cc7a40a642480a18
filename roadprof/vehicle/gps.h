#pragma once
// Positions of a run: the optional WGS 84 columns lat_deg, lon_deg of a run
// file, as a 1-10 Hz GPS receiver gives them in a faster log.
//
// Held fixes. A receiver slower than the log repeats its last fix until the
// next one; a row where the position changes is taken as a new fix at that
// row's instant. Between fixes the position is interpolated linearly in
// time (longitude unwrapped, so a track across the antimeridian stays
// continuous); after the last fix it continues at the last fix-to-fix
// velocity (at most one update interval), so that a distance derived from
// the track keeps growing to the run's end. Fixes at every row are kept as
// they are.
//
// Distance along the track. The great-circle (haversine) distance between
// consecutive rows on a sphere of the mean Earth radius R1 = 6 371 008.8 m
// (the arithmetic mean of the WGS 84 / GRS 80 ellipsoid's semi-axes,
// (2a + b)/3; H. Moritz, "Geodetic Reference System 1980", J. Geodesy 74
// (2000) 128-133), summed from 0. Against the ellipsoid the sphere errs by
// at most about 0.6 % in a direction (the meridian radius of curvature is
// 0.56 % below R1 at the equator and 0.45 % above it at the poles); the
// straight lat/lon line between fixes tens of metres apart and the great
// circle through them differ by far less than a GPS fix's own error. A road
// agency's chainage comes from a distance measuring instrument; x from GPS
// is for runs that have nothing better.
//
// Checks (file, line, field): latitude in [-90, 90], longitude in
// [-180, 180]; the speed implied between consecutive fixes at most
// kMaxGpsSpeed_m_per_s (a jump is a receiver fault or a spliced file, not a
// vehicle); both columns or neither.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/io/csv.h"

namespace roadprof::vehicle {

inline constexpr std::string_view kLatitudeColumn = "lat_deg";
inline constexpr std::string_view kLongitudeColumn = "lon_deg";

// Mean radius R1 of the WGS 84 ellipsoid, m (Moritz 2000, see above).
inline constexpr double kEarthMeanRadius_m = 6371008.8;
// Fastest speed a track may imply between two fixes, m/s (360 km/h: no road
// vehicle; anything faster is a jump of the receiver).
inline constexpr double kMaxGpsSpeed_m_per_s = 100;

struct LatLon {
  double lat_deg = 0;
  double lon_deg = 0;
};

// Great-circle distance on the mean-radius sphere, m (haversine, accurate
// at short distances, where the law of cosines loses digits).
double GreatCircleDistance_m(const LatLon& a, const LatLon& b);

// Cumulative great-circle distance along the rows of a track, m, from 0.
Vec TrackDistance_m(const Vec& lat_deg, const Vec& lon_deg);

// The position at distance x along a track whose rows sit at distances
// x_m (non-decreasing), linear between rows (longitude unwrapped), clamped
// to the ends.
LatLon PositionAtDistance(const Vec& x_m, const Vec& lat_deg, const Vec& lon_deg, double x);
// The position a fraction f of the way from a to b (PositionAtDistance's
// step: longitude unwrapped).
LatLon PositionBetween(const LatLon& a, const LatLon& b, double f);
// The position a fraction f of (last - before) on past `last` (a held
// track's rows after its last fix; latitude clamped to the poles).
LatLon PositionOnward(const LatLon& before, const LatLon& last, double f);

// How a run's track was read.
struct TrackInfo {
  bool held = false;            // fixes held over rows, interpolated
  double update_s = 0;          // median time between fixes when held
  bool x_from_track = false;    // the run had neither x_m nor a speed: x from the track
  std::string Comment() const;  // "" when neither
};

// Reads lat_deg and lon_deg from `table` when it has them (both or neither,
// else an InputError naming the missing one), checks them as above and
// interpolates held fixes. Returns false (lat, lon left empty) when the
// table has neither column.
bool ReadTrack(const io::CsvTable& table, Vec* lat_deg, Vec* lon_deg, TrackInfo* info);

// ReadTrack's interpolation of held fixes row by row, for a run read in
// blocks (vehicle/run_stream.h, whose blocks carry the file's held values,
// already checked): each row leaves, in order, with the position ReadTrack
// gives it, bit for bit, once the next fix is known (the rows after the
// last fix at Finish, on at the last fix-to-fix velocity). Memory: the
// rows since the last fix (16 bytes each: a 1 Hz receiver in a 200 Hz log
// holds 200; a receiver stuck for an hour, 11 MB; a track that never
// moves over a 1000 km run, all 1.5e7 rows, 234 MB).
class HeldTrackStream {
 public:
  using RowSink = std::function<void(double x_m, const LatLon& position)>;
  explicit HeldTrackStream(RowSink sink) : sink_(std::move(sink)) {}
  void Push(double t_s, double x_m, double lat_deg, double lon_deg);
  void Finish();

 private:
  struct Pending {
    double t_s, x_m;
  };
  RowSink sink_;
  long fixes_ = 0;
  LatLon row_;           // the previous row's (held) value
  LatLon fix_, before_;  // the last fix and the one before it
  double fix_t_ = 0, before_t_ = 0;
  std::vector<Pending> held_;  // the rows after the last fix
};

// A route for simulated runs: a polyline of (lat, lon) vertices; the road's
// chainage x is the distance along it from its first vertex (great-circle
// between vertices, positions linear between them).
struct Route {
  std::string source;
  Vec x_m;               // [m] distance of each vertex from the first, increasing
  Vec lat_deg, lon_deg;  // [m]
  std::vector<int> line_of_vertex;
};

// Reads a route CSV with columns lat_deg, lon_deg (at least two vertices,
// WGS 84 ranges, consecutive vertices distinct); errors name file, line, column.
Route ReadRouteCsv(const std::string& path);

// The positions at road chainages x_m along the route; InputError naming
// the route's last line when the run goes past its end.
void PlaceOnRoute(const Route& route, const Vec& x_m, Vec* lat_deg, Vec* lon_deg);

// Holds positions as a receiver updating at `rate_hz` would (a fix at the
// first row at or after each update instant, repeated until the next).
void HoldFixes(const Vec& t_s, double rate_hz, Vec* lat_deg, Vec* lon_deg);

}  // namespace roadprof::vehicle
