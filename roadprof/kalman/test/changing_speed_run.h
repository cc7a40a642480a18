#pragma once
// The run the long-run and stream tests share.
#include <cstdint>

#include "roadprof/common/types.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::kalman {

// The jeep over a class C road at a changing speed: 20 -> 8 -> 30 -> 14 m/s,
// ramps at about 1 m/s^2 with holds between (a survey's drive).
inline vehicle::Run ChangingSpeedRun(std::uint64_t seed, double length_m) {
  road::SynthesisOptions ro;
  ro.road_class = 'C';
  ro.length_m = length_m + 20;
  ro.n_min_cpm = 0.02;
  ro.n_max_cpm = 4;
  ro.seed = seed;
  vehicle::SimulationOptions so;
  vehicle::SpeedProfile sp;
  const double f = length_m / 3000;
  sp.x_m = (Vec(8) << 0, 300, 468, 800, 1237, 1700, 2100, 3000).finished() * f;
  sp.x_m(7) += 100;
  sp.speed_m_per_s = (Vec(8) << 20, 20, 8, 8, 30, 30, 14, 14).finished();
  so.speed_profile = sp;
  return vehicle::Simulate(vehicle::DefaultJeep(), road::SynthesizeRoad(ro), so);
}

}  // namespace roadprof::kalman
