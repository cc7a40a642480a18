// The smoother fed a block at a time (road_smoother.h, StreamSmoother)
// against the in-memory windowed path on the same run: the same rows, bit
// for bit, whatever the block size.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/kalman/road_smoother.h"
#include "roadprof/kalman/test/changing_speed_run.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::kalman {
namespace {

struct Streamed {
  Mat road;
  Vec t, x;
  long calls = 0;
  RoadSmootherSummary summary;
};

Streamed Stream(const vehicle::Run& run, const RoadSmootherOptions& o, long block, bool with_x) {
  const long n = run.t_s.size();
  Streamed s;
  s.road.resize(n, 4);
  s.t.resize(n);
  s.x.resize(n);
  StreamSmoother sm(vehicle::DefaultJeep(), run.rate_hz(), o,
                    [&](long row, double t, double x, const double* z) {
                      EXPECT_EQ(row, s.calls);  // in order, each once
                      ++s.calls;
                      s.t[row] = t;
                      s.x[row] = x;
                      for (int c = 0; c < 4; ++c) s.road(row, c) = z[c];
                    });
  for (long k = 0; k < n; k += block) {
    const long m = std::min(block, n - k);
    sm.Push(run.t_s.segment(k, m), run.acc.middleRows(k, m), run.speed_m_per_s.segment(k, m),
            with_x ? Vec(run.x_m.segment(k, m)) : Vec());
  }
  s.summary = sm.Finish();
  EXPECT_EQ(s.calls, n);
  return s;
}

TEST(StreamSmootherTest, RowsEqualTheWindowedPathBitForBit) {
  const vehicle::Run run = ChangingSpeedRun(4, 1500);
  const long n = run.t_s.size();
  RoadSmootherOptions o;
  o.window_samples = 1024;  // the run is many windows long
  o.force_windowed = true;
  ASSERT_GT(n, 8 * o.window_samples);
  for (const bool tie : {true, false}) {
    SCOPED_TRACE(tie);
    o.tie_front_rear = tie;
    const RoadEstimate whole =
        EstimateRoad(vehicle::DefaultJeep(), run.acc, run.speed_m_per_s, run.x_m, run.rate_hz(), o);
    ASSERT_GE(whole.summary.windows, 8);
    for (const long block : tie ? std::vector<long>{1, 777, n} : std::vector<long>{777}) {
      SCOPED_TRACE(block);
      const Streamed s = Stream(run, o, block, tie);
      EXPECT_EQ(s.road, whole.road_m);
      EXPECT_EQ(s.t, run.t_s);
      if (tie) {
        EXPECT_EQ(s.x, run.x_m);
      }
      EXPECT_EQ(s.summary.windows, whole.summary.windows);
      EXPECT_EQ(s.summary.overlap_m, whole.summary.overlap_m);
      EXPECT_EQ(s.summary.speed_models, whole.summary.speed_models);
      EXPECT_EQ(s.summary.samples, n);
      // Summed in row order here, by Eigen's reduction there: the last bits.
      EXPECT_NEAR(s.summary.mean_nis, whole.summary.mean_nis, 1e-12 * whole.summary.mean_nis);
      EXPECT_EQ(s.summary.BriefReport(), whole.summary.BriefReport());
    }
  }
}

TEST(StreamSmootherTest, RefusesWhatNeedsTheWholeRun) {
  RoadSmootherOptions o;
  o.estimate_noise = true;
  auto sink = [](long, double, double, const double*) {};
  EXPECT_THROW(StreamSmoother(vehicle::DefaultJeep(), 200, o, sink), InputError);
  o.estimate_noise = false;
  o.airborne_inflation = true;
  EXPECT_THROW(StreamSmoother(vehicle::DefaultJeep(), 200, o, sink), InputError);
  o.airborne_inflation = false;
  StreamSmoother s(vehicle::DefaultJeep(), 200, o, sink);
  const Vec t = Vec::LinSpaced(3, 0, 0.01);
  EXPECT_THROW(s.Push(t, Mat::Zero(3, 7), Vec::Constant(3, 0.1), Vec::LinSpaced(3, 0, 1)),
               InputError);  // speed below the model's range
}

}  // namespace
}  // namespace roadprof::kalman
