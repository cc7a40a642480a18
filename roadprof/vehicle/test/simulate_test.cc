#include "roadprof/vehicle/simulate.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/common/units.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/testing/cli.h"

namespace roadprof::vehicle {
namespace {

road::RoadProfile MakeRoad(double length_m, double spacing_m,
                           const std::function<double(double)>& left,
                           const std::function<double(double)>& right) {
  road::RoadProfile r;
  r.x0_m = 0;
  r.spacing_m = spacing_m;
  const int n = static_cast<int>(std::lround(length_m / spacing_m)) + 1;
  r.left_m.resize(n);
  r.right_m.resize(n);
  for (int i = 0; i < n; ++i) {
    r.left_m[i] = left(i * spacing_m);
    r.right_m[i] = right(i * spacing_m);
  }
  return r;
}

road::RoadProfile RandomRoad(double length_m, std::uint64_t seed, double rms_m = 0.01) {
  Rng rng(seed);
  road::RoadProfile r = MakeRoad(
      length_m, 0.05, [](double) { return 0.0; }, [](double) { return 0.0; });
  // A random walk low-passed by a moving average: a rough but smooth-ish road.
  double a = 0, b = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    a = 0.995 * a + rms_m * 0.1 * rng.Normal();
    b = 0.995 * b + rms_m * 0.1 * rng.Normal();
    r.left_m[i] = a;
    r.right_m[i] = b;
  }
  return r;
}

// Half-cosine bump of `height_m` and `length_m` starting at x0 (left track only
// if `left_only`).
double Bump(double x, double x0, double length_m, double height_m) {
  if (x < x0 || x > x0 + length_m) return 0.0;
  return 0.5 * height_m * (1 - std::cos(2 * kPi * (x - x0) / length_m));
}

TEST(SimulateTest, FlatRoadGivesZeroAccelerations) {
  // A flat but tilted road, off zero height: the start is in equilibrium.
  const auto road = MakeRoad(
      200, 0.05, [](double) { return 0.03; }, [](double) { return -0.02; });
  SimulationOptions o;
  const vehicle::Run run = Simulate(DefaultJeep(), road, o);
  ASSERT_GT(run.t_s.size(), 1000);
  EXPECT_LT(run.acc.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(run.road(0, 0), 0.03, 1e-15);
  EXPECT_NEAR(run.road(100, 3), -0.02, 1e-15);
  EXPECT_EQ(run.internal_steps_per_sample, 4);  // 1.25 ms at 200 Hz
  // Time and distance columns.
  EXPECT_DOUBLE_EQ(run.t_s[200], 1.0);
  EXPECT_NEAR(run.x_m[0], DefaultJeep().wheelbase_m, 1e-12);
  EXPECT_NEAR(run.x_m[200], DefaultJeep().wheelbase_m + 30.0, 1e-9);
  EXPECT_NEAR(run.x_m[run.x_m.size() - 1], 200.0, 30.0 / 200);
}

TEST(SimulateTest, RearInputsLagFrontInputsByWheelbaseOverSpeed) {
  const VehicleParams p = DefaultJeep();
  const auto road = RandomRoad(300, 11);
  SimulationOptions o;
  o.speed_m_per_s = 22.8;  // wheelbase / speed = 0.1 s = 20 samples at 200 Hz
  const vehicle::Run run = Simulate(p, road, o);
  const Eigen::Index n = run.t_s.size(), lag = 20;
  for (Eigen::Index i = 0; i + lag < n; ++i) {
    ASSERT_NEAR(run.road(i + lag, 2), run.road(i, 0), 1e-12) << i;
    ASSERT_NEAR(run.road(i + lag, 3), run.road(i, 1), 1e-12) << i;
  }
  // A single bump under the left track: the rear-left wheel's largest
  // acceleration comes wheelbase / speed after the front-left wheel's.
  const auto bump = MakeRoad(
      100, 0.01, [](double x) { return Bump(x, 30, 0.3, 0.01); }, [](double) { return 0.0; });
  const vehicle::Run b = Simulate(p, bump, o);
  Eigen::Index i_fl, i_rl;
  b.acc.col(0).cwiseAbs().maxCoeff(&i_fl);
  b.acc.col(2).cwiseAbs().maxCoeff(&i_rl);
  EXPECT_NEAR(static_cast<double>(i_rl - i_fl), 20.0, 1.0);
  // and nothing happens at the rear before the bump reaches it, beyond what
  // the body passes on.
  EXPECT_LT(b.acc.col(2).head(i_fl + 10).cwiseAbs().maxCoeff(),
            0.1 * b.acc.col(2).cwiseAbs().maxCoeff());
}

TEST(SimulateTest, SineSweepReproducesTheAnalyticFrequencyResponse) {
  const VehicleParams lp = Linearised(DefaultJeep());
  const LinearModel lin(lp);
  const double v = 20.0, amp = 0.01, phase_right = 1.0;
  for (double f : {0.7, 1.2, 2.0, 3.5, 6.0, 9.0, 11.0, 15.0, 25.0}) {
    const double k = 2 * kPi * f / v;                       // rad per m
    const double dur = 2.0 + 8.0 / std::max(f, 1.0) + 2.0;  // transient, then >= 2 s
    const auto road = MakeRoad(
        v * dur + 3.0, std::min(0.01, v / f / 200), [&](double x) { return amp * std::sin(k * x); },
        [&](double x) { return amp * std::sin(k * x + phase_right); });
    SimulationOptions o;
    o.speed_m_per_s = v;
    o.duration_s = dur;
    const vehicle::Run run = Simulate(lp, road, o);
    // Least-squares fit of y = a sin(wt) + b cos(wt) + c over the last 2 s.
    const double w = 2 * kPi * f;
    const Eigen::Index n = run.t_s.size(), m = static_cast<Eigen::Index>(2.0 * 200);
    Eigen::MatrixXd basis(m, 3);
    for (Eigen::Index i = 0; i < m; ++i) {
      const double t = run.t_s[n - m + i];
      basis.row(i) << std::sin(w * t), std::cos(w * t), 1.0;
    }
    // Road phasors: z_w(t) = Im(A_w e^{i w t}).
    const double x0 = run.x_m[0], wb = lp.wheelbase_m;
    const std::complex<double> I(0, 1);
    Eigen::Matrix<std::complex<double>, 4, 1> r;
    r << amp * std::exp(I * (k * x0)), amp * std::exp(I * (k * x0 + phase_right)),
        amp * std::exp(I * (k * (x0 - wb))), amp * std::exp(I * (k * (x0 - wb) + phase_right));
    const Eigen::Matrix<std::complex<double>, 7, 1> expect = lin.AccelerationResponse(f) * r;
    for (int c = 0; c < 7; ++c) {
      const Eigen::Vector3d ab = basis.colPivHouseholderQr().solve(run.acc.col(c).tail(m));
      const std::complex<double> got(ab[0], ab[1]);
      EXPECT_LT(std::abs(got - expect[c]), 0.02 * std::abs(expect[c]))
          << "f " << f << " Hz channel " << c << " got " << got << " expected " << expect[c];
    }
    // The road columns are the true heights.
    EXPECT_NEAR(run.road(n - 1, 0), amp * std::sin(k * run.x_m[n - 1]), 1e-3 * amp);
  }
}

TEST(SimulateTest, DamperAsymmetryBreaksTheMirrorSymmetryOfTheResponse) {
  auto run_bump = [](const VehicleParams& p, double height) {
    const auto road = MakeRoad(
        80, 0.02, [&](double x) { return Bump(x, 20, 2.0, height); },
        [&](double x) { return Bump(x, 20, 2.0, 0.5 * height); });
    SimulationOptions o;
    o.speed_m_per_s = 15;
    return Simulate(p, road, o).acc;
  };
  const VehicleParams p = DefaultJeep(), lp = Linearised(p);
  // Linear: a dip gives exactly the negative of the bump's response.
  const Mat up = run_bump(lp, 0.03), down = run_bump(lp, -0.03);
  EXPECT_LT((up + down).cwiseAbs().maxCoeff(), 1e-9 * up.cwiseAbs().maxCoeff());
  // Nonlinear: rebound is stiffer than bump, so they differ clearly.
  const Mat nup = run_bump(p, 0.03), ndown = run_bump(p, -0.03);
  EXPECT_GT((nup + ndown).norm(), 0.1 * nup.norm());
}

TEST(SimulateTest, TyresLiftOffAndStopsActOnALargeBump) {
  const VehicleParams p = DefaultJeep();
  const auto road = MakeRoad(
      80, 0.01, [](double x) { return Bump(x, 20, 0.8, 0.12); },
      [](double x) { return Bump(x, 20, 0.8, 0.12); });
  SimulationOptions o;
  o.speed_m_per_s = 20;
  const vehicle::Run run = Simulate(p, road, o);
  // Lift-off: the front tyres carry exactly zero for a while, never tension.
  EXPECT_EQ(run.tyre_force_N.col(0).minCoeff(), 0.0);
  int airborne = 0;
  for (Eigen::Index i = 0; i < run.t_s.size(); ++i) airborne += run.tyre_force_N(i, 0) == 0.0;
  EXPECT_GE(airborne, 2);
  // The linear variant pulls the wheel down instead.
  const vehicle::Run lin = Simulate(Linearised(p), road, o);
  EXPECT_LT(lin.tyre_force_N.col(0).minCoeff(), -100.0);
  // The bump stop is reached; without stops the suspension goes further.
  EXPECT_GT(run.deflection_m.col(0).maxCoeff(), p.front.bump_travel_m);
  VehicleParams no_stops = p;
  no_stops.stops.bump_stiffness_N_per_m = 0;
  const vehicle::Run free = Simulate(no_stops, road, o);
  EXPECT_GT(free.deflection_m.col(0).maxCoeff(), run.deflection_m.col(0).maxCoeff() + 0.005);
}

TEST(SimulateTest, NoiseIsSeededAndHasTheRequestedRms) {
  const auto road = RandomRoad(400, 5);
  SimulationOptions o;
  const vehicle::Run clean = Simulate(DefaultJeep(), road, o);
  o.noise_rms_m_per_s2 = 0.2;
  o.noise_rms_rad_per_s2 = 0.05;
  o.seed = 42;
  const vehicle::Run a = Simulate(DefaultJeep(), road, o), b = Simulate(DefaultJeep(), road, o);
  EXPECT_EQ(a.acc, b.acc);
  o.seed = 43;
  const vehicle::Run c = Simulate(DefaultJeep(), road, o);
  EXPECT_NE(a.acc, c.acc);
  const Mat noise = a.acc - clean.acc;
  const double n = static_cast<double>(noise.rows());
  for (int ch = 0; ch < 7; ++ch) {
    const double rms = std::sqrt(noise.col(ch).squaredNorm() / n);
    EXPECT_NEAR(rms, ch < 5 ? 0.2 : 0.05, 0.05 * (ch < 5 ? 0.2 : 0.05)) << ch;
  }
  EXPECT_EQ(a.road, clean.road);
}

TEST(SimulateTest, ShortRoadsAndBadOptionsAreErrors) {
  const auto road = RandomRoad(100, 1);
  SimulationOptions o;
  o.duration_s = 4.0;  // 2.28 + 120 m > 100 m
  try {
    Simulate(DefaultJeep(), road, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "x_m");
    EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos);
  }
  o.duration_s = 0;
  o.start_m = 1.0;  // rear axle would start before the road
  EXPECT_THROW(Simulate(DefaultJeep(), road, o), InputError);
  o.start_m.reset();
  o.speed_m_per_s = -3;
  EXPECT_THROW(Simulate(DefaultJeep(), road, o), InputError);
  SimulationOptions bad;
  bad.rate_hz = 0;
  EXPECT_THROW(bad.Validate(), InputError);
  // A road shorter than the wheelbase cannot start a run.
  EXPECT_THROW(Simulate(DefaultJeep(), RandomRoad(2.0, 1), SimulationOptions{}), InputError);
}

TEST(SimulateTest, RunCsvRoundTripAndRefusals) {
  testing::TempDir dir;
  const vehicle::Run run = Simulate(DefaultJeep(), RandomRoad(60, 2), SimulationOptions{});
  WriteRunCsv(dir.File("run.csv"), run, {"a comment"});
  const vehicle::Run back = ReadRunCsv(dir.File("run.csv"));
  EXPECT_EQ(back.t_s, run.t_s);
  EXPECT_EQ(back.x_m, run.x_m);
  EXPECT_EQ(back.acc, run.acc);
  EXPECT_EQ(back.road, run.road);
  EXPECT_NEAR(back.rate_hz(), 200.0, 1e-9);
  // Accelerations only is a valid run (an estimate's input).
  const std::string header = "t_s,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,acc_roll\n";
  const vehicle::Run only =
      ReadRunCsv(dir.Write("acc.csv", header + "0,1,2,3,4,5,6,7\n0.005,1,2,3,4,5,6,7\n"));
  EXPECT_EQ(only.road.cols(), 0);
  EXPECT_EQ(only.x_m.size(), 0);
  // Missing channel, uneven time, partial road columns.
  EXPECT_THROW(ReadRunCsv(dir.Write("m.csv", "t_s,acc_fl\n0,1\n0.1,2\n")), InputError);
  EXPECT_THROW(ReadRunCsv(dir.Write("u.csv", header + "0,1,2,3,4,5,6,7\n0.005,1,2,3,4,5,6,7\n"
                                                      "0.02,1,2,3,4,5,6,7\n")),
               InputError);
  try {
    ReadRunCsv(dir.Write("p.csv",
                         "t_s,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,acc_roll,"
                         "road_fl\n0,1,2,3,4,5,6,7,0\n0.005,1,2,3,4,5,6,7,0\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "road_fr");
  }
}

// On a rough road with tyre lift-off and stop contacts the
// default step gives every channel within 1 % RMS of a 62.5 us reference
// (before contact events were located and the accelerations window-averaged,
// with the jeep's old damper reading: 0.8 % on the paper's E roads, 14-17 %
// on the F roads; with that reading and the new integrator 0.14 % and 4-6 %).
TEST(SimulateTest, DefaultStepMatchesAFineStepReferenceOnARoughRoadWithLiftOff) {
  road::SynthesisOptions so;
  so.road_class = 'F';  // the paper's roughest
  so.length_m = 300;
  so.spacing_m = 0.05;
  so.n_min_cpm = 0.1;
  so.n_max_cpm = 1;
  so.tracks = 2;
  so.seed = 104;
  const road::RoadProfile road = road::SynthesizeRoad(so);
  SimulationOptions o;
  const vehicle::Run run = Simulate(DefaultJeep(), road, o);
  SimulationOptions fine = o;
  fine.max_step_s = 6.25e-5;
  const vehicle::Run ref = Simulate(DefaultJeep(), road, fine);
  // The case has what made the step matter: lift-off and stop contacts.
  EXPECT_GT((run.tyre_force_N.array() <= 0.0).count(), 20);
  const VehicleParams p = DefaultJeep();
  const auto d = run.deflection_m.array();
  EXPECT_GT((d.leftCols(2) > p.front.bump_travel_m).count() +
                (d.rightCols(2) > p.rear.bump_travel_m).count() +
                (d.leftCols(2) < -p.front.rebound_travel_m).count() +
                (d.rightCols(2) < -p.rear.rebound_travel_m).count(),
            5);
  EXPECT_GT(run.located_events, 1000);
  for (int c = 0; c < 7; ++c) {
    const double err = (run.acc.col(c) - ref.acc.col(c)).norm() / ref.acc.col(c).norm();
    EXPECT_LT(err, 0.01) << "channel " << c << ": " << err;  // measured 0.12-0.24 % (via the CLI)
  }
}

}  // namespace
}  // namespace roadprof::vehicle
