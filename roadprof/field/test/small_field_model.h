#pragma once
// Fixtures the field network's tests share: a drive of the built-in jeep,
// a small network trained on two of them in a few seconds (for tests that
// compare two paths of one estimate, not its accuracy) and a run several
// estimate blocks long at a changing speed.
#include <cstdint>

#include "roadprof/common/types.h"
#include "roadprof/field/field_model.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::field {

// The jeep over a synthesised road of `road_class` at a constant speed.
inline vehicle::Run JeepDrive(char road_class, std::uint64_t seed, double speed_m_per_s,
                              double length_m) {
  road::SynthesisOptions s;
  s.road_class = road_class;
  s.length_m = length_m;
  s.seed = seed;
  vehicle::SimulationOptions o;
  o.speed_m_per_s = speed_m_per_s;
  return vehicle::Simulate(vehicle::DefaultJeep(), road::SynthesizeRoad(s), o);
}

// Four hidden neurons, input delays -10, 0, 10, three epochs on 300 m of
// class C at 12 m/s and of class D at 26 m/s.
inline FieldTrainResult TrainSmallFieldModel() {
  const vehicle::Run a = JeepDrive('C', 11, 12, 300), b = JeepDrive('D', 12, 26, 300);
  FieldTrainOptions o;
  o.narx.hidden = {4};
  o.narx.input_delays = {-10, 0, 10};
  o.narx.feedback_delays = {};
  o.narx.epochs = 3;
  return TrainField({&a, &b}, {"a", "b"}, o);
}

// 2.6 km of class C at 10 -> 28 -> 12 -> 20 m/s: more than five blocks of
// 4096 grid points.
inline vehicle::Run BlocksTestRun() {
  road::SynthesisOptions rs;
  rs.road_class = 'C';
  rs.length_m = 2500;
  rs.seed = 21;
  vehicle::SimulationOptions so;
  vehicle::SpeedProfile sp;
  sp.x_m = (Vec(4) << 0, 600, 1400, 2600).finished();
  sp.speed_m_per_s = (Vec(4) << 10, 28, 12, 20).finished();
  so.speed_profile = sp;
  return vehicle::Simulate(vehicle::DefaultJeep(), road::SynthesizeRoad(rs), so);
}

}  // namespace roadprof::field
