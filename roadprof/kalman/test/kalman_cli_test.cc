// `roadprof estimate --method kalman` through the binary, as a user runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "roadprof/testing/cli.h"

namespace roadprof::kalman {
namespace {

using testing::RunCli;
using testing::TempDir;

TEST(KalmanCliTest, EstimatesAClassDRoadFromAccelerationsAlone) {
  TempDir dir;
  const std::string road = dir.File("road.csv"), run = dir.File("run.csv"),
                    est = dir.File("est.csv");
  ASSERT_EQ(RunCli({"road", "--class", "D", "--length", "400", "--band", "0.1,1", "--seed", "5",
                    "--out", road})
                .exit_code,
            0);
  ASSERT_EQ(RunCli({"simulate", "--road", road, "--speed", "20", "--out", run}).exit_code, 0);
  const auto r =
      RunCli({"estimate", "--method", "kalman", "--class", "D", "--data", run, "--out", est});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mean NIS"), std::string::npos) << r.out;
  const auto e = RunCli({"evaluate", "--truth", run, "--estimate", est, "--skip-m", "30"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  // The mean row: wheel, r_time, ... Measured r_time 0.943-0.951 on seeds 3-7
  // of this road (the nonlinear jeep: tangent rates, no training).
  const auto at = e.out.find("\nmean");
  ASSERT_NE(at, std::string::npos) << e.out;
  const double r_time = std::stod(e.out.substr(at + 5, 12));
  EXPECT_GT(r_time, 0.85) << e.out;
}

double MeanTimeCorrelation(const std::string& run, const std::string& est) {
  const auto e = RunCli({"evaluate", "--truth", run, "--estimate", est, "--skip-m", "30"});
  EXPECT_EQ(e.exit_code, 0) << e.err;
  const auto at = e.out.find("\nmean");
  return at == std::string::npos ? NAN : std::stod(e.out.substr(at + 5, 12));
}

// Sensor noise of 2 m/s^2 (rad/s^2) on the nonlinear jeep, class D at
// 20 m/s: --noise-rms auto finds it (2.01-2.13 on every channel, seeds 3-5)
// and scores r_time 0.862-0.885 where the default 1 m/s^2 scores
// 0.667-0.677 (thresholds: auto > 0.8 and 0.1 above the default).
TEST(KalmanCliTest, NoiseRmsAutoEstimatesTheSensorNoise) {
  TempDir dir;
  const std::string road = dir.File("road.csv"), run = dir.File("run.csv"),
                    est = dir.File("est.csv"), fixed = dir.File("fixed.csv");
  ASSERT_EQ(RunCli({"road", "--class", "D", "--length", "400", "--band", "0.1,1", "--seed", "3",
                    "--out", road})
                .exit_code,
            0);
  ASSERT_EQ(RunCli({"simulate", "--road", road, "--speed", "20", "--noise-rms", "2", "--seed", "3",
                    "--out", run})
                .exit_code,
            0);
  const auto a = RunCli({"estimate", "--method", "kalman", "--class", "D", "--data", run, "--out",
                         est, "--noise-rms", "auto"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto at = a.out.find("noise RMS estimated in ");
  ASSERT_NE(at, std::string::npos) << a.out;
  const double bounce = std::stod(a.out.substr(a.out.find(':', at) + 1));
  EXPECT_NEAR(bounce, 2.0, 0.4) << a.out;
  ASSERT_EQ(
      RunCli({"estimate", "--method", "kalman", "--class", "D", "--data", run, "--out", fixed})
          .exit_code,
      0);
  const double r_auto = MeanTimeCorrelation(run, est), r_fixed = MeanTimeCorrelation(run, fixed);
  EXPECT_GT(r_auto, 0.8);
  EXPECT_GT(r_auto, r_fixed + 0.1);
  // The airborne flag runs and says what it did.
  const auto b = RunCli({"estimate", "--method", "kalman", "--class", "D", "--data", run, "--out",
                         dir.File("air.csv"), "--airborne-inflate"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("wheel noise inflated"), std::string::npos) << b.out;
}

TEST(KalmanCliTest, RefusesABadNoiseRms) {
  TempDir dir;
  for (const char* bad : {"abc", "-1", "0", "2x"}) {
    const auto r =
        RunCli({"estimate", "--method", "kalman", "--data", dir.Write("run.csv", "t_s\n0\n"),
                "--out", dir.File("e.csv"), "--noise-rms", bad});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--noise-rms"), std::string::npos) << r.err;
    EXPECT_FALSE(testing::Exists(dir.File("e.csv")));
  }
  const auto h = RunCli({"estimate", "--help"});
  EXPECT_NE(h.out.find("'auto'"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--airborne-inflate"), std::string::npos) << h.out;
}

TEST(KalmanCliTest, RefusesOptionsOfTheOtherMethod) {
  TempDir dir;
  const auto a = RunCli({"estimate", "--method", "kalman", "--model", dir.Write("m.json", "{}"),
                         "--data", dir.Write("run.csv", "t_s\n0\n"), "--out", dir.File("e.csv")});
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_NE(a.err.find("--model"), std::string::npos) << a.err;
  const auto b =
      RunCli({"estimate", "--data", dir.Write("run2.csv", "t_s\n0\n"), "--out", dir.File("e.csv")});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("--model"), std::string::npos) << b.err;
  EXPECT_FALSE(testing::Exists(dir.File("e.csv")));
}

}  // namespace
}  // namespace roadprof::kalman
