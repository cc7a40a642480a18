#pragma once
// The 5 km drive the long-run benchmark and make_long_run repeat end to end:
// the jeep over a class C road (seed 3) at 8 -> 30 -> 8 -> 20 -> 8 m/s with
// holds, cut where the speed is back at 8 m/s, about 5000 m on (so that
// tiles join at one speed).
#include "roadprof/common/types.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::bench {

inline vehicle::Run LongRunTile() {
  road::SynthesisOptions ro;
  ro.road_class = 'C';
  ro.length_m = 5100;
  ro.seed = 3;
  vehicle::SimulationOptions so;
  vehicle::SpeedProfile sp;
  sp.x_m = (Vec(9) << 0, 400, 840, 1700, 2140, 3000, 3180, 4000, 5100).finished();
  sp.speed_m_per_s = (Vec(9) << 8, 8, 30, 30, 8, 8, 20, 20, 8).finished();
  so.speed_profile = sp;
  so.duration_s = 0;
  vehicle::Run r = vehicle::Simulate(vehicle::DefaultJeep(), road::SynthesizeRoad(ro), so);
  long n = r.x_m.size();
  while (n > 2 && r.x_m(n - 1) > r.x_m(0) + 5000) --n;
  r.t_s.conservativeResize(n);
  r.x_m.conservativeResize(n);
  r.speed_m_per_s.conservativeResize(n);
  r.acc.conservativeResize(n, Eigen::NoChange);
  r.road.conservativeResize(n, Eigen::NoChange);
  return r;
}

}  // namespace roadprof::bench
