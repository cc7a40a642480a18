// Variable speed: the speed profile, the exact kinematics it
// gives, and runs driven under it.
#include "roadprof/vehicle/speed_profile.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/common/units.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/roads.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::TempDir;

SpeedProfile Profile(std::initializer_list<double> x, std::initializer_list<double> v) {
  SpeedProfile p;
  p.x_m = Eigen::Map<const Vec>(x.begin(), static_cast<Eigen::Index>(x.size()));
  p.speed_m_per_s = Eigen::Map<const Vec>(v.begin(), static_cast<Eigen::Index>(v.size()));
  return p;
}

// A smooth but not trivial road: two sines per track, wavelengths 3.7 to
// 11 m (no two wheels see the same thing).
road::RoadProfile SineRoad(double length_m) {
  return roadprof::testing::RoadFromFunctions(
      0, 0.05, length_m,
      [](double x) {
        return 0.01 * std::sin(2 * kPi * x / 7.3) + 0.004 * std::sin(2 * kPi * x / 3.7);
      },
      [](double x) {
        return 0.01 * std::cos(2 * kPi * x / 11.0) + 0.004 * std::sin(2 * kPi * x / 4.1);
      });
}

// The road's left track, linear between samples (as the simulation reads it).
double LeftAt(const road::RoadProfile& r, double x) {
  const double u = (x - r.x0_m) / r.spacing_m;
  const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(u), r.size() - 2);
  const double f = u - static_cast<double>(i);
  return r.left_m[i] + f * (r.left_m[i + 1] - r.left_m[i]);
}

TEST(SpeedProfileTest, IsLinearBetweenRowsAndHeldOutside) {
  const SpeedProfile p = Profile({0, 100, 300}, {8, 25, 12});
  p.Validate();
  EXPECT_DOUBLE_EQ(p.At(-5), 8);
  EXPECT_DOUBLE_EQ(p.At(50), 16.5);
  EXPECT_DOUBLE_EQ(p.At(200), 18.5);
  EXPECT_DOUBLE_EQ(p.At(400), 12);
}

TEST(SpeedProfileTest, BadProfilesAreRefused) {
  auto field_of = [](const SpeedProfile& p) {
    try {
      p.Validate();
    } catch (const InputError& e) {
      return e.where().field;
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of(Profile({0}, {10})), "x_m");
  EXPECT_EQ(field_of(Profile({0, 0}, {10, 10})), "x_m");
  EXPECT_EQ(field_of(Profile({0, 1}, {10, 0})), "speed_m_per_s");
  EXPECT_EQ(field_of(Profile({0, 1}, {-1, 10})), "speed_m_per_s");
  EXPECT_EQ(field_of(Profile({0, 1}, {10, 101})), "speed_m_per_s");
  EXPECT_EQ(field_of(Profile({0, 1}, {10, NAN})), "speed_m_per_s");
}

TEST(SpeedProfileTest, CsvErrorsNameFileLineAndField) {
  TempDir dir;
  const SpeedProfile p =
      ReadSpeedProfileCsv(dir.Write("ok.csv", "# a drive\nx_m,speed_m_per_s\n0,8\n100,25\n"));
  EXPECT_EQ(p.x_m.size(), 2);
  EXPECT_DOUBLE_EQ(p.At(50), 16.5);
  auto where = [&](const std::string& name, const std::string& text) {
    const std::string path = dir.Write(name, text);
    try {
      ReadSpeedProfileCsv(path);
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, path);
      return e.where().field + ":" + std::to_string(e.where().line);
    }
    return std::string("accepted");
  };
  EXPECT_EQ(where("zero.csv", "x_m,speed_m_per_s\n0,8\n10,0\n"), "speed_m_per_s:3");
  EXPECT_EQ(where("neg.csv", "# c\nx_m,speed_m_per_s\n0,-8\n10,9\n"), "speed_m_per_s:3");
  EXPECT_EQ(where("dec.csv", "x_m,speed_m_per_s\n0,8\n10,9\n5,9\n"), "x_m:4");
  EXPECT_EQ(where("one.csv", "x_m,speed_m_per_s\n0,8\n"), "x_m:2");
  EXPECT_EQ(where("col.csv", "x_m,v\n0,8\n1,8\n"), "speed_m_per_s:1");
  EXPECT_EQ(where("nan.csv", "x_m,speed_m_per_s\n0,8\n1,nan\n"), "speed_m_per_s:3");
}

TEST(SpeedProfileTest, ShippedDriveReads) {
  const SpeedProfile p =
      ReadSpeedProfileCsv(std::string(ROADPROF_DATA_DIR) + "/drives/accelerate_brake.csv");
  EXPECT_DOUBLE_EQ(p.At(150), 25);
  EXPECT_DOUBLE_EQ(p.At(0), 8);
  EXPECT_DOUBLE_EQ(p.At(1000), 12);
}

TEST(DriveKinematicsTest, IsTheExactSolutionOfDxDtEqualsVOfX) {
  const SpeedProfile p = Profile({-10, 100, 300, 400}, {8, 25, 12, 12});
  const DriveKinematics d(5.0, p);
  EXPECT_DOUBLE_EQ(d.PositionAt(0), 5.0);
  EXPECT_DOUBLE_EQ(d.SpeedAt(0), p.At(5.0));
  // The speed at every instant is the profile's at the position then, and
  // TimeAt inverts PositionAt.
  for (double t = 0; t < 20; t += 0.37) {
    const double x = d.PositionAt(t);
    EXPECT_NEAR(d.SpeedAt(t), p.At(x), 1e-12 * 25) << t;
    EXPECT_NEAR(d.TimeAt(x), t, 1e-12 * 20) << t;
  }
  // dx/dt = v by a central difference.
  for (double t = 0.1; t < 20; t += 0.71) {
    const double h = 1e-4;
    EXPECT_NEAR((d.PositionAt(t + h) - d.PositionAt(t - h)) / (2 * h), d.SpeedAt(t), 1e-6) << t;
  }
  // Constant speed: x0 + v t.
  const DriveKinematics c(2.28, 30.0);
  EXPECT_EQ(c.PositionAt(1.25), 2.28 + 30.0 * 1.25);
  EXPECT_EQ(c.TimeAt(62.28), (62.28 - 2.28) / 30.0);
}

// a run at 8 -> 25 -> 12 m/s.
TEST(VariableSpeedTest, DistanceIsTheIntegralOfSpeedAndTheRearLagsByTheWheelbase) {
  const VehicleParams params = DefaultJeep();
  const double wb = params.wheelbase_m;
  ASSERT_DOUBLE_EQ(wb, 2.28);
  const road::RoadProfile road = SineRoad(400);
  SimulationOptions o;
  o.speed_profile = Profile({0, 120, 300, 400}, {8, 25, 12, 12});
  const vehicle::Run run = Simulate(params, road, o);
  const Eigen::Index n = run.t_s.size();
  ASSERT_EQ(run.speed_m_per_s.size(), n);
  EXPECT_NEAR(run.x_m[0], wb, 1e-12);
  EXPECT_NEAR(run.x_m[n - 1], 400, 12.0 / 200);
  EXPECT_NEAR(run.speed_m_per_s.minCoeff(), o.speed_profile->At(wb), 1e-9);
  EXPECT_NEAR(run.speed_m_per_s.maxCoeff(), 25, 0.1);
  EXPECT_NEAR(run.speed_m_per_s[n - 1], 12, 1e-9);
  // x_m = x_m(0) + trapezoid integral of speed_m_per_s, to 1 mm everywhere.
  double x = run.x_m[0], worst = 0;
  for (Eigen::Index j = 1; j < n; ++j) {
    x += 0.5 * (run.speed_m_per_s[j - 1] + run.speed_m_per_s[j]) * (run.t_s[j] - run.t_s[j - 1]);
    worst = std::max(worst, std::abs(x - run.x_m[j]));
  }
  EXPECT_LT(worst, 1e-3);
  // The speed is the profile's at the front axle.
  for (Eigen::Index j = 0; j < n; j += 97)
    EXPECT_NEAR(run.speed_m_per_s[j], o.speed_profile->At(run.x_m[j]), 1e-9) << j;
  // The front wheels see the road at x_m, the rear ones at x_m - wheelbase:
  // the rear's road is the front's a wheelbase back (interpolated in the
  // front's own column, whose samples are up to 25 / 200 = 0.125 m apart:
  // linear interpolation is good to h^2 / 8 max|z''| = 3.7e-5 m here).
  for (Eigen::Index j = 0; j < n; ++j) {
    ASSERT_NEAR(run.road(j, 0), LeftAt(road, run.x_m[j]), 1e-12) << j;
    ASSERT_NEAR(run.road(j, 2), LeftAt(road, run.x_m[j] - wb), 1e-12) << j;
  }
  for (Eigen::Index j = 0; j < n; j += 13) {
    const double xr = run.x_m[j] - wb;
    if (xr < run.x_m[0]) continue;
    const Eigen::Index i =
        std::upper_bound(run.x_m.data(), run.x_m.data() + n, xr) - run.x_m.data() - 1;
    const double f = (xr - run.x_m[i]) / (run.x_m[i + 1] - run.x_m[i]);
    for (int side = 0; side < 2; ++side) {
      const double front = run.road(i, side) + f * (run.road(i + 1, side) - run.road(i, side));
      EXPECT_NEAR(run.road(j, 2 + side), front, 4e-5) << j;
    }
  }
  EXPECT_TRUE(run.acc.allFinite());
  EXPECT_GT(run.acc.col(0).cwiseAbs().maxCoeff(), 0.1);
}

// A speed profile that is constant over the drive gives the constant-speed
// run bit for bit (both go through the same code: x0 + v t).
TEST(VariableSpeedTest, ConstantProfileEqualsConstantSpeed) {
  const road::RoadProfile road = SineRoad(150);
  SimulationOptions c;
  c.speed_m_per_s = 17;
  SimulationOptions p = c;
  p.speed_m_per_s = 99;  // ignored when a profile is set
  p.speed_profile = Profile({-1, 200}, {17, 17});
  const vehicle::Run a = Simulate(DefaultJeep(), road, c), b = Simulate(DefaultJeep(), road, p);
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.acc, b.acc);
  EXPECT_EQ(a.road, b.road);
  EXPECT_EQ(a.speed_m_per_s, Vec::Constant(a.t_s.size(), 17.0));
}

TEST(VariableSpeedTest, ProfileMustCoverTheDrive) {
  const road::RoadProfile road = SineRoad(150);
  auto message = [&](const SpeedProfile& prof) {
    SimulationOptions o;
    o.speed_profile = prof;
    try {
      Simulate(DefaultJeep(), road, o);
    } catch (const InputError& e) {
      return e.where().field + ": " + e.bare_message();
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(Profile({3, 200}, {10, 10})).find("speed_profile: the speed profile starts"),
            std::string::npos);
  EXPECT_NE(message(Profile({0, 100}, {10, 10})).find("speed_profile: the speed profile ends"),
            std::string::npos);
  EXPECT_EQ(message(Profile({0, 150}, {10, 20})), "accepted");
}

TEST(RunFileTest, SpeedColumnIsWrittenAndReadAndChecked) {
  TempDir dir;
  SimulationOptions o;
  o.speed_profile = Profile({0, 60}, {10, 20});
  const vehicle::Run run = Simulate(DefaultJeep(), SineRoad(60), o);
  WriteRunCsv(dir.File("run.csv"), run);
  const std::string text = roadprof::testing::Slurp(dir.File("run.csv"));
  EXPECT_EQ(text.rfind("t_s,x_m,speed_m_per_s,acc_fl,", 0), 0u) << text.substr(0, 80);
  const vehicle::Run back = ReadRunCsv(dir.File("run.csv"));
  EXPECT_EQ(back.speed_m_per_s, run.speed_m_per_s);
  EXPECT_EQ(back.x_m, run.x_m);
  // Old files (no speed column) stay readable; a speed <= 0 is refused.
  const std::string header = "t_s,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,acc_roll";
  EXPECT_EQ(ReadRunCsv(dir.Write("old.csv", header + "\n0,1,2,3,4,5,6,7\n0.005,1,2,3,4,5,6,7\n"))
                .speed_m_per_s.size(),
            0);
  try {
    ReadRunCsv(
        dir.Write("bad.csv",
                  "# c\n" + header + ",speed_m_per_s\n0,1,2,3,4,5,6,7,3\n0.005,1,2,3,4,5,6,7,0\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "speed_m_per_s");
    EXPECT_EQ(e.where().line, 4);
    EXPECT_EQ(e.where().file, dir.File("bad.csv"));
  }
}

TEST(SimulateCliTest, SpeedTakesANumberOrAProfileFile) {
  TempDir dir;
  const road::RoadProfile road = SineRoad(120);
  road::WriteRoadCsv(dir.File("road.csv"), road);
  const std::string prof = dir.Write("speed.csv", "# accelerate\nx_m,speed_m_per_s\n0,8\n120,25\n");
  const auto r = RunCli(
      {"simulate", "--road", dir.File("road.csv"), "--speed", prof, "--out", dir.File("run.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const vehicle::Run run = ReadRunCsv(dir.File("run.csv"));
  EXPECT_NEAR(run.speed_m_per_s[0], 8 + 17 * 2.28 / 120, 1e-9);
  EXPECT_NEAR(run.speed_m_per_s[run.t_s.size() - 1], 25, 0.2);
  EXPECT_NE(roadprof::testing::Slurp(dir.File("run.csv")).find("speed profile " + prof),
            std::string::npos);
  // A profile too short for the road: its file and last line, no output.
  const std::string short_prof = dir.Write("short.csv", "x_m,speed_m_per_s\n0,8\n50,25\n");
  const auto s = RunCli({"simulate", "--road", dir.File("road.csv"), "--speed", short_prof, "--out",
                         dir.File("run2.csv")});
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find(short_prof + ":3: field 'x_m'"), std::string::npos) << s.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("run2.csv")));
  // A bad speed in the file: file, line, field.
  const std::string bad = dir.Write("bad.csv", "x_m,speed_m_per_s\n0,8\n50,-1\n");
  const auto b = RunCli(
      {"simulate", "--road", dir.File("road.csv"), "--speed", bad, "--out", dir.File("run2.csv")});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find(bad + ":3: field 'speed_m_per_s'"), std::string::npos) << b.err;
  // A number is a speed; a missing file is named.
  EXPECT_EQ(RunCli({"simulate", "--road", dir.File("road.csv"), "--speed", "-3", "--out",
                    dir.File("run2.csv")})
                .exit_code,
            2);
  const auto m = RunCli({"simulate", "--road", dir.File("road.csv"), "--speed", "fast.csv", "--out",
                         dir.File("run2.csv")});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("fast.csv"), std::string::npos) << m.err;
  const auto h = RunCli({"simulate", "--help"});
  EXPECT_NE(h.out.find("speed profile CSV"), std::string::npos) << h.out;
}

}  // namespace
}  // namespace roadprof::vehicle
