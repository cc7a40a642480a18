// Sensor sets through the binary: simulate --sensors writes the declared
// columns, estimate --method kalman --sensors reads them, and bad sensor
// files or runs are refused with file, line and key, nothing written.
#include <gtest/gtest.h>

#include <string>

#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/data.h"

namespace roadprof::kalman {
namespace {

using testing::RunCli;
using testing::TempDir;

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

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

class SensorsCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    road_ = dir_.File("road.csv");
    ASSERT_EQ(RunCli({"road", "--class", "D", "--length", "300", "--band", "0.1,1", "--seed", "4",
                      "--out", road_})
                  .exit_code,
              0);
  }
  TempDir dir_;
  std::string road_;
};

TEST_F(SensorsCliTest, SimulateWritesTheDeclaredColumns) {
  const std::string run = dir_.File("run.csv");
  const auto r = RunCli({"simulate", "--road", road_, "--speed", "20", "--sensors",
                         kSensorDir + "phone.toml", "--out", run});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable t = io::ReadCsv(run);
  EXPECT_EQ(t.names,
            (std::vector<std::string>{"t_s", "x_m", "speed_m_per_s", "acc_z", "gyro_pitch",
                                      "gyro_roll", "road_fl", "road_fr", "road_rl", "road_rr"}));
  bool said = false;
  for (const auto& c : t.comments) said = said || c.find("sensors phone") != std::string::npos;
  EXPECT_TRUE(said);
}

// The phone alone (one body point, pitch and roll rates) on a class D road
// (0.1-1 cycle/m) at 20 m/s with the default floor of 1 m/s^2: measured
// r_time 0.849-0.856 on road seeds 4-6 (threshold 0.75).
TEST_F(SensorsCliTest, KalmanEstimatesFromThePhone) {
  const std::string run = dir_.File("run.csv"), est = dir_.File("est.csv");
  ASSERT_EQ(RunCli({"simulate", "--road", road_, "--speed", "20", "--sensors",
                    kSensorDir + "phone.toml", "--out", run})
                .exit_code,
            0);
  const auto r = RunCli({"estimate", "--method", "kalman", "--class", "D", "--sensors",
                         kSensorDir + "phone.toml", "--data", run, "--out", est});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable e = io::ReadCsv(est);
  bool said = false;
  for (const auto& c : e.comments)
    said = said || c.find("estimated: left and right") != std::string::npos;
  EXPECT_TRUE(said);
  const auto ev = RunCli({"evaluate", "--truth", run, "--estimate", est, "--skip-m", "30"});
  ASSERT_EQ(ev.exit_code, 0) << ev.err;
  const auto at = ev.out.find("\nmean");
  ASSERT_NE(at, std::string::npos) << ev.out;
  EXPECT_GT(std::stod(ev.out.substr(at + 5, 12)), 0.75) << ev.out;
  // A run with the seven channels is not a phone run: its missing column is named.
  const std::string seven = dir_.File("seven.csv");
  ASSERT_EQ(RunCli({"simulate", "--road", road_, "--speed", "20", "--out", seven}).exit_code, 0);
  const auto bad = RunCli({"estimate", "--method", "kalman", "--sensors", kSensorDir + "phone.toml",
                           "--data", seven, "--out", dir_.File("bad.csv")});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find(seven + ":"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("field 'acc_z'"), std::string::npos) << bad.err;
  EXPECT_FALSE(testing::Exists(dir_.File("bad.csv")));
}

// A phone with a 1 Hz GPS speed and no distance: simulate writes the held
// speed and no x_m; estimate integrates the speed and says so.
TEST_F(SensorsCliTest, AGpsSpeedWithoutDistanceIsReadAndSaidSo) {
  const std::string sensors = dir_.Write(
      "gps.toml", testing::Slurp(kSensorDir + "phone.toml") +
                      "\n[speed]\nupdate_hz = 1\nnoise_rms_m_per_s = 0.1\nwrite_x_m = false\n");
  const std::string run = dir_.File("run.csv"), est = dir_.File("est.csv");
  ASSERT_EQ(
      RunCli({"simulate", "--road", road_, "--speed", "20", "--sensors", sensors, "--out", run})
          .exit_code,
      0);
  const io::CsvTable t = io::ReadCsv(run);
  EXPECT_FALSE(t.Has("x_m"));
  const Vec v = t.Column("speed_m_per_s");
  EXPECT_EQ(v(0), v(199));  // held for a second at 200 Hz
  EXPECT_NE(v(0), v(200));
  const auto r = RunCli({"estimate", "--method", "kalman", "--class", "D", "--sensors", sensors,
                         "--data", run, "--out", est});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  bool held = false, integrated = false;
  for (const auto& c : io::ReadCsv(est).comments) {
    held = held || c.find("as from a GPS receiver") != std::string::npos;
    integrated = integrated || c.find("integral of its speed") != std::string::npos;
  }
  EXPECT_TRUE(held);
  EXPECT_TRUE(integrated);
}

TEST_F(SensorsCliTest, BadSensorFilesAreRefusedAtTheirKey) {
  struct Case {
    std::string text, where;
  };
  const std::string base = kOneAccelerometer;
  const std::vector<Case> cases = {
      {Replace(base, "\"accelerometer\"", "\"barometer\""), ":4: field 'sensor[0].kind'"},
      {base + "[[sensor]]\ncolumn = \"acc_z\"\nkind = \"gyro\"\nmount = \"body\"\naxis = "
              "\"pitch\"\nx_m = 0\ny_m = 0\nnoise_rms = 0.002\n",
       ":11: field 'sensor[1].column'"},
      {Replace(base, "x_m = 0.2", "x_m = -1.3"), ":7: field 'sensor[0].x_m'"},
      {Replace(base, "\"accelerometer\"", "\"gyro\""), ":6: field 'sensor[0].axis'"},
  };
  for (const Case& c : cases) {
    const std::string file = dir_.Write("s.toml", c.text);
    for (const std::string cmd : {"simulate", "estimate"}) {
      const std::string out = dir_.File("out.csv");
      const auto r = cmd == "simulate"
                         ? RunCli({"simulate", "--road", road_, "--sensors", file, "--out", out})
                         : RunCli({"estimate", "--method", "kalman", "--sensors", file, "--data",
                                   road_, "--out", out});
      EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
      EXPECT_NE(r.err.find(file + c.where), std::string::npos) << cmd << ": " << r.err;
      EXPECT_FALSE(testing::Exists(out));
    }
  }
}

}  // namespace
}  // namespace roadprof::kalman
