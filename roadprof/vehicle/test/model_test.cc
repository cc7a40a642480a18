#include "roadprof/vehicle/model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "roadprof/common/rng.h"
#include "roadprof/common/units.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

// Zero-damping variant: dampers and tyre damping removed.
VehicleParams Undamped(VehicleParams p) {
  p.front.damper = {{-1, 0, 1}, {0, 0, 0}};
  p.rear.damper = {{-1, 0, 1}, {0, 0, 0}};
  p.tyre.damping_N_s_per_m = 0;
  return p;
}

// Prony fit of a single damped mode: y[n+1] = c1 y[n] + c2 y[n-1] by least
// squares; the roots of z^2 - c1 z - c2 give lambda = log(z) / h.
std::complex<double> FitMode(const Vec& y, double h) {
  const Eigen::Index n = y.size();
  Eigen::MatrixXd a(n - 2, 2);
  Eigen::VectorXd b(n - 2);
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    a(i - 1, 0) = y[i];
    a(i - 1, 1) = y[i - 1];
    b[i - 1] = y[i + 1];
  }
  const Eigen::Vector2d c = a.colPivHouseholderQr().solve(b);
  const std::complex<double> disc = std::sqrt(std::complex<double>(c[0] * c[0] + 4 * c[1]));
  const std::complex<double> z = 0.5 * (c[0] + disc);
  return std::log(z) / h;
}

// Frequency from the time between the first and the third zero crossing
// (one full period, whatever the asymmetry of the damping).
double CrossingFrequency(const Vec& y, double h) {
  std::vector<double> t;
  for (Eigen::Index i = 0; i + 1 < y.size() && t.size() < 3; ++i)
    if ((y[i] < 0) != (y[i + 1] < 0)) t.push_back(h * (i + y[i] / (y[i] - y[i + 1])));
  return t.size() < 3 ? 0.0 : 1.0 / (t[2] - t[0]);
}

State ModeState(const LinearModel& lin, const Mode& mode, double amplitude) {
  // Dynamic sizes for the solvers here: fixed ones cost much compile time.
  const Eigen::EigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(lin.StateMatrix())};
  // Pick the eigenvector whose eigenvalue matches the mode.
  int best = 0;
  double err = 1e300;
  for (int i = 0; i < 14; ++i) {
    const std::complex<double> l = es.eigenvalues()[i];
    const double e = std::abs(l.imag() / (2 * kPi) - mode.damped_frequency_hz) +
                     std::abs(-l.real() / std::abs(l) - mode.damping_ratio);
    if (l.imag() > 0 && e < err) err = e, best = i;
  }
  Eigen::Matrix<std::complex<double>, 14, 1> v = es.eigenvectors().col(best);
  v /= v[mode.dominant_dof];
  State s{};
  for (int i = 0; i < 14; ++i) s[i] = amplitude * v[i].real();
  return s;
}

TEST(ModelTest, NonlinearModelWithLinearisedParamsIsTheLinearModel) {
  const VehicleParams lp = Linearised(DefaultJeep());
  const RideModel model(lp);
  const LinearModel lin(DefaultJeep());
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    State s{};
    RoadInput r;
    Eigen::Matrix<double, 7, 1> q, v;
    Eigen::Matrix<double, 4, 1> z, zr;
    for (int i = 0; i < 7; ++i) s[i] = q[i] = 0.05 * rng.Normal();
    for (int i = 0; i < 7; ++i) s[7 + i] = v[i] = 0.5 * rng.Normal();
    for (int w = 0; w < 4; ++w) r.z_m[w] = z[w] = 0.05 * rng.Normal();
    for (int w = 0; w < 4; ++w) r.rate_m_per_s[w] = zr[w] = 0.5 * rng.Normal();
    State ds;
    model.Derivative(s, r, ds);
    const Eigen::Matrix<double, 7, 1> expect = lin.M().diagonal().cwiseInverse().cwiseProduct(
        -lin.K() * q - lin.C() * v + lin.Kr() * z + lin.Cr() * zr);
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(ds[i], v[i], 1e-15);
      EXPECT_NEAR(ds[7 + i], expect[i], 1e-9 * (1 + std::abs(expect[i]))) << "dof " << i;
    }
    const Accelerations a = model.Outputs(ds);
    const Eigen::Matrix<double, 7, 1> out = lin.Out() * expect;
    for (int c = 0; c < 7; ++c) EXPECT_NEAR(a[c], out[c], 1e-9 * (1 + std::abs(out[c])));
  }
}

TEST(ModelTest, EquilibriumOnATiltedRoadHasZeroAccelerations) {
  const RideModel model(DefaultJeep());
  RoadInput r;
  r.z_m = {0.03, -0.02, 0.05, 0.01};
  const State s = model.Equilibrium(r);
  State ds;
  model.Derivative(s, r, ds);
  for (int i = 0; i < 14; ++i) EXPECT_NEAR(ds[i], 0.0, 1e-11) << i;
  // The axles follow the road; the springs carry the load again.
  EXPECT_NEAR(s[kFrontRoll], (0.03 + 0.02) / 1.45, 2e-3);
}

TEST(ModelTest, JeepModesAreWhereARideEngineerExpectsThem) {
  const auto modes = LinearModel(DefaultJeep()).Modes();
  ASSERT_EQ(modes.size(), 7u);
  for (int i = 0; i < 3; ++i) {  // body: pitch, roll, bounce
    EXPECT_GT(modes[i].natural_frequency_hz, 1.0);
    EXPECT_LT(modes[i].natural_frequency_hz, 2.5);
    EXPECT_GT(modes[i].damping_ratio, 0.25);
    EXPECT_LT(modes[i].damping_ratio, 0.35);
    EXPECT_LE(modes[i].dominant_dof, kBodyRoll);
  }
  for (int i = 3; i < 7; ++i) {  // axle hop and tramp
    EXPECT_GT(modes[i].natural_frequency_hz, 8.0);
    EXPECT_LT(modes[i].natural_frequency_hz, 12.0);
    EXPECT_GE(modes[i].dominant_dof, kFrontBounce);
  }
}

TEST(ModelTest, EigenvaluesAgreeWithTheSimulatedFreeResponse) {
  const VehicleParams lp = Linearised(DefaultJeep());
  const LinearModel lin(lp);
  const double h = 1e-3;
  for (const Mode& mode : lin.Modes()) {
    const FreeResponse fr = SimulateFree(lp, ModeState(lin, mode, 0.01), h, 1500);
    const std::complex<double> lambda = FitMode(fr.state.col(mode.dominant_dof), h);
    EXPECT_NEAR(lambda.imag() / (2 * kPi), mode.damped_frequency_hz,
                1e-4 * mode.damped_frequency_hz)
        << DofName(mode.dominant_dof);
    EXPECT_NEAR(-lambda.real() / std::abs(lambda), mode.damping_ratio, 1e-4)
        << DofName(mode.dominant_dof);
  }
  // The nonlinear jeep at small amplitude (dampers below their knee, so the
  // equivalent rate is the mean of bump and rebound; its response is not a
  // pure damped sine, so the period is timed from zero crossings): the body
  // modes' periods within 5 % of the linearised ones. (The heavily damped
  // axle modes are not single sines under asymmetric damping; their elastic
  // part is checked undamped below.)
  const VehicleParams p = DefaultJeep();
  const auto modes = lin.Modes();
  for (int i = 0; i < 3; ++i) {
    const Mode& mode = modes[i];
    const FreeResponse fr = SimulateFree(p, ModeState(lin, mode, 0.002), h, 1500);
    EXPECT_NEAR(CrossingFrequency(fr.state.col(mode.dominant_dof), h), mode.damped_frequency_hz,
                0.05 * mode.damped_frequency_hz)
        << DofName(mode.dominant_dof);
    // The linear model timed the same way agrees closely (the timing is sound).
    const FreeResponse fl = SimulateFree(lp, ModeState(lin, mode, 0.002), h, 1500);
    EXPECT_NEAR(CrossingFrequency(fl.state.col(mode.dominant_dof), h), mode.damped_frequency_hz,
                0.01 * mode.damped_frequency_hz);
  }
  // Undamped: the nonlinear model started in each undamped mode shape
  // (small amplitude) oscillates at the eigenfrequency of (K, M).
  const VehicleParams pu = Undamped(p);
  const LinearModel lu(pu);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges{Eigen::MatrixXd(lu.K()),
                                                                      Eigen::MatrixXd(lu.M())};
  for (int i = 0; i < 7; ++i) {
    const double f = std::sqrt(ges.eigenvalues()[i]) / (2 * kPi);
    Eigen::Matrix<double, 7, 1> v = ges.eigenvectors().col(i);
    Eigen::Index dom;
    v.cwiseAbs().cwiseProduct(lu.M().diagonal().cwiseSqrt()).maxCoeff(&dom);
    v /= v[dom];
    State s{};
    // 0.3 mm: the rear springs stay on the curve segment of their static
    // point (60.6 mm, 0.6 mm above a curve point).
    for (int j = 0; j < 7; ++j) s[j] = 3e-4 * v[j];
    const FreeResponse fr = SimulateFree(pu, s, 2e-4, static_cast<int>(1.5 / f / 2e-4));
    EXPECT_NEAR(CrossingFrequency(fr.state.col(dom), 2e-4), f, 2e-3 * f) << "undamped mode " << i;
  }
}

TEST(ModelTest, UndampedFreeVibrationKeepsItsEnergy) {
  const VehicleParams p = Undamped(DefaultJeep());
  State offset{};
  offset[kBodyBounce] = -0.02;  // compresses the progressive rear springs
  offset[kBodyPitch] = 0.007;
  offset[kBodyRoll] = 0.02;
  offset[kFrontBounce] = 0.01;
  offset[kRearRoll] = 0.005;
  const FreeResponse fr = SimulateFree(p, offset, 1e-3, 10000, 10);
  const FreeResponse rest = SimulateFree(p, State{}, 1e-3, 0);
  const double e0 = fr.energy_J[0] - rest.energy_J[0];  // oscillation energy
  ASSERT_GT(e0, 10.0);
  const double drift = (fr.energy_J.array() - fr.energy_J[0]).abs().maxCoeff();
  // RK4 at h = 1 ms: h * omega_max = 0.075; the energy error per step is
  // O((h omega)^5) ~ 1e-6 of the energy, and the curve kinks cost a little.
  EXPECT_LT(drift, 1e-5 * e0) << "drift " << drift << " J of " << e0 << " J";
  // The tyres stayed on the road and the stops were not hit, so this is
  // the smooth-force case; halving the step shrinks the drift.
  EXPECT_GT(fr.tyre_force_N.minCoeff(), 0.0);
  const FreeResponse half = SimulateFree(p, offset, 5e-4, 20000, 20);
  const double drift_half = (half.energy_J.array() - half.energy_J[0]).abs().maxCoeff();
  EXPECT_LT(drift_half, 0.5 * drift);
}

TEST(ModelTest, DampedEnergyNeverRises) {
  State offset{};
  offset[kBodyBounce] = 0.05;
  offset[kBodyRoll] = 0.03;
  offset[kFrontBounce] = -0.03;
  offset[kRearRoll] = 0.02;
  const FreeResponse fr = SimulateFree(DefaultJeep(), offset, 1e-3, 5000);
  const double e0 = fr.energy_J[0] - fr.energy_J.minCoeff();
  ASSERT_GT(e0, 10.0);
  double worst = -1e300;
  for (Eigen::Index i = 1; i < fr.energy_J.size(); ++i)
    worst = std::max(worst, fr.energy_J[i] - fr.energy_J[i - 1]);
  // Allow the integrator's own energy error per step (see the undamped test).
  EXPECT_LT(worst, 1e-8 * e0) << "largest rise " << worst << " J";
  EXPECT_LT(fr.energy_J[fr.energy_J.size() - 1] - fr.energy_J.minCoeff(), 1e-3 * e0);
}

TEST(ModelTest, HalvingTheStepShrinksTheErrorByTheOrderOfRk4) {
  const VehicleParams lp = Linearised(DefaultJeep());
  State offset{};
  offset[kBodyBounce] = 0.02;
  offset[kBodyPitch] = 0.01;
  offset[kFrontRoll] = 0.01;
  offset[kRearBounce] = -0.01;
  const double t_end = 1.0;
  auto final_state = [&](double h) {
    const int steps = static_cast<int>(std::lround(t_end / h));
    const FreeResponse fr = SimulateFree(lp, offset, h, steps, steps);
    return Eigen::Matrix<double, 14, 1>(fr.state.row(1).transpose());
  };
  const auto ref = final_state(1e-4);
  const double e1 = (final_state(4e-3) - ref).norm();
  const double e2 = (final_state(2e-3) - ref).norm();
  const double e3 = (final_state(1e-3) - ref).norm();
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3);
  EXPECT_NEAR(std::log2(e2 / e3), 4.0, 0.3);
}

TEST(ModelTest, RearSpringStiffensInTheModel) {
  // Push the body down by d (all springs compress by d): the restoring force
  // grows faster than linearly because of the rear springs; the linearised
  // model's is exactly linear.
  auto restoring = [](const VehicleParams& p, double d) {
    const RideModel m(p);
    State s = m.Equilibrium(RoadInput{});
    s[kBodyBounce] -= d;
    State ds;
    m.Derivative(s, RoadInput{}, ds);
    return ds[7 + kBodyBounce] * m.statics().sprung_mass_kg;
  };
  const VehicleParams p = DefaultJeep(), lp = Linearised(p);
  const double f1 = restoring(p, 0.03), f2 = restoring(p, 0.06);
  EXPECT_GT(f2 - f1, 1.1 * f1);
  EXPECT_NEAR(restoring(lp, 0.06), 2 * restoring(lp, 0.03), 1e-9 * f2);
  // The front is linear: the increments come from the rear curve.
  const double k_rear = (f2 - f1 - 2 * 22500 * 0.03) / (2 * 0.03);
  EXPECT_GT(k_rear, Statics(p).spring_rate_rear_N_per_m);
}

}  // namespace
}  // namespace roadprof::vehicle
