#include "roadprof/vehicle/model.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "roadprof/common/units.h"

namespace roadprof::vehicle {

std::string DofName(int dof) {
  static const char* names[kNumDof] = {"body bounce",       "body pitch",      "body roll",
                                       "front axle bounce", "front axle roll", "rear axle bounce",
                                       "rear axle roll"};
  return (dof >= 0 && dof < kNumDof) ? names[dof] : "?";
}

RideModel::RideModel(const VehicleParams& p) : p_(p) {
  p_.Validate();
  statics_ = Statics(p_);
  springs_[0] = Spring(p_.front.spring, statics_.spring_deflection_front_m);
  springs_[1] = Spring(p_.rear.spring, statics_.spring_deflection_rear_m);
  dampers_[0] = Damper(p_.front.damper);
  dampers_[1] = Damper(p_.rear.damper);
  const AxleParams* axles[2] = {&p_.front, &p_.rear};
  auto kinked = [](const CurveParams& c) {
    for (std::size_t i = 2; i < c.x.size(); ++i) {
      const double s0 = (c.force_N[i - 1] - c.force_N[i - 2]) / (c.x[i - 1] - c.x[i - 2]);
      const double s1 = (c.force_N[i] - c.force_N[i - 1]) / (c.x[i] - c.x[i - 1]);
      if (std::abs(s1 - s0) > 1e-12 * std::max(std::abs(s0), std::abs(s1))) return true;
    }
    return false;
  };
  for (int a = 0; a < 2; ++a) {
    spring_kinked_[a] = kinked(axles[a]->spring);
    damper_kinked_[a] = kinked(axles[a]->damper);
  }
  for (int a = 0; a < 2; ++a)
    stops_[a] = EndStops{axles[a]->bump_travel_m, axles[a]->rebound_travel_m,
                         p_.stops.bump_stiffness_N_per_m, p_.stops.rebound_stiffness_N_per_m};
  tyre_ = Tyre{p_.tyre.stiffness_N_per_m, p_.tyre.damping_N_s_per_m, p_.tyre.lift_off};
  const double xa[2] = {statics_.sprung_cg_to_front_axle_m, -statics_.sprung_cg_to_rear_axle_m};
  const double td[2] = {statics_.tyre_deflection_front_m, statics_.tyre_deflection_rear_m};
  for (int c = 0; c < 4; ++c) {
    const int a = c / 2;
    const double side = (c % 2 == 0) ? 1.0 : -1.0;  // left, right
    corners_[c] = Corner{xa[a],
                         side * 0.5 * axles[a]->spring_spacing_m,
                         side * 0.5 * axles[a]->damper_spacing_m,
                         side * 0.5 * axles[a]->track_m,
                         a,
                         td[a]};
  }
  mass_ = {statics_.sprung_mass_kg,   p_.pitch_inertia_kg_m2,      p_.roll_inertia_kg_m2,
           p_.front.unsprung_mass_kg, p_.front.roll_inertia_kg_m2, p_.rear.unsprung_mass_kg,
           p_.rear.roll_inertia_kg_m2};
  for (int i = 0; i < kNumDof; ++i) inv_mass_[i] = 1.0 / mass_[i];
  gravity_ = {-kGravity_m_per_s2, 0, 0, -kGravity_m_per_s2, 0, -kGravity_m_per_s2, 0};
}

void RideModel::Derivative(const State& s, const RoadInput& road, State& ds) const {
  const double* q = s.data();
  const double* v = s.data() + kNumDof;
  // Generalised forces, accumulated in locals (the corners are unrolled with
  // constant indices so that these stay in registers).
  double fz = 0, my = 0, mx = 0;
  double fa[2] = {0, 0}, ma[2] = {0, 0};
  auto corner = [&](int c, int a) {
    const Corner& k = corners_[c];
    const int ib = kFrontBounce + 2 * a, ir = ib + 1;
    // Suspension compression at the spring and its rate at the damper.
    const double body_z = q[kBodyBounce] - k.x * q[kBodyPitch] + k.y_spring * q[kBodyRoll];
    const double d = (q[ib] + k.y_spring * q[ir]) - body_z;
    const double rate = (v[ib] + k.y_damper * v[ir]) -
                        (v[kBodyBounce] - k.x * v[kBodyPitch] + k.y_damper * v[kBodyRoll]);
    const double fs = springs_[a].Force(d) + stops_[a].Force(d);
    const double fd = dampers_[a].Force(rate);
    fz += fs + fd;
    my -= k.x * (fs + fd);
    const double m = k.y_spring * fs + k.y_damper * fd;
    mx += m;
    // Tyre.
    const double ft =
        tyre_.Force(k.tyre_static_deflection + road.z_m[c] - (q[ib] + k.y_tyre * q[ir]),
                    road.rate_m_per_s[c] - (v[ib] + k.y_tyre * v[ir]));
    fa[a] += ft - fs - fd;
    ma[a] += k.y_tyre * ft - m;
  };
  corner(0, 0);
  corner(1, 0);
  corner(2, 1);
  corner(3, 1);
  for (int i = 0; i < kNumDof; ++i) ds[i] = v[i];
  ds[kNumDof + kBodyBounce] = fz * inv_mass_[kBodyBounce] + gravity_[kBodyBounce];
  ds[kNumDof + kBodyPitch] = my * inv_mass_[kBodyPitch];
  ds[kNumDof + kBodyRoll] = mx * inv_mass_[kBodyRoll];
  ds[kNumDof + kFrontBounce] = fa[0] * inv_mass_[kFrontBounce] + gravity_[kFrontBounce];
  ds[kNumDof + kFrontRoll] = ma[0] * inv_mass_[kFrontRoll];
  ds[kNumDof + kRearBounce] = fa[1] * inv_mass_[kRearBounce] + gravity_[kRearBounce];
  ds[kNumDof + kRearRoll] = ma[1] * inv_mass_[kRearRoll];
}

std::uint64_t RideModel::Branches(const State& s, const RoadInput& road) const {
  const double* q = s.data();
  const double* v = s.data() + kNumDof;
  std::uint64_t code = 0;
  for (int c = 0; c < 4; ++c) {
    const Corner& k = corners_[c];
    const int a = k.axle, ib = kFrontBounce + 2 * a, ir = ib + 1;
    const double d = (q[ib] + k.y_spring * q[ir]) -
                     (q[kBodyBounce] - k.x * q[kBodyPitch] + k.y_spring * q[kBodyRoll]);
    const double rate = (v[ib] + k.y_damper * v[ir]) -
                        (v[kBodyBounce] - k.x * v[kBodyPitch] + k.y_damper * v[kBodyRoll]);
    const bool loaded =
        tyre_.Loaded(k.tyre_static_deflection + road.z_m[c] - (q[ib] + k.y_tyre * q[ir]),
                     road.rate_m_per_s[c] - (v[ib] + k.y_tyre * v[ir]));
    // 16 bits a corner: tyre 1, stops 2, damper and spring segments (< 32) 5 each.
    const std::uint64_t corner =
        (loaded ? 1u : 0u) | (static_cast<std::uint64_t>(stops_[a].Contact(d)) << 1) |
        (damper_kinked_[a] ? static_cast<std::uint64_t>(dampers_[a].Segment(rate) & 31) << 3 : 0) |
        (spring_kinked_[a] ? static_cast<std::uint64_t>(springs_[a].Segment(d) & 31) << 8 : 0);
    code |= corner << (16 * c);
  }
  return code;
}

Accelerations RideModel::Outputs(const State& ds) const {
  const double* a = ds.data() + kNumDof;
  const double hf = corners_[0].y_tyre, hr = corners_[2].y_tyre;
  return {a[kFrontBounce] + hf * a[kFrontRoll],
          a[kFrontBounce] - hf * a[kFrontRoll],
          a[kRearBounce] + hr * a[kRearRoll],
          a[kRearBounce] - hr * a[kRearRoll],
          a[kBodyBounce],
          a[kBodyPitch],
          a[kBodyRoll]};
}

State RideModel::Equilibrium(const RoadInput& road_in) const {
  RoadInput road = road_in;
  road.rate_m_per_s = {0, 0, 0, 0};
  State s{};
  // Start from the rigid shift that puts the axles on the road.
  s[kFrontBounce] = 0.5 * (road.z_m[0] + road.z_m[1]);
  s[kFrontRoll] = (road.z_m[0] - road.z_m[1]) / (2.0 * corners_[0].y_tyre);
  s[kRearBounce] = 0.5 * (road.z_m[2] + road.z_m[3]);
  s[kRearRoll] = (road.z_m[2] - road.z_m[3]) / (2.0 * corners_[2].y_tyre);
  s[kBodyBounce] = 0.5 * (s[kFrontBounce] + s[kRearBounce]);
  s[kBodyPitch] = (s[kRearBounce] - s[kFrontBounce]) / p_.wheelbase_m;
  s[kBodyRoll] = 0.5 * (s[kFrontRoll] + s[kRearRoll]);
  auto residual = [&](const State& x) {
    State ds;
    Derivative(x, road, ds);
    Eigen::Matrix<double, 7, 1> r;
    for (int i = 0; i < kNumDof; ++i) r[i] = ds[kNumDof + i] * mass_[i];  // forces
    return r;
  };
  for (int iter = 0; iter < 50; ++iter) {
    const Eigen::Matrix<double, 7, 1> r0 = residual(s);
    Eigen::Matrix<double, 7, 7> j;
    for (int i = 0; i < kNumDof; ++i) {
      const double h = 1e-7;
      State sp = s, sm = s;
      sp[i] += h;
      sm[i] -= h;
      j.col(i) = (residual(sp) - residual(sm)) / (2 * h);
    }
    const Eigen::Matrix<double, 7, 1> dq = j.partialPivLu().solve(-r0);
    for (int i = 0; i < kNumDof; ++i) s[i] += dq[i];
    if (dq.cwiseAbs().maxCoeff() < 1e-15) break;
  }
  return s;
}

double RideModel::Energy(const State& s, const RoadInput& road) const {
  const double* q = s.data();
  const double* v = s.data() + kNumDof;
  double e = 0;
  for (int i = 0; i < kNumDof; ++i)
    e += 0.5 * mass_[i] * v[i] * v[i] - mass_[i] * gravity_[i] * q[i];
  for (int c = 0; c < 4; ++c) {
    const Corner& k = corners_[c];
    const int ib = kFrontBounce + 2 * k.axle, ir = ib + 1;
    const double d = (q[ib] + k.y_spring * q[ir]) -
                     (q[kBodyBounce] - k.x * q[kBodyPitch] + k.y_spring * q[kBodyRoll]);
    e += springs_[k.axle].Energy(d) + stops_[k.axle].Energy(d);
    e += tyre_.Energy(k.tyre_static_deflection + road.z_m[c] - (q[ib] + k.y_tyre * q[ir]));
  }
  return e;
}

std::array<double, 4> RideModel::TyreForces(const State& s, const RoadInput& road) const {
  std::array<double, 4> out{};
  for (int c = 0; c < 4; ++c) {
    const Corner& k = corners_[c];
    const int ib = kFrontBounce + 2 * k.axle, ir = ib + 1;
    out[c] = tyre_.Force(k.tyre_static_deflection + road.z_m[c] - (s[ib] + k.y_tyre * s[ir]),
                         road.rate_m_per_s[c] - (s[kNumDof + ib] + k.y_tyre * s[kNumDof + ir]));
  }
  return out;
}

std::array<double, 4> RideModel::Deflections(const State& s) const {
  std::array<double, 4> out{};
  for (int c = 0; c < 4; ++c) {
    const Corner& k = corners_[c];
    const int ib = kFrontBounce + 2 * k.axle, ir = ib + 1;
    out[c] = (s[ib] + k.y_spring * s[ir]) -
             (s[kBodyBounce] - k.x * s[kBodyPitch] + k.y_spring * s[kBodyRoll]);
  }
  return out;
}

// ---------------------------------------------------------------------------

LinearModel::LinearModel(const VehicleParams& p) {
  p.Validate();
  const VehicleStatics st = Statics(p);
  m_.setZero();
  k_.setZero();
  c_.setZero();
  kr_.setZero();
  cr_.setZero();
  out_.setZero();
  m_.diagonal() << st.sprung_mass_kg, p.pitch_inertia_kg_m2, p.roll_inertia_kg_m2,
      p.front.unsprung_mass_kg, p.front.roll_inertia_kg_m2, p.rear.unsprung_mass_kg,
      p.rear.roll_inertia_kg_m2;
  const AxleParams* axles[2] = {&p.front, &p.rear};
  const double xa[2] = {st.sprung_cg_to_front_axle_m, -st.sprung_cg_to_rear_axle_m};
  const double ks[2] = {st.spring_rate_front_N_per_m, st.spring_rate_rear_N_per_m};
  const double cs[2] = {st.damper_rate_front_N_s_per_m, st.damper_rate_rear_N_s_per_m};
  for (int c = 0; c < 4; ++c) {
    const int a = c / 2;
    const int ib = kFrontBounce + 2 * a, ir = ib + 1;
    const double side = (c % 2 == 0) ? 1.0 : -1.0;
    auto row = [&](double y) {  // compression = row . q
      Eigen::Matrix<double, 7, 1> g = Eigen::Matrix<double, 7, 1>::Zero();
      g[kBodyBounce] = -1;
      g[kBodyPitch] = xa[a];
      g[kBodyRoll] = -y;
      g[ib] = 1;
      g[ir] = y;
      return g;
    };
    const auto gs = row(side * 0.5 * axles[a]->spring_spacing_m);
    const auto gd = row(side * 0.5 * axles[a]->damper_spacing_m);
    k_ += ks[a] * gs * gs.transpose();
    c_ += cs[a] * gd * gd.transpose();
    Eigen::Matrix<double, 7, 1> w = Eigen::Matrix<double, 7, 1>::Zero();
    w[ib] = 1;
    w[ir] = side * 0.5 * axles[a]->track_m;
    k_ += p.tyre.stiffness_N_per_m * w * w.transpose();
    c_ += p.tyre.damping_N_s_per_m * w * w.transpose();
    kr_.col(c) = p.tyre.stiffness_N_per_m * w;
    cr_.col(c) = p.tyre.damping_N_s_per_m * w;
    out_(c, ib) = 1;
    out_(c, ir) = side * 0.5 * axles[a]->track_m;
  }
  out_(4, kBodyBounce) = 1;
  out_(5, kBodyPitch) = 1;
  out_(6, kBodyRoll) = 1;
}

Eigen::Matrix<double, 14, 14> LinearModel::StateMatrix() const {
  Eigen::Matrix<double, 14, 14> a = Eigen::Matrix<double, 14, 14>::Zero();
  const Eigen::Matrix<double, 7, 7> minv = m_.diagonal().cwiseInverse().asDiagonal();
  a.topRightCorner<7, 7>().setIdentity();
  a.bottomLeftCorner<7, 7>() = -minv * k_;
  a.bottomRightCorner<7, 7>() = -minv * c_;
  return a;
}

std::vector<Mode> LinearModel::Modes() const {
  // Dynamic size: Eigen unrolls a fixed-size EigenSolver at great compile
  // cost, and this is set-up, not a hot loop.
  const Eigen::EigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(StateMatrix())};
  const Eigen::MatrixXcd vectors = es.eigenvectors();
  std::vector<Mode> modes;
  for (int i = 0; i < kNumState; ++i) {
    const std::complex<double> lambda = es.eigenvalues()[i];
    if (lambda.imag() <= 0) continue;  // one of each conjugate pair; no real roots
    Mode m;
    m.natural_frequency_hz = std::abs(lambda) / (2 * kPi);
    m.damped_frequency_hz = lambda.imag() / (2 * kPi);
    m.damping_ratio = -lambda.real() / std::abs(lambda);
    const Eigen::Matrix<std::complex<double>, 7, 1> v = vectors.col(i).head<7>();
    int dom = 0;
    double best = -1;
    for (int j = 0; j < kNumDof; ++j) {
      const double kin = std::norm(v[j]) * m_(j, j);
      if (kin > best) {
        best = kin;
        dom = j;
      }
    }
    m.dominant_dof = dom;
    for (int j = 0; j < kNumDof; ++j) m.shape[j] = v[j] / v[dom];
    modes.push_back(m);
  }
  std::sort(modes.begin(), modes.end(), [](const Mode& x, const Mode& y) {
    return x.natural_frequency_hz < y.natural_frequency_hz;
  });
  return modes;
}

Eigen::Matrix<double, 7, 1> LinearModel::UndampedFrequenciesHz() const {
  // Dynamic size, as in Modes().
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(k_),
                                                                     Eigen::MatrixXd(m_)};
  return es.eigenvalues().cwiseSqrt() / (2 * kPi);
}

Eigen::Matrix<std::complex<double>, 7, 4> LinearModel::DisplacementResponse(double f_hz) const {
  const double w = 2 * kPi * f_hz;
  const std::complex<double> iw(0, w);
  const Eigen::Matrix<std::complex<double>, 7, 7> d = k_.cast<std::complex<double>>() -
                                                      w * w * m_.cast<std::complex<double>>() +
                                                      iw * c_.cast<std::complex<double>>();
  const Eigen::Matrix<std::complex<double>, 7, 4> rhs =
      kr_.cast<std::complex<double>>() + iw * cr_.cast<std::complex<double>>();
  return d.partialPivLu().solve(rhs);
}

Eigen::Matrix<std::complex<double>, 7, 4> LinearModel::AccelerationResponse(double f_hz) const {
  const double w = 2 * kPi * f_hz;
  return -w * w * out_.cast<std::complex<double>>() * DisplacementResponse(f_hz);
}

}  // namespace roadprof::vehicle
