#pragma once
// The --sensors flag of simulate and estimate: the sensor file a user has
// (vehicle/sensors.h, docs/sensors.md). Without it, the seven channels of
// the paper, unchanged.
#include <string>

#include "roadprof/io/fields.h"

namespace roadprof::cli {

struct SensorFlags {
  std::string sensors;  // sensor TOML file; empty: the seven channels
  template <class V>
  void VisitFields(V& v) {
    v(io::FieldInfo{.key = "sensors",
                    .help = "Sensor TOML file (docs/sensors.md): the run's channels, where they "
                            "are mounted and their noise; default: the seven channels of the paper",
                    .scope = io::kOnCommandLine},
      sensors);
  }
};

}  // namespace roadprof::cli
