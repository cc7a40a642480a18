#pragma once
// The run the long-run and stream tests share.
#include <cmath>
#include <cstdint>

#include "roadprof/common/rng.h"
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

// n rows of white-noise accelerations at 200 Hz, the speed 19 - 11
// cos(2e-4 k) m/s (8 to 30), x its integral, no road: a run several
// smoothing windows long that is quick to make, for tests that compare two
// paths of the same estimate rather than its accuracy.
inline vehicle::Run NoiseRunAtAChangingSpeed(long n, std::uint64_t seed = 11) {
  vehicle::Run r;
  r.t_s.resize(n);
  r.x_m.resize(n);
  r.speed_m_per_s.resize(n);
  r.acc.resize(n, 7);
  Rng rng(seed);
  double x = 0;
  for (long k = 0; k < n; ++k) {
    r.t_s[k] = static_cast<double>(k) / 200;
    r.speed_m_per_s[k] = 19 - 11 * std::cos(2e-4 * static_cast<double>(k));
    if (k > 0) x += 0.5 * (r.speed_m_per_s[k] + r.speed_m_per_s[k - 1]) / 200;
    r.x_m[k] = x;
    for (int c = 0; c < 7; ++c) r.acc(k, c) = rng.Normal();
  }
  return r;
}

}  // namespace roadprof::kalman
