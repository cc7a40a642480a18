#include "roadprof/vehicle/gps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/io/csv.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

constexpr double kPi = std::numbers::pi;
// One degree of a great circle on the mean-radius sphere, m.
const double kDegree_m = kEarthMeanRadius_m * kPi / 180;

TEST(GpsTest, GreatCircleDistancesOfKnownArcs) {
  EXPECT_NEAR(GreatCircleDistance_m({0, 0}, {1, 0}), kDegree_m, 1e-6);        // meridian
  EXPECT_NEAR(GreatCircleDistance_m({0, 10}, {0, 11}), kDegree_m, 1e-6);      // equator
  EXPECT_NEAR(GreatCircleDistance_m({0, 0}, {90, 0}), 90 * kDegree_m, 1e-4);  // to the pole
  // A parallel at 60 degrees is half the equator's length (the arc, not the
  // great circle: for 1e-3 degree the two agree to 1e-10).
  EXPECT_NEAR(GreatCircleDistance_m({60, 0}, {60, 1e-3}), 0.5e-3 * kDegree_m, 1e-6);
  // Across the antimeridian: 0.002 degree, not 359.998.
  EXPECT_NEAR(GreatCircleDistance_m({0, 179.999}, {0, -179.999}), 2e-3 * kDegree_m, 1e-6);
  // 1 m apart keeps its digits (haversine, not the law of cosines).
  EXPECT_NEAR(GreatCircleDistance_m({45, 7}, {45 + 1 / kDegree_m, 7}), 1.0, 1e-9);
}

TEST(GpsTest, PositionAtDistanceInterpolatesAndClamps) {
  Vec x(3), lat(3), lon(3);
  x << 0, 10, 30;
  lat << 1, 2, 4;
  lon << 179.5, 179.9, -179.9;
  const LatLon p = PositionAtDistance(x, lat, lon, 20);
  EXPECT_DOUBLE_EQ(p.lat_deg, 3);
  EXPECT_NEAR(p.lon_deg, 180, 1e-9);  // halfway across the antimeridian
  EXPECT_DOUBLE_EQ(PositionAtDistance(x, lat, lon, -5).lat_deg, 1);
  EXPECT_DOUBLE_EQ(PositionAtDistance(x, lat, lon, 99).lat_deg, 4);
}

// A run file's text: t_s at `rate_hz`, seven zero accelerations, the track
// position(t) held at `gps_hz` (a fix at each update, repeated in between).
std::string RunText(double rate_hz, int rows, double gps_hz,
                    const std::function<LatLon(double)>& position) {
  std::string s = "t_s,lat_deg,lon_deg,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,acc_roll\n";
  char buf[160];
  const int every = static_cast<int>(std::lround(rate_hz / gps_hz));
  for (int k = 0; k < rows; ++k) {
    const double t = k / rate_hz;
    const LatLon p = position((k / every) * every / rate_hz);
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,0,0,0,0,0,0,0\n", t, p.lat_deg, p.lon_deg);
    s += buf;
  }
  return s;
}

// A synthetic track of known length: 20 m/s north along the meridian 7 E
// from 45 N for 30 s, fixes at 1 Hz in a 100 Hz log and no x_m, no speed:
// x is the great-circle distance, 20 m per second, to the last row.
TEST(GpsTest, DistanceFromAHeldTrackOfKnownLength) {
  const auto north = [](double t) { return LatLon{45 + 20 * t / kDegree_m, 7}; };
  const io::CsvTable t = io::ParseCsv(RunText(100, 3000, 1, north), "run.csv");
  const vehicle::Run run = RunFromCsvTable(t);
  ASSERT_EQ(run.x_m.size(), 3000);
  EXPECT_TRUE(run.track.x_from_track);
  EXPECT_TRUE(run.track.held);
  EXPECT_NEAR(run.track.update_s, 1.0, 1e-9);
  for (int k = 0; k < 3000; k += 37) EXPECT_NEAR(run.x_m[k], 20 * run.t_s[k], 1e-6) << k;
  EXPECT_NEAR(run.x_m[2999], 20 * 29.99, 1e-6);  // past the last fix: on at its velocity
  // Held fixes are interpolated in time: halfway between two fixes.
  EXPECT_NEAR(run.lat_deg[150], north(1.5).lat_deg, 1e-12);
  EXPECT_FALSE(run.track.Comment().empty());
}

// A known length off the meridians: a quarter of the parallel at 60 N
// (every row a fix, 1 m apart): the distance is the arc, within the
// chord-sum error of 1 m steps.
TEST(GpsTest, DistanceAlongAParallel) {
  const double r60 = kEarthMeanRadius_m * 0.5;  // radius of the parallel at 60 degrees
  const auto east = [&](double t) { return LatLon{60, (10 * t / r60) * 180 / kPi}; };
  const io::CsvTable t = io::ParseCsv(RunText(10, 2000, 10, east), "run.csv");
  const vehicle::Run run = RunFromCsvTable(t);
  EXPECT_FALSE(run.track.held);
  // The great circle through two points of a parallel is shorter than the
  // parallel's arc by d^3 tan^2(lat) / (24 R^2)-order terms: nil at 1 m.
  EXPECT_NEAR(run.x_m[1999], 10 * run.t_s[1999], 1e-6);
}

TEST(GpsTest, AGivenDistanceOrSpeedWins) {
  const auto north = [](double t) { return LatLon{45 + 20 * t / kDegree_m, 7}; };
  std::string text = RunText(100, 200, 10, north);
  // Add a speed column of 10 m/s: x is not taken from the track.
  std::string with_speed;
  size_t start = 0;
  for (int line = 0; start < text.size(); ++line) {
    const size_t end = text.find('\n', start);
    with_speed += text.substr(start, end - start) + (line == 0 ? ",speed_m_per_s\n" : ",10\n");
    start = end + 1;
  }
  const vehicle::Run run = RunFromCsvTable(io::ParseCsv(with_speed, "run.csv"));
  EXPECT_FALSE(run.track.x_from_track);
  EXPECT_EQ(run.x_m.size(), 0);  // the seven-channel reader leaves x to the speed
  EXPECT_EQ(run.lat_deg.size(), 200);
}

void ExpectRefused(const std::string& text, int line, const std::string& field,
                   const std::string& words) {
  try {
    RunFromCsvTable(io::ParseCsv(text, "run.csv"));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "run.csv");
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().field, field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(GpsTest, RefusesCoordinatesOutOfRangeJumpsAndHalfATrack) {
  const auto north = [](double t) { return LatLon{45 + 20 * t / kDegree_m, 7}; };
  const std::string good = RunText(100, 300, 10, north);
  auto replace_line = [&](int line, const std::string& with) {
    std::string s = good;
    size_t start = 0;
    for (int l = 1; l < line; ++l) start = s.find('\n', start) + 1;
    return s.replace(start, s.find('\n', start) - start, with);
  };
  ExpectRefused(replace_line(11, "0.09,91,7,0,0,0,0,0,0,0"), 11, "lat_deg", "[-90, 90]");
  ExpectRefused(replace_line(12, "0.1,45,-180.5,0,0,0,0,0,0,0"), 12, "lon_deg", "[-180, 180]");
  // 200 m north in the 0.1 s to the next fix: 2000 m/s.
  ExpectRefused(replace_line(22, "0.2,45.0018,7,0,0,0,0,0,0,0"), 22, "lat_deg", "jumps");
  std::string half = good;
  half.replace(0, std::string("t_s,lat_deg,lon_deg").size(), "t_s,lat_deg,x_lon");
  ExpectRefused(half, 1, "lon_deg", "both");
  // A track that never moves gives no distance.
  const auto still = [](double) { return LatLon{45, 7}; };
  ExpectRefused(RunText(100, 50, 10, still), 3, "lat_deg", "increas");
}

// HeldTrackStream gives each row ReadTrack's position bit for bit: fixes
// held at 5 Hz in a 200 Hz log (interpolated, then on past the last fix),
// a fix at every row, a track that never moves, one across the antimeridian.
TEST(GpsTest, HeldTrackStreamEqualsReadTrackBitForBit) {
  struct Case {
    double gps_hz;
    std::function<LatLon(double)> at;
  };
  const std::vector<Case> cases = {{5,
                                    [](double t) {
                                      return LatLon{45 + 1e-4 * t + 1e-6 * t * t, 7 + 2e-4 * t};
                                    }},
                                   {200,
                                    [](double t) {
                                      return LatLon{45 + 1e-4 * t, 7 - 1e-4 * t};
                                    }},
                                   {5,
                                    [](double) {
                                      return LatLon{-33.5, 151.2};
                                    }},
                                   {10, [](double t) {
                                      const double lon = 179.9995 + 3e-4 * t;
                                      return LatLon{-16 + 1e-5 * t, lon > 180 ? lon - 360 : lon};
                                    }}};
  for (size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE(c);
    const io::CsvTable t = io::ParseCsv(RunText(200, 1003, cases[c].gps_hz, cases[c].at), "run");
    Vec lat, lon;
    TrackInfo info;
    ASSERT_TRUE(ReadTrack(t, &lat, &lon, &info));
    const Vec time = t.Column("t_s"), raw_lat = t.Column("lat_deg"), raw_lon = t.Column("lon_deg");
    std::vector<double> xs;
    std::vector<LatLon> got;
    HeldTrackStream s([&](double x, const LatLon& p) {
      xs.push_back(x);
      got.push_back(p);
    });
    for (long k = 0; k < time.size(); ++k)
      s.Push(time[k], static_cast<double>(k), raw_lat[k], raw_lon[k]);
    s.Finish();
    ASSERT_EQ(static_cast<long>(got.size()), lat.size());
    for (long k = 0; k < lat.size(); ++k) {
      ASSERT_EQ(xs[static_cast<size_t>(k)], static_cast<double>(k));  // in order
      EXPECT_EQ(got[static_cast<size_t>(k)].lat_deg, lat[k]) << k;
      EXPECT_EQ(got[static_cast<size_t>(k)].lon_deg, lon[k]) << k;
    }
  }
}

}  // namespace
}  // namespace roadprof::vehicle
