// Writes a long changing-speed run file for the streaming benchmarks of
// `roadprof estimate` (docs/survey.md, "Long runs"): a 5 km simulated drive
// (the jeep over a class C road at 8 -> 30 -> 8 -> 20 -> 8 m/s, ramps of
// about 1 m/s^2, 200 Hz; long_run_benchmark's tile) repeated end to end
// until the run is --km long: t_s continued at 200 Hz, x_m continued (the
// speed is back at 8 m/s at each seam, so a seam is a change of road, not
// of speed), the seven accelerations, no road_* columns (the estimators'
// cost does not depend on the road). Simulating 1000 km would take hours;
// this takes the 5 km once (a few seconds) and then writes at disk speed.
// With --gps HZ, also lat_deg, lon_deg: a route north-east from 45 N 7 E
// that meanders a few km either side (positions from x_m on a sphere of
// the mean Earth radius), its fixes held at HZ as a receiver's.
//
//   build/bench/make_long_run --km 100 --out /tmp/run100.csv [--gps 1]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench/long_run_tile.h"
#include "roadprof/common/channels.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/gps.h"
#include "roadprof/vehicle/simulate.h"

int main(int argc, char** argv) {
  using namespace roadprof;
  double km = 20, gps_hz = 0;
  std::string out;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--km") == 0) km = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--out") == 0) out = argv[i + 1];
    if (std::strcmp(argv[i], "--gps") == 0) gps_hz = std::atof(argv[i + 1]);
  }
  if (out.empty() || !(km > 0)) {
    std::fprintf(stderr, "usage: make_long_run --km KM --out FILE.csv [--gps HZ]\n");
    return 2;
  }
  const vehicle::Run t = bench::LongRunTile();
  const long m = t.t_s.size();
  const double rate = t.rate_hz();
  const double span = t.x_m(m - 1) - t.x_m(0) + t.speed_m_per_s(m - 1) / rate;
  const long tiles = static_cast<long>(std::ceil(km * 1000 / span));
  std::vector<std::string> names = {"t_s", "x_m", "speed_m_per_s"};
  const bool gps = gps_hz > 0;
  if (gps) names.insert(names.end(), {"lat_deg", "lon_deg"});
  const int acc0 = gps ? 5 : 3;
  for (auto c : kAccChannels) names.emplace_back(c);
  const long every = gps ? std::max(1L, std::lround(rate / gps_hz)) : 1;
  constexpr double kDegPerM = 180 / (3.14159265358979 * vehicle::kEarthMeanRadius_m);
  double lat = 0, lon = 0;
  io::AtomicFile f(out);
  std::string s;
  io::AppendCsvHeader(
      names,
      {"make_long_run: " + std::to_string(tiles) +
       " tiles of a 5 km simulated drive (jeep, class C, seed 3, 8-30 m/s), " + "end to end"},
      &s);
  double row[12];
  long k = 0;
  for (long i = 0; i < tiles; ++i)
    for (long j = 0; j < m; ++j, ++k) {
      row[0] = static_cast<double>(k) / rate;
      row[1] = t.x_m(j) + static_cast<double>(i) * span;
      row[2] = t.speed_m_per_s(j);
      if (gps) {
        if (k % every == 0) {  // a new fix; held in between
          const double x = row[1];
          lat = 45 + kDegPerM * 0.8 * x;
          lon = 7 + kDegPerM * (0.6 * x + 3000 * std::sin(x / 15000)) /
                        std::cos(lat * 3.14159265358979 / 180);
        }
        row[3] = lat;
        row[4] = lon;
      }
      for (int c = 0; c < 7; ++c) row[acc0 + c] = t.acc(j, c);
      io::AppendCsvRow(row, names, k, out, &s);
      if (s.size() > (1u << 20)) {
        f.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
        s.clear();
      }
    }
  f.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
  f.Commit();
  std::printf("%ld rows, %.1f km, %ld tiles -> %s\n", k, static_cast<double>(tiles) * span / 1000,
              tiles, out.c_str());
  return 0;
}
