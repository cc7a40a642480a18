// Vehicle variants: payload, tyre and damper factors.
#include "roadprof/vehicle/variant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "roadprof/common/error.h"
#include "roadprof/io/toml_file.h"
#include "roadprof/testing/cli.h"
#include "roadprof/vehicle/model.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

using roadprof::testing::RunCli;

Variant Payload(double kg, double x = 0, double y = 0, double z = 0) {
  Variant v;
  v.payload_kg = kg;
  v.payload_x_m = x;
  v.payload_y_m = y;
  v.payload_z_m = z;
  return v;
}

TEST(VariantTest, IdentityIsTheVehicleItself) {
  EXPECT_EQ(ApplyVariant(DefaultJeep(), Variant{}), DefaultJeep());
}

TEST(VariantTest, PayloadAtTheCgAddsMassWithoutMovingTheCg) {
  const VehicleParams p = DefaultJeep();
  const VehicleParams q = ApplyVariant(p, Payload(150));
  const VehicleStatics s0 = Statics(p), s1 = Statics(q);
  EXPECT_NEAR(s1.sprung_mass_kg, s0.sprung_mass_kg + 150, 1e-9);
  EXPECT_NEAR(s1.total_mass_kg, s0.total_mass_kg + 150, 1e-9);
  EXPECT_NEAR(s1.sprung_cg_to_front_axle_m, s0.sprung_cg_to_front_axle_m, 1e-12);
  EXPECT_DOUBLE_EQ(q.pitch_inertia_kg_m2, p.pitch_inertia_kg_m2);
  EXPECT_DOUBLE_EQ(q.roll_inertia_kg_m2, p.roll_inertia_kg_m2);
  EXPECT_EQ(q.front.unsprung_mass_kg, p.front.unsprung_mass_kg);
  // The springs carry it: deflections grow, the stops stay put on the spring.
  EXPECT_GT(s1.spring_deflection_front_m, s0.spring_deflection_front_m);
  EXPECT_NEAR(q.front.bump_travel_m + s1.spring_deflection_front_m,
              p.front.bump_travel_m + s0.spring_deflection_front_m, 1e-12);
  EXPECT_NEAR(q.rear.rebound_travel_m - s1.spring_deflection_rear_m,
              p.rear.rebound_travel_m - s0.spring_deflection_rear_m, 1e-12);
}

TEST(VariantTest, PayloadForwardLoadsTheFrontAxleByTheLeverRule) {
  const VehicleParams p = DefaultJeep();
  const VehicleStatics s0 = Statics(p);
  const double m = 150, x = 0.5, L = p.wheelbase_m;
  const VehicleParams q = ApplyVariant(p, Payload(m, x));
  const double b = s0.sprung_cg_to_rear_axle_m, a = s0.sprung_cg_to_front_axle_m;
  EXPECT_NEAR(q.front.load_mass_kg - p.front.load_mass_kg, m * (b + x) / L, 1e-9);
  EXPECT_NEAR(q.rear.load_mass_kg - p.rear.load_mass_kg, m * (a - x) / L, 1e-9);
  // The sprung CG moves forward by m x / (m_s + m).
  const VehicleStatics s1 = Statics(q);
  EXPECT_NEAR(s0.sprung_cg_to_front_axle_m - s1.sprung_cg_to_front_axle_m,
              m * x / (s0.sprung_mass_kg + m), 1e-12);
  // Parallel axis: a point mass at distance r adds m_s m / (m_s + m) r^2
  // about the new CG (r = 0.5 in pitch and yaw, 0 in roll).
  const double reduced = s0.sprung_mass_kg * m / (s0.sprung_mass_kg + m);
  EXPECT_NEAR(q.pitch_inertia_kg_m2 - p.pitch_inertia_kg_m2, reduced * x * x, 1e-9);
  EXPECT_NEAR(q.yaw_inertia_kg_m2 - p.yaw_inertia_kg_m2, reduced * x * x, 1e-9);
  EXPECT_DOUBLE_EQ(q.roll_inertia_kg_m2, p.roll_inertia_kg_m2);
  // Height and lateral position enter the inertias only.
  const VehicleParams h = ApplyVariant(p, Payload(m, 0, 0.2, 0.4));
  EXPECT_NEAR(h.pitch_inertia_kg_m2 - p.pitch_inertia_kg_m2, reduced * 0.16, 1e-9);
  EXPECT_NEAR(h.roll_inertia_kg_m2 - p.roll_inertia_kg_m2, reduced * 0.2, 1e-9);
  EXPECT_NEAR(Statics(h).sprung_cg_to_front_axle_m, s0.sprung_cg_to_front_axle_m, 1e-12);
  // A negative payload (an unloaded vehicle) reverses it.
  const VehicleParams u = ApplyVariant(p, Payload(-100, 0.5));
  EXPECT_NEAR(u.front.load_mass_kg - p.front.load_mass_kg, -100 * (b + x) / L, 1e-9);
}

TEST(VariantTest, ModesMoveTheExpectedWay) {
  // With linear springs and the payload at the CG the stiffness matrix stays
  // and the mass matrix grows, so no natural frequency can rise (Rayleigh);
  // the body's fall. (The jeep's progressive rear spring stiffens under
  // load, which can lift its roll mode.)
  VehicleParams p = DefaultJeep();
  p.rear.spring = {{0.0, 0.35}, {0.0, 0.35 * 55720}};
  const double ms = Statics(p).sprung_mass_kg;
  const auto f0 = LinearModel(p).UndampedFrequenciesHz();
  const auto heavy = LinearModel(ApplyVariant(p, Payload(0.15 * ms))).UndampedFrequenciesHz();
  const auto light = LinearModel(ApplyVariant(p, Payload(-0.15 * ms))).UndampedFrequenciesHz();
  for (int i = 0; i < kNumDof; ++i) {
    EXPECT_LE(heavy[i], f0[i] * (1 + 1e-12)) << i;
    EXPECT_GE(light[i], f0[i] * (1 - 1e-12)) << i;
  }
  // Body pitch and bounce (the 1st and 3rd, coupled) fall, by less than
  // 1/sqrt(1.15) (bounce alone would fall by that; the pitch inertia did not
  // change); roll (2nd) hardly moves: its inertia did not change either.
  for (int i : {0, 2}) {
    EXPECT_LT(heavy[i], f0[i] * 0.99) << i;
    EXPECT_GT(heavy[i], f0[i] / std::sqrt(1.15) * 0.999) << i;
  }
  EXPECT_NEAR(heavy[1], f0[1], 0.01 * f0[1]);
  // The jeep itself: its lowest mode falls under a 15 % payload too.
  const VehicleParams jeep = DefaultJeep();
  EXPECT_LT(LinearModel(ApplyVariant(jeep, Payload(0.15 * ms))).Modes()[0].natural_frequency_hz,
            LinearModel(jeep).Modes()[0].natural_frequency_hz);
  // Stiffer tyres: every frequency rises, the axle modes most.
  Variant stiff;
  stiff.tyre_stiffness_factor = 1.2;
  const auto ft = LinearModel(ApplyVariant(jeep, stiff)).UndampedFrequenciesHz();
  const auto fj = LinearModel(jeep).UndampedFrequenciesHz();
  for (int i = 0; i < kNumDof; ++i) EXPECT_GT(ft[i], fj[i]) << i;
  EXPECT_GT(ft[3] / fj[3], 1.05);
  EXPECT_NEAR(Statics(ApplyVariant(jeep, stiff)).tyre_deflection_front_m,
              Statics(jeep).tyre_deflection_front_m / 1.2, 1e-12);
  // Firmer dampers: every mode better damped; the body modes nearly in
  // proportion (their damping is mostly the dampers').
  Variant firm;
  firm.damper_factor = 1.3;
  const VehicleParams f = ApplyVariant(jeep, firm);
  const auto m0 = LinearModel(jeep).Modes(), m1 = LinearModel(f).Modes();
  ASSERT_EQ(m0.size(), m1.size());
  for (std::size_t i = 0; i < m0.size(); ++i) EXPECT_GT(m1[i].damping_ratio, m0[i].damping_ratio);
  EXPECT_NEAR(m1[0].damping_ratio / m0[0].damping_ratio, 1.3, 0.05);
  EXPECT_DOUBLE_EQ(f.rear.damper.force_N[0], 1.3 * jeep.rear.damper.force_N[0]);
}

// The static working point is recomputed: the variant starts in equilibrium
// on a flat road and stays there.
TEST(VariantTest, VariantIsInEquilibriumOnAFlatRoad) {
  road::RoadProfile flat;
  flat.spacing_m = 0.05;
  flat.left_m = Vec::Constant(2001, 0.02);
  flat.right_m = Vec::Constant(2001, -0.01);
  Variant v = Payload(200, -0.4, 0.3, 0.5);
  v.tyre_stiffness_factor = 0.9;
  v.damper_factor = 1.2;
  const VehicleParams q = ApplyVariant(DefaultJeep(), v);
  const RideModel model(q);
  const State s = model.Equilibrium(RoadInput{});
  for (int i = 0; i < kNumDof; ++i) EXPECT_NEAR(s[i], 0, 1e-12) << DofName(i);
  const vehicle::Run run = Simulate(q, flat, SimulationOptions{});
  EXPECT_LT(run.acc.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(VariantTest, BadVariantsAreRefused) {
  const VehicleParams p = DefaultJeep();
  auto field = [&](const Variant& v) {
    try {
      ApplyVariant(p, v);
    } catch (const InputError& e) {
      return e.where().field;
    }
    return std::string("accepted");
  };
  const double ms = Statics(p).sprung_mass_kg;
  EXPECT_EQ(field(Payload(-0.5 * ms)), "accepted");
  EXPECT_EQ(field(Payload(-0.51 * ms)), "payload_kg");
  EXPECT_EQ(field(Payload(NAN)), "payload_kg");
  EXPECT_EQ(field(Payload(2000)), "payload_kg");     // on the bump stops
  EXPECT_EQ(field(Payload(300, 8)), "payload_x_m");  // lifts the rear axle
  Variant t;
  t.tyre_stiffness_factor = 0.1;
  EXPECT_EQ(field(t), "tyre_stiffness_factor");
  Variant d;
  d.damper_factor = 0;
  EXPECT_EQ(field(d), "damper_factor");
}

TEST(VariantTest, SpecsParseAndBadSpecsNameTheFlag) {
  EXPECT_EQ(ParseVariantSpec("150@-0.3"), Payload(150, -0.3));
  EXPECT_EQ(ParseVariantSpec("+150"), Payload(150));
  EXPECT_EQ(ParseVariantSpec("-80@0.2,0.1,0.5"), Payload(-80, 0.2, 0.1, 0.5));
  EXPECT_EQ(ParseVariantSpec("", 0.9, 1.1).tyre_stiffness_factor, 0.9);
  for (const char* bad :
       {"abc", "150@", "@1", "150@1,2", "150@1,2,3,4", "150@a", "150 kg", "150@-0.3@1", "1e999"}) {
    try {
      ParseVariantSpec(bad);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().field, "--payload") << bad;
    }
  }
  try {
    ParseVariantSpec("", 1, -1);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "--damper-factor");
  }
}

TEST(VariantTest, TomlTableReadsAndRefusesUnknownKeys) {
  const toml::table t = io::ParseTomlText(
      "[variant]\npayload_kg = 150\npayload_x_m = -0.3\ndamper_factor = 1.1\n", "s.toml");
  const Variant v = ReadVariantToml(*t["variant"].as_table(), "s.toml", "variant");
  Variant want = Payload(150, -0.3);
  want.damper_factor = 1.1;
  EXPECT_EQ(v, want);
  auto where = [](const std::string& text) {
    const toml::table t = io::ParseTomlText(text, "s.toml");
    try {
      ReadVariantToml(*t["variant"].as_table(), "s.toml", "variant");
    } catch (const InputError& e) {
      return e.where().file + ":" + std::to_string(e.where().line) + ":" + e.where().field;
    }
    return std::string("accepted");
  };
  EXPECT_EQ(where("[variant]\npayload_kg = 1\npayload_kgs = 2\n"), "s.toml:3:variant.payload_kgs");
  EXPECT_EQ(where("[variant]\n\ntyre_stiffness_factor = 9\n"),
            "s.toml:3:variant.tyre_stiffness_factor");
  EXPECT_EQ(where("[variant]\npayload_kg = \"a\"\n"), "s.toml:2:variant.payload_kg");
}

TEST(VehicleCliTest, PrintsAVariantsStaticsAndModes) {
  const auto r = RunCli({"vehicle", "--payload", "150@-0.3", "--tyre-factor", "0.9"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("variant: +150 kg at x -0.3 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("axle loads front 827.0 -> "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("total mass 1760.0 kg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("body bounce"), std::string::npos);
  const auto bad = RunCli({"vehicle", "--payload", "150@x"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--payload"), std::string::npos) << bad.err;
  const auto much = RunCli({"vehicle", "--payload", "-1000"});
  EXPECT_EQ(much.exit_code, 2);
  EXPECT_NE(much.err.find("--payload"), std::string::npos) << much.err;
  EXPECT_NE(RunCli({"simulate", "--help"}).out.find("--damper-factor"), std::string::npos);
}

TEST(SimulateCliTest, DrivesAVariant) {
  roadprof::testing::TempDir dir;
  std::string road = "x_m,left_m,right_m\n";
  for (int i = 0; i <= 1200; ++i)
    road += std::to_string(i * 0.05) + "," + std::to_string(0.01 * std::sin(i * 0.05)) + ",0\n";
  dir.Write("road.csv", road);
  const auto base = RunCli(
      {"simulate", "--road", dir.File("road.csv"), "--speed", "20", "--out", dir.File("a.csv")});
  ASSERT_EQ(base.exit_code, 0) << base.err;
  const auto r = RunCli({"simulate", "--road", dir.File("road.csv"), "--speed", "20", "--payload",
                         "150@-0.3", "--damper-factor", "1.2", "--out", dir.File("b.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const vehicle::Run a = ReadRunCsv(dir.File("a.csv")), b = ReadRunCsv(dir.File("b.csv"));
  EXPECT_EQ(a.road, b.road);
  EXPECT_GT((a.acc - b.acc).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_NE(roadprof::testing::Slurp(dir.File("b.csv")).find("+150 kg at x -0.3 m"),
            std::string::npos);
  const auto bad = RunCli({"simulate", "--road", dir.File("road.csv"), "--payload", "5000", "--out",
                           dir.File("c.csv")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--payload"), std::string::npos) << bad.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("c.csv")));
}

}  // namespace
}  // namespace roadprof::vehicle
