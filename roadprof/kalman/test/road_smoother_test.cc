#include "roadprof/kalman/road_smoother.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/signal/filter.h"
#include "roadprof/signal/stats.h"
#include "roadprof/testing/data.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::kalman {
namespace {

using roadprof::testing::Jeep;

// Zero-phase band-pass by the difference of two Butterworth low-passes.
Vec BandPass(const Vec& x, double lo_hz, double hi_hz, double fs) {
  const Vec hi = signal::FiltFilt(signal::ButterworthLowPass(4, hi_hz, fs), x);
  const Vec lo = signal::FiltFilt(signal::ButterworthLowPass(4, lo_hz, fs), x);
  return hi - lo;
}

// In-band correlation over the samples after `skip` and before the last `skip`.
double InBandCorrelation(const Vec& est, const Vec& truth, double lo_hz, double hi_hz, double fs,
                         long skip) {
  const Vec a = BandPass(est, lo_hz, hi_hz, fs), b = BandPass(truth, lo_hz, hi_hz, fs);
  const long m = a.size() - 2 * skip;
  return signal::PearsonCorrelation(a.segment(skip, m), b.segment(skip, m));
}

vehicle::Run SimulateOn(const vehicle::VehicleParams& p, char cls, double speed, std::uint64_t seed,
                        double length_m = 400) {
  road::SynthesisOptions ro;
  ro.road_class = cls;
  ro.length_m = length_m;
  ro.n_min_cpm = 0.05;
  ro.n_max_cpm = 2.0;
  ro.seed = seed;
  vehicle::SimulationOptions so;
  so.speed_m_per_s = speed;
  return vehicle::Simulate(p, road::SynthesizeRoad(ro), so);
}

// The linear vehicle, no sensor noise: the smoother recovers the road in the
// band the accelerations see (0.1-1 cycle/m at 20 m/s: 2-20 Hz). Measured:
// r 0.9997 on every wheel, seeds 1 and 2 (threshold 0.99).
TEST(RoadSmootherTest, RecoversTheRoadOfTheLinearVehicleInBand) {
  const vehicle::VehicleParams lin = vehicle::Linearised(Jeep());
  for (std::uint64_t seed : {1, 2}) {
    const vehicle::Run run = SimulateOn(lin, 'C', 20.0, seed);
    ASSERT_GT(run.tyre_force_N.minCoeff(), 0.0) << "the test wants tyres on the road";
    RoadSmootherOptions o;
    o.gd_n0_m3 = 256e-6;
    o.noise_rms_m_per_s2 = 0.01;
    const Vec v = Vec::Constant(run.t_s.size(), 20.0);
    const RoadEstimate e = EstimateRoad(lin, run.acc, v, run.x_m, 200.0, o);
    std::printf("%s\n", e.summary.BriefReport().c_str());
    for (int w = 0; w < 4; ++w) {
      const double r = InBandCorrelation(e.road_m.col(w), run.road.col(w), 2.0, 20.0, 200.0, 200);
      std::printf("seed %d wheel %d: in-band r %.4f\n", static_cast<int>(seed), w, r);
      EXPECT_GT(r, 0.99) << "seed " << seed << " wheel " << w;
    }
  }
}

// Data drawn from the filter's own model at a speed per sample: with the
// right model the innovations are white with covariance S, so the mean
// normalised innovation squared over n samples is chi-square(7 n) / n:
// 7 +- 3 sqrt(14 / n) (three sigma). Returns the true road heights.
struct ModelData {
  Mat acc, road;
};
ModelData DrawFromModel(const vehicle::VehicleParams& p, const RoadSmootherOptions& o,
                        const Vec& speed, double dt, std::uint64_t seed) {
  Rng rng(seed);
  const long n = speed.size();
  ModelData d{Mat(n, 7), Mat(n, 4)};
  auto normal = [&](long size) {
    Vec v(size);
    for (long i = 0; i < size; ++i) v(i) = rng.Normal();
    return v;
  };
  DiscreteModel m = Discretise(p, o, speed(0), dt);
  // Start from the stationary state: run the model from rest for a while.
  Vec x = Vec::Zero(22);
  Mat lq = Eigen::LLT<Mat>(m.Q + 1e-30 * Mat::Identity(22, 22)).matrixL();
  for (int k = 0; k < 4000; ++k) x = m.F * x + lq * normal(22);
  double v_last = speed(0);
  for (long k = 0; k < n; ++k) {
    if (speed(k) != v_last) {
      m = Discretise(p, o, speed(k), dt);
      lq = Eigen::LLT<Mat>(m.Q + 1e-30 * Mat::Identity(22, 22)).matrixL();
      v_last = speed(k);
    }
    if (k > 0) x = m.F * x + lq * normal(22);
    d.acc.row(k) = (m.H * x + o.noise_rms_m_per_s2 * normal(7)).transpose();
    d.road.row(k) = x.segment(14, 4).transpose();
  }
  return d;
}

// Measured over seeds 1-6: mean NIS 6.93-6.99 at n = 6000 (bounds 6.86-7.14);
// with the noise believed 10 x too large, far below.
TEST(RoadSmootherTest, InnovationsAreConsistentOnDataFromTheModel) {
  const vehicle::VehicleParams lin = vehicle::Linearised(Jeep());
  RoadSmootherOptions o;
  o.tie_front_rear = false;
  const long n = 6000;
  const double bound = 3 * std::sqrt(14.0 / n);
  for (std::uint64_t seed : {1, 2}) {
    const ModelData d = DrawFromModel(lin, o, Vec::Constant(n, 20.0), 1.0 / 200, seed);
    const RoadEstimate e = EstimateRoad(lin, d.acc, Vec::Constant(n, 20.0), Vec(), 200.0, o);
    std::printf("seed %d: %s\n", static_cast<int>(seed), e.summary.BriefReport().c_str());
    EXPECT_NEAR(e.summary.mean_nis, 7.0, bound) << "seed " << seed;
    // A filter that believed the sensors 10 x noisier than they are is off.
    RoadSmootherOptions wrong = o;
    wrong.noise_rms_m_per_s2 *= 10;
    const RoadEstimate f = EstimateRoad(lin, d.acc, Vec::Constant(n, 20.0), Vec(), 200.0, wrong);
    EXPECT_LT(f.summary.mean_nis, 7.0 - bound) << "seed " << seed;
  }
}

// The noise estimate on data from the filter's own model (noise 1 m/s^2):
// started 10 x too high, it finds the noise and the filter ends consistent.
// Measured over seeds 1-6: mean NIS 6.929-7.004 (bounds 6.86-7.14), noise
// RMS 0.981-1.023 on every channel (threshold 1 +- 0.1), 4-5 updates.
TEST(RoadSmootherTest, EstimatedNoiseMakesTheFilterConsistent) {
  const vehicle::VehicleParams lin = vehicle::Linearised(Jeep());
  RoadSmootherOptions o;
  o.tie_front_rear = false;
  const long n = 6000;
  const double bound = 3 * std::sqrt(14.0 / n);
  for (std::uint64_t seed : {1, 2}) {
    const ModelData d = DrawFromModel(lin, o, Vec::Constant(n, 20.0), 1.0 / 200, seed);
    RoadSmootherOptions est = o;
    est.noise_rms_m_per_s2 = 10;
    est.estimate_noise = true;
    const RoadEstimate e = EstimateRoad(lin, d.acc, Vec::Constant(n, 20.0), Vec(), 200.0, est);
    std::printf("seed %d: %s\n", static_cast<int>(seed), e.summary.BriefReport().c_str());
    EXPECT_NEAR(e.summary.mean_nis, 7.0, bound) << "seed " << seed;
    for (int c = 0; c < 7; ++c) EXPECT_NEAR(e.summary.noise_rms(c), 1.0, 0.1) << "channel " << c;
  }
}

// Speed changing within the run (8 -> 25 -> 12 m/s): the model's time
// constants follow the speed (one (F, Q) per speed step), the filter stays
// consistent and the smoothed road follows the truth. Measured over seeds
// 1-6: mean NIS 6.91-6.99 (bounds 6.86-7.14), in-band correlation
// 0.951-0.994 of the smoothed heights with the truth (threshold 0.85);
// with the noise estimated (from 10 x), seeds 1-6: mean NIS 6.946-7.009,
// bounce noise RMS 0.991-1.010 (threshold 1 +- 0.1).
TEST(RoadSmootherTest, FollowsAChangingSpeed) {
  const vehicle::VehicleParams lin = vehicle::Linearised(Jeep());
  RoadSmootherOptions o;
  o.tie_front_rear = false;
  o.speed_step_m_per_s = 0.25;
  const long n = 6000;
  Vec v(n);
  for (long k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / (n - 1);
    v(k) = s < 0.5 ? 8 + 34 * s : 25 - 26 * (s - 0.5);
    v(k) = std::round(v(k) / o.speed_step_m_per_s) * o.speed_step_m_per_s;
  }
  const double bound = 3 * std::sqrt(14.0 / n);
  for (std::uint64_t seed : {1, 2}) {
    const ModelData d = DrawFromModel(lin, o, v, 1.0 / 200, seed);
    const RoadEstimate e = EstimateRoad(lin, d.acc, v, Vec(), 200.0, o);
    std::printf("seed %d: %s\n", static_cast<int>(seed), e.summary.BriefReport().c_str());
    EXPECT_NEAR(e.summary.mean_nis, 7.0, bound) << "seed " << seed;
    EXPECT_GT(e.summary.speed_models, 50);
    // The noise estimate at a changing speed (full filter passes): started
    // 10 x too high it ends consistent too.
    RoadSmootherOptions est = o;
    est.noise_rms_m_per_s2 = 10;
    est.estimate_noise = true;
    const RoadEstimate a = EstimateRoad(lin, d.acc, v, Vec(), 200.0, est);
    std::printf("seed %d, noise estimated: %s\n", static_cast<int>(seed),
                a.summary.BriefReport().c_str());
    EXPECT_NEAR(a.summary.mean_nis, 7.0, bound) << "seed " << seed;
    EXPECT_NEAR(a.summary.noise_rms(4), 1.0, 0.1) << "seed " << seed;
    for (int w = 0; w < 4; ++w) {
      // Long waves (here below 1 Hz: 0.04-0.125 cycle/m) do not reach the
      // accelerations; score the band they see.
      const double r = InBandCorrelation(e.road_m.col(w), d.road.col(w), 1.0, 20.0, 200.0, 200);
      std::printf("seed %d wheel %d: r %.4f\n", static_cast<int>(seed), w, r);
      EXPECT_GT(r, 0.85) << "seed " << seed << " wheel " << w;
    }
  }
}

TEST(RoadSmootherTest, RefusesBadOptionsAndData) {
  const vehicle::VehicleParams p = Jeep();
  RoadSmootherOptions o;
  o.gd_n0_m3 = -1;
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  const Mat acc = Mat::Zero(10, 7);
  EXPECT_THROW(EstimateRoad(p, acc, Vec::Constant(9, 20.0), Vec::LinSpaced(10, 0, 1), 200, o),
               InputError);
  EXPECT_THROW(EstimateRoad(p, acc, Vec::Constant(10, 0.0), Vec::LinSpaced(10, 0, 1), 200, o),
               InputError);
  EXPECT_THROW(
      EstimateRoad(p, Mat::Zero(10, 6), Vec::Constant(10, 20.0), Vec::LinSpaced(10, 0, 1), 200, o),
      InputError);
}

}  // namespace
}  // namespace roadprof::kalman
