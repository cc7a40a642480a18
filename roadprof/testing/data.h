#pragma once
// Paths of the repository's data/ files, for tests: one name per file that
// several suites read. ROADPROF_DATA_DIR is the compile definition that
// roadprof_test gives every test target.
#include <string>
#include <string_view>

#include "roadprof/vehicle/params.h"

namespace roadprof::testing {

inline std::string DataFile(std::string_view relative) {
  return std::string(ROADPROF_DATA_DIR) + "/" + std::string(relative);
}

inline const std::string kProfile1 = DataFile("profile_1.txt");  // the measured profile
inline const std::string kCrgFixture =
    DataFile("roads/handmade_straight.crg");  // hand-written LRFI
inline const std::string kJeepToml = DataFile("vehicles/jeep.toml");
inline const std::string kSensorDir = DataFile("sensors/");

// The jeep as its vehicle file reads (the built-in defaults are tested equal).
inline vehicle::VehicleParams Jeep() { return vehicle::ReadVehicleToml(kJeepToml); }

}  // namespace roadprof::testing
