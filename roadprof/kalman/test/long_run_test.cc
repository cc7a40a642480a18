// The long-run path of the smoother (road_smoother.h, "Long runs"): steady
// gains per speed bin, RTS over overlapping windows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "roadprof/common/error.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/kalman/test/changing_speed_run.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::kalman {
namespace {

struct Difference {
  double max_rel = 0, rms_rel = 0;  // over the wheels, relative to each wheel's RMS
};

// |a - b| over rows [skip, n), relative to the RMS of a's column.
Difference Compare(const Mat& a, const Mat& b, long skip) {
  Difference d;
  const long m = a.rows() - skip;
  for (int w = 0; w < 4; ++w) {
    const double rms = std::sqrt(a.col(w).squaredNorm() / static_cast<double>(a.rows()));
    const Vec e = (a.col(w) - b.col(w)).segment(skip, m);
    d.max_rel = std::max(d.max_rel, e.cwiseAbs().maxCoeff() / rms);
    d.rms_rel = std::max(d.rms_rel, std::sqrt(e.squaredNorm() / static_cast<double>(m)) / rms);
  }
  return d;
}

// Windows against one backward pass over the whole run, with the same
// steady gains: only the truncated starts of the backward passes differ.
// window_tolerance 1e-6 bounds the decayed start error relative to the
// state's scale; measured over seeds 1-3 on a run 8 windows long: max
// difference 1.1e-8-1.2e-7 of the road's RMS (threshold 1e-5).
TEST(LongRunTest, WindowsMatchOneWholeRunPass) {
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  for (std::uint64_t seed : {1, 2, 3}) {
    const vehicle::Run run = ChangingSpeedRun(seed, 1500);
    RoadSmootherOptions whole;
    whole.force_windowed = true;
    whole.window_samples = 1L << 24;
    RoadSmootherOptions windows = whole;
    windows.window_samples = run.t_s.size() / 8 + 1;
    const RoadEstimate a = EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, whole);
    const RoadEstimate b = EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, windows);
    EXPECT_EQ(a.summary.windows, 1);
    EXPECT_GE(b.summary.windows, 5);
    const Difference d = Compare(a.road_m, b.road_m, 0);
    std::printf("seed %d: %s\n  windows: max %.3g, rms %.3g of the road's RMS\n",
                static_cast<int>(seed), b.summary.BriefReport().c_str(), d.max_rel, d.rms_rel);
    EXPECT_LT(d.max_rel, 1e-5) << "seed " << seed;
    EXPECT_EQ((a.nis - b.nis).cwiseAbs().maxCoeff(), 0.0) << "the filter is not windowed";
  }
}

// Steady gains per speed bin against the time-varying filter and smoother
// (the whole-run path) at a changing speed (ramps of 1-2 m/s^2), outside the
// start-up (5 s: the whole-run filter starts from the stationary prior's
// covariance, the steady one at its gain). Measured over seeds 1-3: max
// difference 0.024-0.036, RMS 0.0037-0.0057 of the road's RMS (thresholds
// 0.05 and 0.01); the mean NIS within 1e-4 of itself (threshold 1e-3).
TEST(LongRunTest, SteadyGainsFollowTheTimeVaryingFilter) {
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  for (std::uint64_t seed : {1, 2, 3}) {
    const vehicle::Run run = ChangingSpeedRun(seed, 1500);
    RoadSmootherOptions exact;
    RoadSmootherOptions steady;
    steady.force_windowed = true;
    const RoadEstimate a = EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, exact);
    const RoadEstimate b = EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, steady);
    EXPECT_EQ(a.summary.windows, 0);
    EXPECT_EQ(b.summary.windows, 1);
    const Difference d = Compare(a.road_m, b.road_m, 1000);
    std::printf(
        "seed %d: %s\n  steady gains: max %.3g, rms %.3g of the road's RMS; NIS %.5g, %.5g\n",
        static_cast<int>(seed), b.summary.BriefReport().c_str(), d.max_rel, d.rms_rel,
        a.summary.mean_nis, b.summary.mean_nis);
    EXPECT_LT(d.max_rel, 0.05) << "seed " << seed;
    EXPECT_LT(d.rms_rel, 0.01) << "seed " << seed;
    EXPECT_NEAR(b.summary.mean_nis, a.summary.mean_nis, 1e-3 * a.summary.mean_nis);
  }
}

// A run that fits in one window takes the whole-run path; the windowed one
// refuses the airborne flag (no steady state for its flagged channels).
TEST(LongRunTest, ShortRunsTakeTheWholeRunPath) {
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  const vehicle::Run run = ChangingSpeedRun(1, 300);
  RoadSmootherOptions o;
  const RoadEstimate a = EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, o);
  EXPECT_EQ(a.summary.windows, 0);
  EXPECT_EQ(a.summary.BriefReport().find("window"), std::string::npos);
  o.force_windowed = true;
  o.airborne_inflation = true;
  EXPECT_THROW(EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, o), InputError);
  o.airborne_inflation = false;
  o.window_samples = 100;
  EXPECT_THROW(o.Validate(), InputError);
}

// The noise estimate on the windowed path (steady-gain statistics passes)
// lands where the whole-run one does. Measured: the body channels' noise RMS
// within 0.6-1.7 % (threshold 3 %).
TEST(LongRunTest, NoiseEstimateMatchesTheWholeRunOne) {
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  const vehicle::Run run = ChangingSpeedRun(4, 1500);
  RoadSmootherOptions exact;
  exact.estimate_noise = true;
  RoadSmootherOptions steady = exact;
  steady.force_windowed = true;
  steady.window_samples = 4096;
  const RoadEstimate a = EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, exact);
  const RoadEstimate b = EstimateRoad(p, run.acc, run.speed_m_per_s, run.x_m, 200, steady);
  std::printf("%s\n%s\n", a.summary.BriefReport().c_str(), b.summary.BriefReport().c_str());
  EXPECT_GT(b.summary.noise_iterations, 0);
  for (int c = 4; c < 7; ++c)
    EXPECT_NEAR(b.summary.noise_rms(c) / a.summary.noise_rms(c), 1.0, 0.03) << "channel " << c;
}

}  // namespace
}  // namespace roadprof::kalman

namespace roadprof::kalman {
namespace {

// A sensor set (a phone on the body: three accelerations and two rates) on
// the steady-gain path: the steady gains exist and the estimate stays near
// the whole-run one. Measured (seed 5): RMS difference 0.054, at most 0.093
// of the road's RMS (thresholds 0.1 and 0.2): the whole-run path of a
// sensor set itself jumps to the steady prediction after 256 samples on a
// model. The overlap comes out 8.9 km: the roll angle, seen through its
// rate alone, is a slow mode of J (so one window here).
TEST(LongRunTest, SensorSetOnTheWindowedPath) {
  const vehicle::VehicleParams p = vehicle::DefaultJeep();
  const vehicle::Run run = ChangingSpeedRun(5, 800);
  const vehicle::SensorSet set =
      vehicle::ReadSensorToml(std::string(ROADPROF_DATA_DIR) + "/sensors/phone.toml");
  const Mat y = vehicle::SensorReadings(set, p, run, 1);
  RoadSmootherOptions exact;
  RoadSmootherOptions steady;
  steady.force_windowed = true;
  steady.window_samples = 2048;
  const RoadEstimate a = EstimateRoad(p, set, y, run.speed_m_per_s, run.x_m, 200, exact);
  const RoadEstimate b = EstimateRoad(p, set, y, run.speed_m_per_s, run.x_m, 200, steady);
  const Difference d = Compare(a.road_m, b.road_m, 1000);
  std::printf("%s\n  phone: max %.3g, rms %.3g of the road's RMS\n",
              b.summary.BriefReport().c_str(), d.max_rel, d.rms_rel);
  EXPECT_EQ(b.summary.windows, 1);
  EXPECT_GT(b.summary.overlap_m, 1000);
  EXPECT_LT(d.rms_rel, 0.1);
  EXPECT_LT(d.max_rel, 0.2);
}

}  // namespace
}  // namespace roadprof::kalman
