#pragma once
// Force elements of the ride model as small functors built from curve data
// (the Chrono::Vehicle way): a piecewise-linear force curve, and on top of it
// a spring (force against deflection), a damper (force against velocity), an
// end stop and a tyre that lifts off instead of pulling.
//
// A curve is linear between its points and continues with its end slopes
// beyond them, so a force never saturates unphysically and the model stays
// continuous (an integrator's error estimate assumes a continuous right-hand
// side; the kinks only cost local accuracy at the crossing). Its integral is
// exact (piecewise quadratic), used for the elastic energy in tests.
#include <algorithm>
#include <array>
#include <vector>

#include "roadprof/vehicle/params.h"

namespace roadprof::vehicle {

class PiecewiseLinearCurve {
 public:
  PiecewiseLinearCurve() = default;
  // x strictly increasing, same size as y, at least two points (checked by
  // VehicleParams::Validate; not re-checked here).
  PiecewiseLinearCurve(std::vector<double> x, std::vector<double> y);
  explicit PiecewiseLinearCurve(const CurveParams& c) : PiecewiseLinearCurve(c.x, c.force_N) {}

  double operator()(double x) const {
    const int i = Segment(x);
    return offset_[i] + line_slope_[i] * x;
  }
  // Slope of the segment that contains x (the right one at a point).
  double Slope(double x) const { return line_slope_[Segment(x)]; }
  // Integral of the curve from x0 to x1.
  double Integral(double x0, double x1) const { return Primitive(x1) - Primitive(x0); }
  // The x at which the curve equals y (the curve must increase strictly).
  double Inverse(double y) const;
  // Index of the linear piece used at x (0 .. points - 2): where it changes,
  // the slope jumps (an event for the integrator).
  int SegmentOf(double x) const { return Segment(x); }

  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }

 private:
  // Index i of the segment [x_i, x_{i+1}] used for x; the end segments extend.
  int Segment(double x) const {
    if (inline_) {
      // Branch-free binary search over the +inf padded interior points
      // knots_[1..7] (a data-dependent branch mispredicts on a rough road):
      // i = the number of interior points at or below x.
      int i = 0;
      i += (x >= knots_[i + 4]) ? 4 : 0;
      i += (x >= knots_[i + 2]) ? 2 : 0;
      i += (x >= knots_[i + 1]) ? 1 : 0;
      return i;
    }
    const auto it = std::upper_bound(x_.begin() + 1, x_.end() - 1, x);
    return static_cast<int>(it - x_.begin()) - 1;
  }
  double Primitive(double x) const;  // integral from x_[0]

  std::vector<double> x_, y_, slope_;  // [k], [k], [k-1]
  std::vector<double> primitive_;      // [k] integral from x_[0] to x_[i]
  // Hot-path copy: segment i is offset_[i] + line_slope_[i] x. Curves with
  // at most kInline interior points keep those inline (+inf padded).
  static constexpr int kInline = 7;
  bool inline_ = false;
  std::array<double, kInline + 1> knots_{};  // [0] unused, [1..7] interior points
  std::vector<double> offset_, line_slope_;  // [k-1]
};

// A spring between body and axle: force (N, pushing them apart) at
// compression `d` from static, with `static_deflection_m` from free length.
class Spring {
 public:
  Spring() = default;
  Spring(const CurveParams& curve, double static_deflection_m)
      : curve_(curve), static_deflection_m_(static_deflection_m) {}
  double Force(double d) const { return curve_(static_deflection_m_ + d); }
  // Elastic energy stored relative to the static position.
  double Energy(double d) const {
    return curve_.Integral(static_deflection_m_, static_deflection_m_ + d);
  }
  int Segment(double d) const { return curve_.SegmentOf(static_deflection_m_ + d); }
  double static_deflection_m() const { return static_deflection_m_; }
  const PiecewiseLinearCurve& curve() const { return curve_; }

 private:
  PiecewiseLinearCurve curve_;
  double static_deflection_m_ = 0;
};

// A damper: force (N, pushing body and axle apart) at compression velocity v.
class Damper {
 public:
  Damper() = default;
  explicit Damper(const CurveParams& curve) : curve_(curve) {}
  double Force(double v) const { return curve_(v); }
  int Segment(double v) const { return curve_.SegmentOf(v); }
  const PiecewiseLinearCurve& curve() const { return curve_; }

 private:
  PiecewiseLinearCurve curve_;
};

// Bump and rebound stops of one corner: linear springs that act only beyond
// `bump_travel_m` of compression or `rebound_travel_m` of extension from
// static. Positive force pushes body and axle apart.
struct EndStops {
  double bump_travel_m = 0, rebound_travel_m = 0;
  double bump_stiffness_N_per_m = 0, rebound_stiffness_N_per_m = 0;
  double Force(double d) const {
    if (d > bump_travel_m) return bump_stiffness_N_per_m * (d - bump_travel_m);
    if (d < -rebound_travel_m) return rebound_stiffness_N_per_m * (d + rebound_travel_m);
    return 0.0;
  }
  // 1 in bump-stop contact, 2 in rebound-stop contact, else 0 (as Force).
  // A stop of zero stiffness is no stop: no contact, no event.
  int Contact(double d) const {
    if (d > bump_travel_m && bump_stiffness_N_per_m > 0) return 1;
    if (d < -rebound_travel_m && rebound_stiffness_N_per_m > 0) return 2;
    return 0;
  }
  double Energy(double d) const {
    if (d > bump_travel_m)
      return 0.5 * bump_stiffness_N_per_m * (d - bump_travel_m) * (d - bump_travel_m);
    if (d < -rebound_travel_m)
      return 0.5 * rebound_stiffness_N_per_m * (d + rebound_travel_m) * (d + rebound_travel_m);
    return 0.0;
  }
};

// A tyre as a point-contact spring and damper in parallel. `deflection` is
// the total compression (static included), `rate` its time derivative. With
// lift-off the tyre carries no load when it is not compressed, and never
// pulls (the damping term cannot make the force negative).
struct Tyre {
  double stiffness_N_per_m = 0, damping_N_s_per_m = 0;
  bool lift_off = true;
  double Force(double deflection, double rate) const {
    const double f = stiffness_N_per_m * deflection + damping_N_s_per_m * rate;
    if (!lift_off) return f;
    if (deflection <= 0.0) return 0.0;
    return f > 0.0 ? f : 0.0;
  }
  // Whether Force(deflection, rate) is on its loaded branch (false: zero
  // because the tyre has lifted off; always true without lift-off).
  bool Loaded(double deflection, double rate) const {
    if (!lift_off) return true;
    return deflection > 0.0 && stiffness_N_per_m * deflection + damping_N_s_per_m * rate > 0.0;
  }
  // Elastic energy at `deflection` (total), zero when lifted off.
  double Energy(double deflection) const {
    if (lift_off && deflection <= 0.0) return 0.0;
    return 0.5 * stiffness_N_per_m * deflection * deflection;
  }
};

}  // namespace roadprof::vehicle
