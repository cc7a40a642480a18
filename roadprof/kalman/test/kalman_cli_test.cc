// `roadprof estimate --method kalman` through the binary, as a user runs it.
#include <gtest/gtest.h>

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
