// Calibration: a known answer (a run simulated with a jeep that differs
// from the file, calibrated from the file), and the inputs it refuses.
#include "roadprof/calibrate/calibrate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "roadprof/common/error.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/variant.h"

namespace roadprof::calibrate {
namespace {

road::RoadProfile Reference(double length_m, std::uint64_t seed, char cls = 'C') {
  road::SynthesisOptions o;
  o.road_class = cls;
  o.length_m = length_m;
  o.seed = seed;
  return road::SynthesizeRoad(o);
}

TEST(CalibrateTest, ParseFreeNamesTheUnknownParameter) {
  const auto jeep = vehicle::DefaultJeep();
  const auto set = vehicle::PaperSevenSensors(jeep);
  EXPECT_EQ(ParseFree("default", jeep, set, "--free").size(), 11u);
  EXPECT_EQ(ParseFree("sprung_mass,delay", jeep, set, "--free").size(), 8u);
  try {
    ParseFree("sprung_mass,spring_middle", jeep, set, "--free");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "--free");
    EXPECT_NE(e.bare_message().find("spring_middle"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseFree("cg_x,cg_x", jeep, set, "--free"), InputError);
}

TEST(CalibrateTest, StartValuesGiveTheStartVehicle) {
  const auto jeep = vehicle::DefaultJeep();
  const auto specs = ParseFree("default", jeep, vehicle::PaperSevenSensors(jeep), "free");
  Vec v(static_cast<Eigen::Index>(specs.size()));
  for (size_t k = 0; k < specs.size(); ++k) v[static_cast<Eigen::Index>(k)] = specs[k].start;
  const auto q = ApplyParameters(jeep, specs, v);
  EXPECT_NEAR(q.front.load_mass_kg, jeep.front.load_mass_kg, 1e-9);
  EXPECT_NEAR(q.rear.load_mass_kg, jeep.rear.load_mass_kg, 1e-9);
  EXPECT_NEAR(q.front.bump_travel_m, jeep.front.bump_travel_m, 1e-12);
  EXPECT_EQ(q.front.spring, jeep.front.spring);
}

// A run of the jeep loaded, with worn dampers, softer tyres, a stiffer
// front spring and tyres that envelop over 12 cm, over a class C reference
// at 15 m/s with sensor noise 0.05 m/s^2; calibrated from the plain jeep.
// The payload's own inertia adds 0.6 % to the pitch inertia, which the
// default free set holds: freed here, the model can be exact, and every
// parameter comes back within 3 sigma and 2 %. (With the default set the
// errors stay within 2 % -- measured: mass 0.2 %, tyre damping 1.7 % --
// but exceed 3 sigma: sigma says nothing of model error.)
TEST(CalibrateTest, RecoversAKnownVariant) {
  const auto jeep = vehicle::DefaultJeep();
  const auto set = vehicle::PaperSevenSensors(jeep);
  vehicle::Variant variant;
  variant.payload_kg = 150;
  variant.payload_x_m = -0.3;
  variant.tyre_stiffness_factor = 0.9;
  variant.damper_factor = 0.85;
  const auto loaded = vehicle::ApplyVariant(jeep, variant);
  const auto spring = ParseFree("spring_front,contact_length", loaded, set, "free");
  const auto truth = ApplyParameters(loaded, spring, (Vec(2) << 1.05, 0.12).finished());
  const double ms = vehicle::Statics(jeep).sprung_mass_kg;
  const std::map<std::string, double> expected = {
      {"sprung_mass", (ms + 150) / ms},
      {"cg_x", -0.3 * 150 / (ms + 150)},
      {"unsprung_front", 1},
      {"unsprung_rear", 1},
      {"spring_front", 1.05},
      {"spring_rear", 1},
      {"damper_front", 0.85},
      {"damper_rear", 0.85},
      {"tyre_stiffness", 0.9},
      {"tyre_damping", 1},
      {"contact_length", 0.12},
      {"pitch_inertia", loaded.pitch_inertia_kg_m2 / jeep.pitch_inertia_kg_m2}};
  const auto road = Reference(420, 11);
  vehicle::SimulationOptions o;
  o.speed_m_per_s = 15;
  o.noise_rms_m_per_s2 = 0.05;
  o.start_m = 10;
  o.duration_s = 400 / 15.0;
  const auto run = vehicle::Simulate(truth, road, o);
  CalibrationOptions co;
  co.threads = 2;
  co.free = "default,pitch_inertia";
  const auto s = Calibrate(jeep, set, run, road, co);
  EXPECT_EQ(s.parameters.size(), expected.size());
  EXPECT_EQ(s.identified.size(), expected.size()) << CalibrationReportMarkdown(s, {});
  EXPECT_NEAR(s.x_offset_m, 0, 0.003);
  for (const auto& p : s.parameters) {
    const double want = expected.at(p.spec.name);
    EXPECT_TRUE(p.identified) << p.spec.name;
    EXPECT_LE(std::abs(p.value - want), 3 * p.sigma)
        << p.spec.name << " " << p.value << " +- " << p.sigma << " want " << want;
    EXPECT_LE(std::abs(p.value - want),
              p.spec.name == "cg_x" || p.spec.name == "contact_length" ? 0.005 : 0.02 * want)
        << p.spec.name << " " << p.value;
  }
  for (const auto& c : s.channels) {
    EXPECT_LT(c.rms_after, 0.5 * c.rms_before) << c.column;
    EXPECT_GT(c.r_after, c.r_before) << c.column;
  }
  // The calibrated vehicle file reads back.
  const auto back = vehicle::ParseVehicleToml(CalibratedVehicleToml(s, {"test"}), "calibrated");
  EXPECT_NEAR(back.tyre.contact_length_m, s.vehicle.tyre.contact_length_m, 1e-12);
}

// A late time stamp (one sample, 5 ms, on acc_fl), a gain and a bias on
// acc_bounce, on the vehicle file's own vehicle: the sensor corrections
// alone (no simulation in their Jacobian columns).
TEST(CalibrateTest, RecoversSensorDelayGainAndBias) {
  const auto jeep = vehicle::DefaultJeep();
  const auto set = vehicle::PaperSevenSensors(jeep);
  const auto road = Reference(320, 5);
  vehicle::SimulationOptions o;
  o.speed_m_per_s = 15;
  auto run = vehicle::Simulate(jeep, road, o);
  const Eigen::Index n = run.acc.rows();
  const Vec fl = run.acc.col(0);
  run.acc.col(0).tail(n - 1) = fl.head(n - 1);
  run.acc.col(4) = 1.05 * run.acc.col(4).array() + 0.2;
  CalibrationOptions co;
  co.free = "delay.acc_fl,gain.acc_bounce,bias.acc_bounce";
  const auto s = Calibrate(jeep, set, run, road, co);
  ASSERT_EQ(s.identified.size(), 3u) << CalibrationReportMarkdown(s, {});
  EXPECT_NEAR(s.sensors[0].delay_s, 0.005, 2e-4);
  EXPECT_NEAR(s.sensors[4].gain, 1.05, 1e-3);
  EXPECT_NEAR(s.sensors[4].bias, 0.2, 1e-3);
  // No vehicle parameter was free.
  EXPECT_NEAR(s.vehicle.front.load_mass_kg, jeep.front.load_mass_kg, 1e-9);
  EXPECT_EQ(s.vehicle.front.damper, jeep.front.damper);
}

TEST(CalibrateTest, RefusesARunOffTheReference) {
  const auto jeep = vehicle::DefaultJeep();
  const auto set = vehicle::PaperSevenSensors(jeep);
  const auto road = Reference(300, 3);
  vehicle::SimulationOptions o;
  o.speed_m_per_s = 15;
  const auto run = vehicle::Simulate(jeep, road, o);
  road::RoadProfile elsewhere = road;
  elsewhere.x0_m = 1000;
  try {
    Calibrate(jeep, set, run, elsewhere, {}, {"run.csv", "ref.csv"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "run.csv");
    EXPECT_EQ(e.where().field, "x_m");
    EXPECT_NE(e.bare_message().find("does not overlap"), std::string::npos) << e.what();
  }
  // 60 m of overlap is too short.
  road::RoadProfile shifted = road;
  shifted.x0_m = 240;
  try {
    Calibrate(jeep, set, run, shifted, {}, {"run.csv", "ref.csv"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "x_m");
    EXPECT_NE(e.bare_message().find("too short"), std::string::npos) << e.what();
  }
}

// A road a thousand times smoother than class A under sensor noise of
// 0.5 m/s^2: the run shows no road.
TEST(CalibrateTest, RefusesARunTooSmoothForItsNoise) {
  const auto jeep = vehicle::DefaultJeep();
  const auto set = vehicle::PaperSevenSensors(jeep);
  road::RoadProfile road = Reference(400, 3, 'A');
  road.left_m *= 1e-3;
  road.right_m *= 1e-3;
  vehicle::SimulationOptions o;
  o.speed_m_per_s = 8;
  o.noise_rms_m_per_s2 = 0.5;
  const auto run = vehicle::Simulate(jeep, road, o);
  try {
    Calibrate(jeep, set, run, road, {}, {"run.csv", "ref.csv"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "run.csv");
    EXPECT_NE(e.bare_message().find("does not show the reference"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roadprof::calibrate
