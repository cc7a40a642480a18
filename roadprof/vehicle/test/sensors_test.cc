// Sensor files: the shipped sets read and check, bad files are refused at
// their key, and the simulated readings follow the rigid-body kinematics.
#include "roadprof/vehicle/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "roadprof/road/profile.h"
#include "roadprof/signal/stats.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/data.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

using roadprof::testing::TempDir;

using roadprof::testing::kSensorDir;

const char* kOneAccelerometer = R"(name = "one"
[[sensor]]
column = "acc_z"
kind = "accelerometer"
mount = "body"
axis = "z"
x_m = 0.2
y_m = 0.0
noise_rms = 0.05
)";

// The InputError of reading `text` as a sensor file (and validating it on the jeep).
InputError ErrorOf(const std::string& text) {
  TempDir dir;
  const std::string path = dir.Write("s.toml", text);
  try {
    ReadSensorToml(path).Validate(DefaultJeep());
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, path);
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return InputError("none");
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(SensorFile, ShippedSetsReadAndFitTheJeep) {
  const VehicleParams jeep = DefaultJeep();
  const SensorSet paper = ReadSensorToml(kSensorDir + "paper7.toml");
  paper.Validate(jeep);
  EXPECT_TRUE(paper.IsPaperSeven(jeep));
  EXPECT_TRUE(paper.HasWheelChannels());
  const SensorSet phone = ReadSensorToml(kSensorDir + "phone.toml");
  phone.Validate(jeep);
  ASSERT_EQ(phone.sensors.size(), 3u);
  EXPECT_EQ(phone.sensors[1].kind, SensorKind::kGyro);
  EXPECT_EQ(phone.sensors[1].axis, SensorAxis::kPitch);
  EXPECT_TRUE(phone.SeparatesLeftRight());
  EXPECT_FALSE(phone.HasWheelChannels());
  const SensorSet axles = ReadSensorToml(kSensorDir + "axles4.toml");
  axles.Validate(jeep);
  EXPECT_EQ(axles.Columns(), (std::vector<std::string>{"acc_fl", "acc_fr", "acc_rl", "acc_rr"}));
  EXPECT_TRUE(axles.SeparatesLeftRight());
  EXPECT_FALSE(axles.IsPaperSeven(jeep));
}

TEST(SensorFile, RoundTripsThroughItsText) {
  TempDir dir;
  const SensorSet phone = ReadSensorToml(kSensorDir + "phone.toml");
  const SensorSet back = ReadSensorToml(dir.Write("p.toml", SensorSetToToml(phone)));
  ASSERT_EQ(back.sensors.size(), phone.sensors.size());
  for (size_t i = 0; i < phone.sensors.size(); ++i) {
    EXPECT_EQ(back.sensors[i].column, phone.sensors[i].column);
    EXPECT_EQ(back.sensors[i].kind, phone.sensors[i].kind);
    EXPECT_EQ(back.sensors[i].x_m, phone.sensors[i].x_m);
    EXPECT_EQ(back.sensors[i].noise_rms, phone.sensors[i].noise_rms);
  }
}

TEST(SensorFile, OneLessOptionalKeyIsFine) {
  TempDir dir;
  const SensorSet s = ReadSensorToml(
      dir.Write("s.toml", std::string(kOneAccelerometer) + "bias = 0.1\ndelay_s = 0.01\n"));
  EXPECT_EQ(s.sensors[0].bias, 0.1);
  EXPECT_EQ(s.sensors[0].delay_s, 0.01);
  EXPECT_FALSE(s.SeparatesLeftRight());
}

TEST(SensorFile, BadFilesNameFileLineAndKey) {
  struct Case {
    std::string text, field, message;
    int line;
  };
  const std::string base = kOneAccelerometer;
  const std::vector<Case> cases = {
      {Replace(base, "\"accelerometer\"", "\"barometer\""), "sensor[0].kind", "unknown kind", 4},
      {base + "[[sensor]]\ncolumn = \"acc_z\"\nkind = \"gyro\"\nmount = \"body\"\naxis = "
              "\"pitch\"\nx_m = 0\ny_m = 0\nnoise_rms = 0.002\n",
       "sensor[1].column", "duplicated column", 11},
      {Replace(base, "x_m = 0.2", "x_m = 1.5"), "sensor[0].x_m", "outside the vehicle", 7},
      {Replace(base, "y_m = 0.0", "y_m = -0.9"), "sensor[0].y_m", "outside the vehicle", 8},
      {Replace(base, "\"accelerometer\"", "\"gyro\""), "sensor[0].axis", "translational", 6},
      {Replace(base, "mount = \"body\"", "mount = \"roof\""), "sensor[0].mount", "unknown mount",
       5},
      {Replace(base, "noise_rms = 0.05\n", ""), "sensor[0]", "missing required key 'noise_rms'", 2},
      {Replace(base, "axis = \"z\"\n", ""), "sensor[0]", "missing required key 'axis'", 2},
      {base + "gain = 1.01\n", "sensor[0].gain", "unknown key", 10},
      {Replace(base, "mount = \"body\"", "mount = \"front_axle\""), "sensor[0].x_m",
       "x_m must be 0", 7},
  };
  for (const Case& c : cases) {
    const InputError e = ErrorOf(c.text);
    EXPECT_EQ(e.where().field, c.field) << c.text;
    EXPECT_EQ(e.where().line, c.line) << c.text;
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
  }
}

class SensorReadingsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const int n = 4001;
    road::RoadProfile road;
    road.x0_m = 0;
    road.spacing_m = 0.05;
    road.left_m.resize(n);
    road.right_m.resize(n);
    for (int i = 0; i < n; ++i) {
      const double x = i * road.spacing_m;
      road.left_m[i] = 0.01 * std::sin(2 * M_PI * x / 7.0) + 0.004 * std::sin(2 * M_PI * x / 1.3);
      road.right_m[i] = 0.01 * std::sin(2 * M_PI * x / 5.0 + 1) + 0.003 * std::sin(x);
    }
    SimulationOptions o;
    o.speed_m_per_s = 15;
    run_ = new vehicle::Run(Simulate(DefaultJeep(), road, o));
  }
  static void TearDownTestSuite() { delete run_; }
  static vehicle::Run* run_;
};
vehicle::Run* SensorReadingsTest::run_ = nullptr;

TEST_F(SensorReadingsTest, PaperSevenGivesTheSimulatorsChannels) {
  const VehicleParams jeep = DefaultJeep();
  const Mat y = SensorReadings(PaperSevenSensors(jeep), jeep, *run_, 1);
  ASSERT_EQ(y.cols(), 7);
  EXPECT_LT((y - run_->acc).cwiseAbs().maxCoeff(), 1e-12 * run_->acc.cwiseAbs().maxCoeff());
}

TEST_F(SensorReadingsTest, BodyAndAxlePointsFollowTheKinematics) {
  const VehicleParams jeep = DefaultJeep();
  TempDir dir;
  const std::string text = Replace(kOneAccelerometer, "noise_rms = 0.05", "noise_rms = 0") +
                           "[[sensor]]\ncolumn = \"hub\"\nkind = \"accelerometer\"\nmount = "
                           "\"rear_axle\"\naxis = \"z\"\nx_m = 0\ny_m = 0.3\nnoise_rms = 0\n";
  const SensorSet set =
      ReadSensorToml(dir.Write("s.toml", Replace(text, "y_m = 0.0", "y_m = 0.4")));
  const Mat y = SensorReadings(set, jeep, *run_, 1);
  const Mat& a = run_->acc;
  const Vec body = a.col(4) - 0.2 * a.col(5) + 0.4 * a.col(6);
  EXPECT_LT((y.col(0) - body).cwiseAbs().maxCoeff(), 1e-12 * body.cwiseAbs().maxCoeff());
  // The rear axle's bounce and roll from its wheel channels (at +-0.725 m).
  const Vec bounce = 0.5 * (a.col(2) + a.col(3)), roll = (a.col(2) - a.col(3)) / 1.45;
  const Vec hub = bounce + 0.3 * roll;
  EXPECT_LT((y.col(1) - hub).cwiseAbs().maxCoeff(), 1e-12 * hub.cwiseAbs().maxCoeff());
}

TEST_F(SensorReadingsTest, GyroRatesAreTheIntegralsOfTheAngularAccelerations) {
  // The rate's central difference against the angular acceleration: the same
  // motion, so nearly equal (differencing at 200 Hz loses a little at the
  // top of the band): r > 0.99 and a gain within 2 %.
  const VehicleParams jeep = DefaultJeep();
  const SensorSet phone = ReadSensorToml(kSensorDir + "phone.toml");
  SensorSet clean = phone;
  for (auto& s : clean.sensors) s.noise_rms = 0;
  const Mat y = SensorReadings(clean, jeep, *run_, 1);
  const double rate = run_->rate_hz();
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Index n = y.rows() - 2;
    Vec diff(n), acc(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      diff(k) = 0.5 * rate * (y(k + 2, 1 + axis) - y(k, 1 + axis));
      acc(k) = run_->acc(k + 1, 5 + axis);
    }
    EXPECT_GT(signal::PearsonCorrelation(diff, acc), 0.99) << axis;
    EXPECT_NEAR(diff.norm() / acc.norm(), 1.0, 0.02) << axis;
  }
}

TEST_F(SensorReadingsTest, NoiseBiasAndDelayAsDeclared) {
  const VehicleParams jeep = DefaultJeep();
  TempDir dir;
  const SensorSet clean =
      ReadSensorToml(dir.Write("c.toml", Replace(kOneAccelerometer, "0.05", "0")));
  const SensorSet dirty = ReadSensorToml(
      dir.Write("d.toml", std::string(kOneAccelerometer) + "bias = 0.3\ndelay_s = 0.025\n"));
  const Mat a = SensorReadings(clean, jeep, *run_, 1);
  const Mat b = SensorReadings(dirty, jeep, *run_, 1);
  const Eigen::Index n = a.rows(), shift = 5;  // 0.025 s at 200 Hz
  const Vec err = b.col(0).segment(shift, n - shift) - a.col(0).head(n - shift);
  EXPECT_NEAR(err.mean(), 0.3, 0.01);
  EXPECT_NEAR(std::sqrt((err.array() - err.mean()).square().mean()), 0.05, 0.005);
  // Another seed, other noise; the same seed, the same numbers.
  EXPECT_EQ(SensorReadings(dirty, jeep, *run_, 1), b);
  EXPECT_NE(SensorReadings(dirty, jeep, *run_, 2), b);
}

TEST(SensedSpeed, HeldBetweenUpdatesAndReadBackInterpolated) {
  const int n = 2001;  // 10 s at 200 Hz
  Vec t(n), v(n);
  for (int k = 0; k < n; ++k) {
    t(k) = k / 200.0;
    v(k) = 10 + 0.5 * t(k);
  }
  SpeedSensorSpec spec;
  spec.update_hz = 1;
  const Vec held = SensedSpeed(spec, t, v, 3);
  EXPECT_EQ(held(0), v(0));
  EXPECT_EQ(held(199), v(0));
  EXPECT_EQ(held(200), v(200));
  // Written without x_m and read back: the steps are found and interpolated.
  TempDir dir;
  SensorSet set;
  set.name = "one";
  set.sensors.resize(1);
  set.sensors[0].column = "acc_z";
  vehicle::Run run;
  run.t_s = t;
  run.speed_m_per_s = held;
  run.acc = Mat::Zero(n, 1);
  run.road.resize(n, 0);
  const std::string path = dir.File("run.csv");
  WriteSensorRunCsv(path, set, run);
  RunSpeedInfo info;
  const vehicle::Run back = ReadSensorRunCsv(path, set, &info);
  EXPECT_TRUE(info.speed_held);
  EXPECT_TRUE(info.x_from_speed);
  EXPECT_NEAR(info.speed_update_s, 1.0, 1e-9);
  EXPECT_NE(info.Comment().find("GPS"), std::string::npos);
  // Interpolated between the updates: exact on this linear ramp up to the
  // last update (held after it).
  EXPECT_LT((back.speed_m_per_s.head(1801) - v.head(1801)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(back.x_m(1800), 10 * 9 + 0.25 * 81, 1e-6);
}

}  // namespace
}  // namespace roadprof::vehicle
