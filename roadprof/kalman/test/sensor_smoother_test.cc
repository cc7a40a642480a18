// The smoother on a sensor set: the observation matrix from the sensor
// list, the seven channels as a set agreeing with the built-in path, and
// the road recovered from body-only and axle-only sets on the linear jeep.
#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/kalman/road_smoother.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/signal/filter.h"
#include "roadprof/signal/stats.h"
#include "roadprof/testing/data.h"
#include "roadprof/vehicle/model.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::kalman {
namespace {

using roadprof::testing::kSensorDir;

vehicle::Run SimulateBroadband(const vehicle::VehicleParams& p, char cls, double speed,
                               std::uint64_t seed) {
  road::SynthesisOptions ro;
  ro.road_class = cls;
  ro.length_m = 400;
  ro.n_min_cpm = 0.05;
  ro.n_max_cpm = 2.0;
  ro.seed = seed;
  vehicle::SimulationOptions so;
  so.speed_m_per_s = speed;
  return vehicle::Simulate(p, road::SynthesizeRoad(ro), so);
}

double InBand(const Vec& est, const Vec& truth, double fs, long skip) {
  auto band = [&](const Vec& x) {
    return Vec(signal::FiltFilt(signal::ButterworthLowPass(4, 20.0, fs), x) -
               signal::FiltFilt(signal::ButterworthLowPass(4, 2.0, fs), x));
  };
  const Vec a = band(est), b = band(truth);
  const long m = a.size() - 2 * skip;
  return signal::PearsonCorrelation(a.segment(skip, m), b.segment(skip, m));
}

TEST(SensorSmootherTest, ObservationRowsFollowTheSensorList) {
  const vehicle::VehicleParams jeep = vehicle::DefaultJeep();
  const vehicle::SensorSet phone = vehicle::ReadSensorToml(kSensorDir + "phone.toml");
  RoadSmootherOptions o;
  const DiscreteModel seven = Discretise(jeep, o, 20, 0.005);
  const DiscreteModel m = Discretise(jeep, phone, o, 20, 0.005);
  ASSERT_EQ(m.H.rows(), 3);
  // Accelerometer at (0.6, 0.15): bounce - 0.6 pitch + 0.15 roll rows.
  const Mat expect = seven.H.row(4) - 0.6 * seven.H.row(5) + 0.15 * seven.H.row(6);
  EXPECT_LT((m.H.row(0) - expect).cwiseAbs().maxCoeff(), 1e-12 * expect.cwiseAbs().maxCoeff());
  // Gyros: the pitch and roll rate states, nothing else.
  Mat gyro = Mat::Zero(2, 22);
  gyro(0, 7 + vehicle::kBodyPitch) = 1;
  gyro(1, 7 + vehicle::kBodyRoll) = 1;
  EXPECT_EQ(Mat(m.H.bottomRows(2)), gyro);
}

TEST(SensorSmootherTest, TheSevenChannelsAsASetAgreeWithTheBuiltInPath) {
  const vehicle::VehicleParams jeep = vehicle::DefaultJeep();
  const vehicle::Run run = SimulateBroadband(jeep, 'D', 20, 3);
  const Vec v = Vec::Constant(run.t_s.size(), 20.0);
  RoadSmootherOptions o;
  o.gd_n0_m3 = 1024e-6;
  const RoadEstimate a = EstimateRoad(jeep, run.acc, v, run.x_m, 200, o);
  const RoadEstimate b =
      EstimateRoad(jeep, vehicle::PaperSevenSensors(jeep), run.acc, v, run.x_m, 200, o);
  // A sensor set takes the steady-state filter after 256 samples on one
  // speed model (road_smoother.cc), where the seven channels' own path
  // waits for its covariance to converge: measured 1.1e-3 of the largest
  // height apart.
  EXPECT_LT((a.road_m - b.road_m).cwiseAbs().maxCoeff(), 3e-3 * a.road_m.cwiseAbs().maxCoeff());
  o.estimate_noise = true;
  const RoadEstimate c = EstimateRoad(jeep, run.acc, v, run.x_m, 200, o);
  const RoadEstimate d =
      EstimateRoad(jeep, vehicle::PaperSevenSensors(jeep), run.acc, v, run.x_m, 200, o);
  EXPECT_NEAR(c.summary.noise_iterations, d.summary.noise_iterations, 1);
  EXPECT_LT((c.summary.noise_rms - d.summary.noise_rms).cwiseAbs().maxCoeff(),
            0.01 * c.summary.noise_rms.maxCoeff());
}

// The linear jeep (tyres down, no model error), class C at 20 m/s, seed 1:
// r in band (2-20 Hz) on the front wheels. Measured: phone 0.910 and 0.915
// (threshold 0.85), axles4 0.999 (threshold 0.99).
TEST(SensorSmootherTest, BodyOnlyAndAxleOnlySetsRecoverTheLinearJeepsRoad) {
  const vehicle::VehicleParams lin = vehicle::Linearised(vehicle::DefaultJeep());
  const vehicle::Run run = SimulateBroadband(lin, 'C', 20, 1);
  const Vec v = Vec::Constant(run.t_s.size(), 20.0);
  RoadSmootherOptions o;
  o.gd_n0_m3 = 256e-6;
  o.noise_rms_m_per_s2 = 0.01;
  o.noise_rms_rad_per_s = 1e-4;
  for (const char* file : {"phone.toml", "axles4.toml"}) {
    vehicle::SensorSet set = vehicle::ReadSensorToml(kSensorDir + file);
    for (auto& s : set.sensors) s.noise_rms = 0;
    const Mat y = vehicle::SensorReadings(set, lin, run, 1);
    const RoadEstimate e = EstimateRoad(lin, set, y, v, run.x_m, 200, o);
    for (int w = 0; w < 2; ++w) {
      const double r = InBand(e.road_m.col(w), run.road.col(w), 200, 600);
      EXPECT_GT(r, std::string(file) == "phone.toml" ? 0.85 : 0.99) << file << " wheel " << w;
    }
  }
}

TEST(SensorSmootherTest, RefusesTheAirborneFlagAndAWrongColumnCount) {
  const vehicle::VehicleParams jeep = vehicle::DefaultJeep();
  const vehicle::SensorSet phone = vehicle::ReadSensorToml(kSensorDir + "phone.toml");
  const Mat y = Mat::Zero(100, 3);
  const Vec v = Vec::Constant(100, 20.0), x = Vec::LinSpaced(100, 0, 10);
  RoadSmootherOptions o;
  EXPECT_THROW(EstimateRoad(jeep, phone, Mat::Zero(100, 7), v, x, 200, o), InputError);
  o.airborne_inflation = true;
  EXPECT_THROW(EstimateRoad(jeep, phone, y, v, x, 200, o), InputError);
}

}  // namespace
}  // namespace roadprof::kalman
