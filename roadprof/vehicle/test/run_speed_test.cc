#include "roadprof/vehicle/run_speed.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"

namespace roadprof::vehicle {
namespace {

TEST(RunSpeedTest, RefusesARunWithoutSpeedOrDistance) {
  vehicle::Run run;
  run.t_s = Vec::LinSpaced(100, 0, 0.495);
  run.acc = Mat::Zero(100, 7);
  EXPECT_THROW(RunSpeed(run, "r.csv"), InputError);
}

// x = 3 t^2 + 5 t: central differences give v = 6 t + 5 exactly inside,
// one-sided differences at the two ends (6 t + 5 -+ 3 h).
TEST(RunSpeedTest, SpeedFromDistanceIsTheCentralDifference) {
  vehicle::Run run;
  const double h = 0.01;
  run.t_s = Vec::LinSpaced(50, 0, 49 * h);
  run.x_m = (3 * run.t_s.array().square() + 5 * run.t_s.array()).matrix();
  const Vec v = RunSpeed(run, "r.csv");
  for (int k = 1; k < 49; ++k) EXPECT_NEAR(v[k], 6 * run.t_s[k] + 5, 1e-9) << k;
  EXPECT_NEAR(v[0], 5 + 3 * h, 1e-9);
  EXPECT_NEAR(v[49], 6 * run.t_s[49] + 5 - 3 * h, 1e-9);
}

TEST(RunSpeedTest, TheSpeedColumnWinsAndMustBePositive) {
  vehicle::Run run;
  run.t_s = Vec::LinSpaced(10, 0, 0.09);
  run.x_m = Vec::LinSpaced(10, 0, 9);  // 100 m/s by x_m
  run.speed_m_per_s = Vec::Constant(10, 20);
  EXPECT_DOUBLE_EQ(RunSpeed(run, "r.csv")[3], 20);
  run.speed_m_per_s[4] = 0;
  EXPECT_THROW(RunSpeed(run, "r.csv"), InputError);
}

}  // namespace
}  // namespace roadprof::vehicle
