// Tyre contact filter: the moving average over the contact
// length.
#include "roadprof/vehicle/tyre_contact.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "roadprof/common/error.h"
#include "roadprof/common/units.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/testing/roads.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

// Left track z(x), right track -z(x), from x0 = 10 m at 0.05 m.
road::RoadProfile Road(double length_m, const std::function<double(double)>& z) {
  return roadprof::testing::RoadFromFunctions(10, 0.05, length_m, z,
                                              [&](double x) { return -z(x); });
}

TEST(TyreContactTest, AveragesOutAWavelengthOfTheContactLength) {
  const double L = 0.2;
  const auto road = Road(50, [&](double x) { return 0.01 * std::sin(2 * kPi * x / L + 0.3); });
  const road::RoadProfile e = ContactFiltered(road, L);
  EXPECT_LT(e.left_m.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(e.right_m.cwiseAbs().maxCoeff(), 1e-12);
  // The windows stay on the road: L/2 = 2 samples off each end.
  EXPECT_DOUBLE_EQ(e.x0_m, road.x0_m + 0.1);
  EXPECT_EQ(e.size(), road.size() - 4);
  EXPECT_EQ(e.spacing_m, road.spacing_m);
}

TEST(TyreContactTest, PassesLongWavesWithTheSincResponseAndKeepsRampsExact) {
  // Wavelength 2 m, L = 0.25 m: amplitude x sinc(L / lambda) = 0.9745.
  const double L = 0.25, lambda = 2;
  const auto road = Road(40, [&](double x) { return std::sin(2 * kPi * x / lambda); });
  const road::RoadProfile e = ContactFiltered(road, L);
  const double want = std::sin(kPi * L / lambda) / (kPi * L / lambda);
  // Amplitude ratio as the RMS ratio over the same samples (19 whole
  // wavelengths). The road is its linear interpolant, which attenuates a
  // sine by about sinc^2(dx / lambda) = 0.998 more (the triangle's response).
  const double tri = std::pow(std::sin(kPi * 0.05 / lambda) / (kPi * 0.05 / lambda), 2);
  const Eigen::Index first = static_cast<Eigen::Index>(std::lround((e.x0_m - road.x0_m) / 0.05));
  const double ratio = e.left_m.head(760).norm() / road.left_m.segment(first, 760).norm();
  EXPECT_NEAR(ratio, want * tri, 2e-4);
  // A moving average leaves a straight road as it is.
  const auto ramp = Road(20, [](double x) { return 0.3 + 0.02 * x; });
  const road::RoadProfile r = ContactFiltered(ramp, 0.17);
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double x = r.x0_m + static_cast<double>(i) * r.spacing_m - ramp.x0_m;
    ASSERT_NEAR(r.left_m[i], 0.3 + 0.02 * x, 1e-13) << i;
  }
  EXPECT_THROW(ContactFiltered(Road(0.1, [](double) { return 0.0; }), 0.2), InputError);
}

TEST(TyreContactTest, TheModelRidesOverFeaturesShorterThanTheTyre) {
  // 5 mm corrugations of wavelength 0.2 m at 10 m/s (50 Hz): the point
  // contact shakes the wheels, a 0.2 m contact sees a flat road.
  const auto road = Road(80, [](double x) { return 0.005 * std::sin(2 * kPi * x / 0.2); });
  SimulationOptions o;
  o.speed_m_per_s = 10;
  VehicleParams p = DefaultJeep();
  const vehicle::Run point = Simulate(p, road, o);
  p.tyre.contact_length_m = 0.2;
  const vehicle::Run patch = Simulate(p, road, o);
  EXPECT_GT(point.acc.col(0).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LT(patch.acc.cwiseAbs().maxCoeff(), 1e-6);
  // The road columns stay the true road under the contact centre.
  EXPECT_GT(patch.road.col(0).cwiseAbs().maxCoeff(), 0.002);
  // The run starts with the rear contact patch on the road.
  EXPECT_NEAR(patch.x_m[0], road.x0_m + 0.1 + p.wheelbase_m, 1e-12);
}

TEST(TyreContactTest, VehicleFileKeyIsOptionalAndChecked) {
  const std::string jeep = io::ReadFile(std::string(ROADPROF_DATA_DIR) + "/vehicles/jeep.toml");
  EXPECT_EQ(ParseVehicleToml(jeep, "jeep.toml").tyre.contact_length_m, 0);
  const std::string key = "contact_length_m = 0\n";
  const auto at = jeep.find(key);
  ASSERT_NE(at, std::string::npos);
  std::string without = jeep, with = jeep, bad = jeep;
  without.replace(at, key.size(), "");
  with.replace(at, key.size(), "contact_length_m = 0.2\n");
  bad.replace(at, key.size(), "contact_length_m = -0.1\n");
  EXPECT_EQ(ParseVehicleToml(without, "j.toml"), DefaultJeep());
  EXPECT_EQ(ParseVehicleToml(with, "j.toml").tyre.contact_length_m, 0.2);
  try {
    ParseVehicleToml(bad, "j.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "tyre.contact_length_m");
    EXPECT_EQ(e.where().line,
              1 + static_cast<int>(std::count(jeep.begin(), jeep.begin() + at, '\n')));
  }
}

}  // namespace
}  // namespace roadprof::vehicle
