#include "roadprof/vehicle/params.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "roadprof/common/error.h"
#include "roadprof/common/units.h"
#include "roadprof/testing/data.h"
#include "roadprof/vehicle/force_elements.h"

namespace roadprof::vehicle {
namespace {

using roadprof::testing::kJeepToml;

TEST(ParamsTest, BuiltInDefaultEqualsTheJeepFile) {
  const VehicleParams file = ReadVehicleToml(kJeepToml);
  EXPECT_TRUE(file == DefaultJeep());
}

TEST(ParamsTest, DefaultHonoursTable4) {
  const VehicleParams p = DefaultJeep();
  EXPECT_NO_THROW(p.Validate());
  EXPECT_DOUBLE_EQ(p.total_mass_kg(), 1610.0);
  EXPECT_DOUBLE_EQ(p.wheelbase_m, 2.28);
  const VehicleStatics s = Statics(p);
  // The axle loads fix the whole vehicle's CG: 2.28 * 783 / 1610 behind the front axle.
  EXPECT_NEAR(s.cg_to_front_axle_m, 2.28 * 783.0 / 1610.0, 1e-12);
  // Loads balance: wheel loads carry the whole weight, springs the sprung weight.
  EXPECT_NEAR(2 * (s.wheel_load_front_N + s.wheel_load_rear_N), 1610 * kGravity_m_per_s2, 1e-9);
  EXPECT_NEAR(2 * (s.spring_load_front_N + s.spring_load_rear_N),
              s.sprung_mass_kg * kGravity_m_per_s2, 1e-9);
  // Moments of the sprung loads about the sprung CG cancel.
  EXPECT_NEAR(s.spring_load_front_N * s.sprung_cg_to_front_axle_m -
                  s.spring_load_rear_N * s.sprung_cg_to_rear_axle_m,
              0.0, 1e-9);
  // Front spring linear 22 500 N/m.
  EXPECT_NEAR(s.spring_rate_front_N_per_m, 22500, 1e-9);
  EXPECT_NEAR(s.spring_deflection_front_m, s.spring_load_front_N / 22500, 1e-12);
  EXPECT_NEAR(s.tyre_deflection_front_m, s.wheel_load_front_N / 220e3, 1e-15);
}

// Table 4's 55 720 N/m is the rear spring's mean slope over the
// working range 0-140 mm and its rate at the static point.
TEST(ParamsTest, RearSpringIsProgressiveWithMeanSlope55720) {
  const VehicleParams p = DefaultJeep();
  const PiecewiseLinearCurve c(p.rear.spring);
  EXPECT_NEAR((c(0.14) - c(0.0)) / 0.14, 55720.0, 0.001 * 55720.0);
  EXPECT_NEAR(Statics(p).spring_rate_rear_N_per_m, 55720.0, 0.001 * 55720.0);
  // The other reading (kept for the sensitivity row): mean secant F(d)/d.
  const VehicleParams o =
      ReadVehicleToml(std::string(ROADPROF_DATA_DIR) + "/vehicles/jeep_other_reading.toml");
  const PiecewiseLinearCurve co(o.rear.spring);
  const int n = 100000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double d = 0.14 * (i + 0.5) / n;
    sum += co(d) / d;
  }
  EXPECT_NEAR(sum / n, 55720.0, 0.005 * 55720.0);
  EXPECT_NEAR(Statics(o).spring_rate_rear_N_per_m, 70250.0, 1.0);
  // Progressive: every segment stiffer than the one before.
  for (std::size_t i = 1; i + 1 < p.rear.spring.x.size(); ++i)
    EXPECT_GT(c.Slope(p.rear.spring.x[i]), c.Slope(p.rear.spring.x[i - 1]));
}

TEST(ParamsTest, DampersAreAsymmetricAndDigressive) {
  const VehicleParams p = DefaultJeep();
  for (const AxleParams* a : {&p.front, &p.rear}) {
    const PiecewiseLinearCurve d(a->damper);
    for (double v : {0.05, 0.15, 0.4, 1.0}) EXPECT_GT(-d(-v), 1.5 * d(v)) << v;  // rebound stiffer
    EXPECT_GT(d.Slope(0.01), 1.5 * d.Slope(0.6));    // digressive in bump, to 50 %
    EXPECT_GT(d.Slope(-0.01), 1.5 * d.Slope(-0.6));  // and in rebound
    EXPECT_NEAR(d.Slope(0.6), 0.5 * d.Slope(0.01), 1e-9 * d.Slope(0.01));
  }
}

TEST(ParamsTest, LinearisedKeepsTheStaticState) {
  const VehicleParams p = DefaultJeep();
  const VehicleStatics a = Statics(p), b = Statics(Linearised(p));
  EXPECT_NEAR(a.spring_deflection_rear_m, b.spring_deflection_rear_m, 1e-12);
  EXPECT_NEAR(a.spring_rate_rear_N_per_m, b.spring_rate_rear_N_per_m, 1e-6);
  EXPECT_NEAR(a.damper_rate_front_N_s_per_m, b.damper_rate_front_N_s_per_m, 1e-9);
  EXPECT_NO_THROW(Linearised(p).Validate());
}

std::string JeepText() {
  std::ifstream in(kJeepToml);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void ExpectRefused(const std::string& from, const std::string& to, int line,
                   const std::string& field) {
  std::string text = JeepText();
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  try {
    ParseVehicleToml(text, "v.toml");
    FAIL() << "accepted " << to;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "v.toml");
    EXPECT_EQ(e.where().field, field) << e.what();
    if (line > 0) {
      EXPECT_EQ(e.where().line, line) << e.what();
    }
  }
}

int LineOf(const std::string& needle) {
  const std::string text = JeepText();
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

TEST(ParamsTest, BadValuesAreRefusedNamingFileLineAndKey) {
  ExpectRefused("unsprung_mass_kg = 115", "unsprung_mass_kg = -3", LineOf("unsprung_mass_kg = 115"),
                "front.unsprung_mass_kg");
  ExpectRefused("unsprung_mass_kg = 125", "unsprung_mass_kg = 900",
                LineOf("unsprung_mass_kg = 125"), "rear.unsprung_mass_kg");
  ExpectRefused("wheelbase_m = 2.28", "wheelbase_m = 0", LineOf("wheelbase_m"), "body.wheelbase_m");
  ExpectRefused("stiffness_N_per_m = 220e3", "stiffness_N_per_m = -1",
                LineOf("stiffness_N_per_m = 220e3"), "tyre.stiffness_N_per_m");
  ExpectRefused("spring_force_N = [0.0, 7875.0]", "spring_force_N = [0.0, 7875.0, 9000.0]",
                LineOf("spring_force_N = [0.0, 7875.0]"), "front.spring_force_N");
  ExpectRefused("[0, 705.0, 1546.5", "[0, 705.0, 500.0", LineOf("[0, 705.0, 1546.5"),
                "rear.spring_force_N");
  ExpectRefused("spring_force_N = [0.0, 7875.0]", "spring_force_N = [0.0, 2000.0]",
                LineOf("spring_force_N = [0.0, 7875.0]"), "front.spring_force_N");  // static load
  ExpectRefused("[-1831.25, -732.5, 0, 292.5", "[-1831.25, -732.5, 10, 292.5",
                LineOf("[-1831.25, -732.5"), "front.damper_force_N");
  ExpectRefused("[-1.0, -0.25, 0.0, 0.25, 1.0]", "[0.0, 0.1, 0.2, 0.3, 1.0]",
                LineOf("[-1.0, -0.25, 0.0"), "front.damper_velocity_m_per_s");
  ExpectRefused("track_m = 1.45", "track_m = 1.45\nmass_kg = 3", LineOf("track_m = 1.45") + 1,
                "front.mass_kg");  // unknown key
  ExpectRefused("spring_spacing_m = 1.0", "spring_spacing_m = 2.0",
                LineOf("spring_spacing_m = 1.0"), "front.spring_spacing_m");
  ExpectRefused("bump_travel_m = 0.09", "", 0, "front");  // missing key
}

// Every field changed from the jeep's, so that a field the writer or the
// reader forgot shows.
VehicleParams EveryFieldChanged() {
  VehicleParams p = DefaultJeep();
  p.name = "changed \"van\"";
  p.wheelbase_m = 2.5;
  p.pitch_inertia_kg_m2 = 2000;
  p.roll_inertia_kg_m2 = 600;
  p.yaw_inertia_kg_m2 = 2500;
  for (AxleParams* a : {&p.front, &p.rear}) {
    a->load_mass_kg += 10;
    a->unsprung_mass_kg += 1;
    a->roll_inertia_kg_m2 += 1;
    a->track_m += 0.01;
    a->spring_spacing_m += 0.01;
    a->damper_spacing_m += 0.01;
    a->spring.force_N.back() += 100;
    a->spring.x.back() += 0.01;
    a->damper.force_N.back() += 1;
    a->damper.x.back() += 0.1;
    a->bump_travel_m += 0.001;
    a->rebound_travel_m += 0.001;
  }
  p.tyre.stiffness_N_per_m = 250e3;
  p.tyre.damping_N_s_per_m = 200;
  p.tyre.lift_off = false;
  p.tyre.contact_length_m = 0.2;
  p.stops.bump_stiffness_N_per_m = 1e5;
  p.stops.rebound_stiffness_N_per_m = 3e5;
  p.Validate();
  return p;
}

TEST(ParamsTest, TomlAndJsonWriteEveryFieldAndReadItBack) {
  const VehicleParams p = EveryFieldChanged();
  EXPECT_TRUE(ParseVehicleToml(VehicleToToml(p), "v.toml") == p) << VehicleToToml(p);
  EXPECT_TRUE(VehicleFromJson(VehicleToJson(p), "v.json") == p) << VehicleToJson(p).dump(1);
  // The jeep file, written by hand, and its writer's copy read alike.
  EXPECT_TRUE(ParseVehicleToml(VehicleToToml(DefaultJeep()), "v.toml") ==
              ReadVehicleToml(kJeepToml));
}

// `roadprof vehicle --json`'s layout: the body's keys at the top, each curve
// an object {x, force_N}.
TEST(ParamsTest, JsonLayoutKeepsTheBodyAtTheTopAndCurvesAsObjects) {
  const nlohmann::json j = VehicleToJson(DefaultJeep());
  EXPECT_EQ(j["wheelbase_m"], 2.28);
  EXPECT_FALSE(j.contains("body"));
  EXPECT_EQ(j["front"]["spring"]["force_N"][1], 7875.0);
  EXPECT_EQ(j["rear"]["damper"]["x"].size(), 5u);
  EXPECT_EQ(j["tyre"]["lift_off"], true);
  EXPECT_EQ(j["stops"].size(), 2u);
  EXPECT_EQ(j.size(), 9u);  // name, 4 body keys, front, rear, tyre, stops
  nlohmann::json bad = j;
  bad["front"]["track_m"] = 40;
  try {
    VehicleFromJson(bad, "v.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "front.track_m");
    EXPECT_EQ(e.bare_message(), "must be in (0.3, 4] m, got 40");
  }
}

}  // namespace
}  // namespace roadprof::vehicle
