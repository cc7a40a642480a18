// The noise estimate (estimate_noise) and the airborne-wheel flag and remedy
// (airborne_inflation) of the road smoother.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "roadprof/kalman/road_smoother.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/score/metrics.h"
#include "roadprof/testing/data.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::kalman {
namespace {

using roadprof::testing::Jeep;

// The paper's roads: ISO 8608, 0.1-1 cycle/m.
road::RoadProfile Road(char cls, double length_m, std::uint64_t seed, bool fixed) {
  road::SynthesisOptions ro;
  ro.road_class = cls;
  ro.length_m = length_m;
  ro.n_min_cpm = 0.1;
  ro.n_max_cpm = 1.0;
  ro.seed = seed;
  if (fixed) ro.amplitudes = road::Amplitudes::kFixed;
  return road::SynthesizeRoad(ro);
}

// The linear vehicle on a class C road at 20 m/s with 0.5 m/s^2 (rad/s^2)
// of white sensor noise; the estimate starts 2 x too high and 10 x too low.
// Measured over seeds 1-6: 0.472-0.501 on every channel from either start,
// in 3 updates (threshold: 0.5 +- 0.05, about twice the largest deviation
// measured, 0.028; at most 10 updates).
TEST(AdaptiveNoiseTest, EstimatesTheSensorNoiseOfTheLinearVehicle) {
  const vehicle::VehicleParams lin = vehicle::Linearised(Jeep());
  for (std::uint64_t seed : {1, 2}) {
    vehicle::SimulationOptions so;
    so.speed_m_per_s = 20;
    so.noise_rms_m_per_s2 = 0.5;
    so.seed = seed;
    const vehicle::Run run = vehicle::Simulate(lin, Road('C', 400, seed, false), so);
    for (double start : {1.0, 0.05}) {
      RoadSmootherOptions o;
      o.gd_n0_m3 = 256e-6;
      o.noise_rms_m_per_s2 = start;
      o.estimate_noise = true;
      const RoadEstimate e =
          EstimateRoad(lin, run.acc, Vec::Constant(run.t_s.size(), 20.0), run.x_m, 200.0, o);
      std::printf("seed %d start %g: %s\n", static_cast<int>(seed), start,
                  e.summary.BriefReport().c_str());
      EXPECT_LE(e.summary.noise_iterations, 10);
      for (int c = 0; c < 7; ++c)
        EXPECT_NEAR(e.summary.noise_rms(c), 0.5, 0.05) << "seed " << seed << " channel " << c;
    }
  }
}

// The acceleration flag cannot tell an airborne wheel: on a class C road at
// 20 m/s, where no tyre leaves the road (least tyre force about 950 N), the
// wheels' accelerations still fall below -0.8 g (to -7 g) and 44-46 % of the
// wheel samples are flagged (seeds 1-2); on F roads at 30 m/s 75 %, with
// 45 % truly airborne. This keeps the documented failure true.
TEST(AirborneTest, TheAccelerationFlagAlsoFiresWithTyresDown) {
  const vehicle::VehicleParams p = Jeep();
  vehicle::SimulationOptions so;
  so.speed_m_per_s = 20;
  const vehicle::Run c = vehicle::Simulate(p, Road('C', 400, 1, true), so);
  ASSERT_GT(c.tyre_force_N.minCoeff(), 0.0);
  RoadSmootherOptions o;
  o.airborne_inflation = true;
  const RoadEstimate e = EstimateRoad(p, c.acc, Vec::Constant(c.t_s.size(), 20.0), c.x_m, 200.0, o);
  std::printf("%s\n", e.summary.BriefReport().c_str());
  EXPECT_GT(e.summary.airborne_share, 0.2);
  o.airborne_inflation = false;
  EXPECT_EQ(EstimateRoad(p, c.acc, Vec::Constant(c.t_s.size(), 20.0), c.x_m, 200.0, o)
                .summary.airborne_share,
            0.0);
}

// The remedy tried for airborne wheels (their channel's noise x 100), on the
// paper's F roads at 30 m/s (fixed amplitudes), against the plain smoother.
// Measured, seeds 1-3: in-band r 0.732/0.720/0.710 plain, 0.672/0.668/0.649
// inflated; IRI error 35.2/33.5/33.6 % plain, 33.7/30.3/30.4 % inflated.
// With the true contact state in place of the flag: r 0.674/0.661/0.650,
// so the remedy, not only the flag, fails. It does not help
// the profile, which is why it is off by default; this test keeps the
// documented failure true (r with it below r without).
TEST(AirborneTest, InflatingTheWheelNoiseDoesNotHelpInBand) {
  const vehicle::VehicleParams p = Jeep();
  for (std::uint64_t seed : {1}) {
    vehicle::SimulationOptions so;
    so.speed_m_per_s = 30;
    so.seed = seed;
    const vehicle::Run run = vehicle::Simulate(p, Road('F', 1000, seed, true), so);
    double r[2], iri[2];
    for (int remedy : {0, 1}) {
      RoadSmootherOptions o;
      o.gd_n0_m3 = 16384e-6;
      o.airborne_inflation = remedy;
      const RoadEstimate e =
          EstimateRoad(p, run.acc, Vec::Constant(run.t_s.size(), 30.0), run.x_m, 200.0, o);
      const score::WheelScores ws = score::ScoreWheels(run.road, e.road_m, run.x_m, 30, {});
      r[remedy] = ws.mean_time_correlation;
      iri[remedy] = ws.mean_iri_mean_abs_error_pct;
      std::printf("seed %d remedy %d: r %.4f, IRI error %.1f %%, PSD level %+.2f dB; %s\n",
                  static_cast<int>(seed), remedy, ws.mean_time_correlation,
                  ws.mean_iri_mean_abs_error_pct, ws.mean_psd_level_error_mean_db,
                  e.summary.BriefReport().c_str());
      EXPECT_EQ(e.summary.airborne_inflated, remedy == 1);
    }
    EXPECT_GT(r[0], 0.65);
    EXPECT_LT(r[1], r[0]);
    EXPECT_LT(iri[1], iri[0] + 5);
  }
}

}  // namespace
}  // namespace roadprof::kalman
