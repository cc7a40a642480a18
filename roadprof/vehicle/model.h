#pragma once
// The rigid-axle full-vehicle ride model (7 degrees of freedom) and its
// linearisation.
//
// Bodies. The sprung body (mass m_s, pitch and roll inertias I_y, I_x about
// its centre of gravity) bounces (z_b), pitches (theta) and rolls (phi); each
// beam axle (mass m_u, roll inertia J) bounces (z_f, z_r) and rolls (phi_f,
// phi_r). Coordinates are measured from the static equilibrium on a flat road
// at height zero, z up, x forward, y to the left; theta is a right-hand
// rotation about y (nose down), phi about x (left side up). A body point at
// (x, y) from the centre of gravity is at z_b - x theta + y phi; an axle point
// at y from the axle centre is at z_a + y phi_a. The front axle is a ahead of
// the body's centre of gravity, the rear one b behind (a + b = wheelbase).
//
// Forces. At every corner a spring and an end stop act between body and axle
// at +-s/2 (spring spacing), a damper at +-d/2 (damper spacing), a tyre between
// axle and road at +-t/2 (track). With suspension compression
// delta = z_axle_point - z_body_point and its rate, the spring gives
// F_s(delta_0 + delta) from its force-deflection curve (delta_0 the static
// deflection, so gravity is balanced at delta = 0), the damper F_d(rate)
// from its force-velocity curve, the stops act beyond the bump and rebound
// travels; the tyre gives k_t (delta_t0 + r - z_w) + c_t (r' - z_w'), clipped
// at zero (lift-off, no pulling). Newton-Euler for the seven coordinates:
//   m_s z_b''   =  sum F_i - m_s g
//   I_y theta'' = -sum x_i F_i
//   I_x phi''   =  sum y_i F_i
//   m_u z_a''   =  sum_tyres F_t - sum_corners F_i - m_u g
//   J phi_a''   =  sum_tyres y_t F_t - sum_corners y_i F_i
// (small angles, as in every ride model: the suspension travels are a few
// cm on metres of lever). The wheel vertical acceleration is z_a'' +- t/2
// phi_a''; the body bounce output is z_b'' at the centre of gravity.
//
// Linearisation (LinearModel). Each element's deflection is linear in q,
// delta_i = G_i^T q, so M q'' + C q' + K q = K_r r + C_r r' with
// K = sum k_i G_i G_i^T (tangent spring rates at the static point, tyre
// rates), C likewise with the equivalent linear damper rates (mean of the
// low-speed bump and rebound slopes) and the tyre damping, and K_r, C_r the
// tyre rows. The eigenvalues of the state matrix [[0, I], [-M^-1 K, -M^-1 C]]
// give the natural frequencies |lambda| / 2 pi, damping ratios
// -Re(lambda) / |lambda| and complex mode shapes; the frequency response is
// H(w) = (K - w^2 M + i w C)^-1 (K_r + i w C_r). The same equations are the
// nonlinear model run with Linearised() parameters (tested to round-off).
//
// References: T. D. Gillespie, Fundamentals of Vehicle Dynamics (SAE 1992),
// ch. 5; J. Y. Wong, Theory of Ground Vehicles, 4th ed. (Wiley 2008), ch. 7;
// R. N. Jazar, Vehicle Dynamics: Theory and Application (Springer 2008),
// ch. 15 (full-car vibrating models).
#include <Eigen/Core>
#include <array>
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "roadprof/vehicle/force_elements.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::vehicle {

// Generalised coordinates, in this order.
enum Dof : int {
  kBodyBounce = 0,
  kBodyPitch = 1,
  kBodyRoll = 2,
  kFrontBounce = 3,
  kFrontRoll = 4,
  kRearBounce = 5,
  kRearRoll = 6,
};
inline constexpr int kNumDof = 7;
inline constexpr int kNumState = 14;
std::string DofName(int dof);

// State: q[7] (m, rad) then q'[7] (m/s, rad/s). A fixed-size array: no heap.
using State = std::array<double, kNumState>;

// Road under each wheel (fl, fr, rl, rr): height (m) and its rate of change
// as the vehicle drives over it (m/s).
struct RoadInput {
  std::array<double, 4> z_m{};
  std::array<double, 4> rate_m_per_s{};
};

// The seven output accelerations in roadprof::kAccChannels order.
using Accelerations = std::array<double, 7>;

class RideModel {
 public:
  // Validates p.
  explicit RideModel(const VehicleParams& p);

  // ds = f(s, road). Allocation-free.
  void Derivative(const State& s, const RoadInput& road, State& ds) const;
  // Which piece of every piecewise force law the state is on (tyre loaded or
  // lifted off, stop contact, damper and spring curve segments at each
  // corner), packed in an integer: where it changes, the right-hand side has
  // a kink or a jump, and the integrator locates that instant (simulate.cc).
  std::uint64_t Branches(const State& s, const RoadInput& road) const;
  // The outputs from a state derivative ds (its second half is q'').
  Accelerations Outputs(const State& ds) const;

  // Static equilibrium on the road heights `road.z_m` (rates ignored),
  // velocities zero: Newton's method to round-off.
  State Equilibrium(const RoadInput& road) const;

  // Mechanical energy (kinetic + gravity + elastic), J, up to a constant.
  double Energy(const State& s, const RoadInput& road) const;
  // Tyre forces (N, fl fr rl rr) and suspension compressions from static
  // at the springs (m).
  std::array<double, 4> TyreForces(const State& s, const RoadInput& road) const;
  std::array<double, 4> Deflections(const State& s) const;

  const VehicleParams& params() const { return p_; }
  const VehicleStatics& statics() const { return statics_; }

 private:
  struct Corner {
    double x;         // longitudinal position from the body CG
    double y_spring;  // lateral positions (left +)
    double y_damper;
    double y_tyre;
    int axle;  // 0 front, 1 rear
    double tyre_static_deflection;
  };

  VehicleParams p_;
  VehicleStatics statics_;
  std::array<Spring, 2> springs_;  // front, rear
  std::array<Damper, 2> dampers_;
  std::array<EndStops, 2> stops_;
  // Whether a curve has a slope change at all (a straight line gives no event).
  std::array<bool, 2> spring_kinked_{}, damper_kinked_{};
  Tyre tyre_;
  std::array<Corner, 4> corners_{};
  std::array<double, kNumDof> inv_mass_{};
  std::array<double, kNumDof> mass_{};
  std::array<double, kNumDof> gravity_{};  // -g on translations, 0 on rotations
};

// One mode of the linearised model.
struct Mode {
  double natural_frequency_hz = 0;                    // |lambda| / 2 pi
  double damped_frequency_hz = 0;                     // Im(lambda) / 2 pi
  double damping_ratio = 0;                           // -Re(lambda) / |lambda|
  int dominant_dof = 0;                               // coordinate with the largest kinetic share
  std::array<std::complex<double>, kNumDof> shape{};  // dominant component = 1
};

class LinearModel {
 public:
  explicit LinearModel(const VehicleParams& p);

  const Eigen::Matrix<double, 7, 7>& M() const { return m_; }
  const Eigen::Matrix<double, 7, 7>& K() const { return k_; }
  const Eigen::Matrix<double, 7, 7>& C() const { return c_; }
  const Eigen::Matrix<double, 7, 4>& Kr() const { return kr_; }
  const Eigen::Matrix<double, 7, 4>& Cr() const { return cr_; }
  // Output map: accelerations (kAccChannels order) = Out * q''.
  const Eigen::Matrix<double, 7, 7>& Out() const { return out_; }
  Eigen::Matrix<double, 14, 14> StateMatrix() const;

  // Underdamped modes sorted by natural frequency (overdamped real roots are
  // left out; the default jeep has none).
  std::vector<Mode> Modes() const;
  // Undamped natural frequencies (K, M), Hz, ascending.
  Eigen::Matrix<double, 7, 1> UndampedFrequenciesHz() const;

  // Complex amplitude of q (7 x 4) and of the output accelerations (7 x 4) per
  // unit road height amplitude at each wheel, at frequency f_hz.
  Eigen::Matrix<std::complex<double>, 7, 4> DisplacementResponse(double f_hz) const;
  Eigen::Matrix<std::complex<double>, 7, 4> AccelerationResponse(double f_hz) const;

 private:
  Eigen::Matrix<double, 7, 7> m_, k_, c_, out_;
  Eigen::Matrix<double, 7, 4> kr_, cr_;
};

}  // namespace roadprof::vehicle
