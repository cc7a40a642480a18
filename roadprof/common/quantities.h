#pragma once
// The plausible range of each physical quantity that files and flags give,
// in one place: the field lists (roadprof/io/fields.h) check a value against
// its quantity's range when they read it, and Validate() names the same
// range, so that a file, a flag and a message agree on one limit. A range
// is wide enough for any road vehicle and narrow enough that no later
// computation overflows (a noise of 1e300 m/s^2 would give heights of 1e297 m).
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"

namespace roadprof {

struct Range {
  double min = -std::numeric_limits<double>::max();
  double max = std::numeric_limits<double>::max();
  bool min_open = false;  // (min, ... rather than [min, ...
  bool max_open = false;
  std::string_view unit;  // "m/s", "" for a ratio

  // False for NaN and the infinities too.
  constexpr bool Contains(double v) const {
    return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max) &&
           v != std::numeric_limits<double>::infinity() &&
           v != -std::numeric_limits<double>::infinity();
  }
  constexpr bool Bounded() const {
    return min != -std::numeric_limits<double>::max() || max != std::numeric_limits<double>::max();
  }
  // "(0, 100] m/s"
  std::string Text() const {
    return std::string(min_open ? "(" : "[") + FormatNumber(min) + ", " + FormatNumber(max) +
           (max_open ? ")" : "]") + (unit.empty() ? "" : " " + std::string(unit));
  }
};

// Throws InputError at `field` ("must be in (0, 100] m/s, got 1e+300") when
// v is outside r (or not finite).
inline void RequireIn(double v, const Range& r, std::string_view field) {
  Require(r.Contains(v), field,
          (r.Bounded() ? "must be in " + r.Text() : std::string("must be a finite number")) +
              ", got " + FormatNumber(v));
}

// Any finite number.
inline constexpr Range kFinite{};

// Vehicle speed: a road vehicle, forwards.
inline constexpr Range kSpeedRange{0, 100, true, false, "m/s"};
// Sample rate of a run (simulated or recorded).
inline constexpr Range kSampleRateRange{1, 1e5, false, false, "Hz"};
// Sensor noise RMS added to (or assumed on) an acceleration channel; 1000
// m/s^2 is 100 g.
inline constexpr Range kNoiseRmsRange{0, 1000, false, false, "m/s^2"};
// The same on an angular channel; negative: the same number as the linear
// channels' (simulate's and the smoother's convention).
inline constexpr Range kAngularNoiseRmsRange{-1000, 1000, false, false, "rad/s^2"};
// The largest internal step of the vehicle simulation.
inline constexpr Range kMaxStepRange{0, 0.01, true, false, "s"};
// ISO 8608 roughness Gd(n0) at n0 = 0.1 cycle/m: from well below class A
// to well above class H (whose geometric mean is 0.262 m^3).
inline constexpr Range kGdN0Range{1e-10, 1, false, false, "m^3"};
// A spatial frequency (wavenumber) of a road: a band edge or a corner.
inline constexpr Range kWavenumberRange{0, 1e3, true, false, "cycle/m"};
// A length along the road (a road, a segment, a spacing).
inline constexpr Range kRoadLengthRange{0, 1e7, true, false, "m"};
// A survey or IRI segment.
inline constexpr Range kSurveySegmentRange{0, 1e6, true, false, "m"};
// The waviness w of an ISO 8608 spectrum Gd(n0) (n/n0)^-w (2 in the standard).
inline constexpr Range kWavinessRange{0, 10, true, true, ""};
// The left/right coherence scale of a two-track road (0: independent).
inline constexpr Range kCoherenceRange{0, 1e3, false, false, "cycle/m"};
// A Welch segment overlap: a fraction of a segment shared with the next.
inline constexpr Range kOverlapRange{0, 1, false, true, ""};
// The same, where 0 is allowed (a transient to drop: none).
inline constexpr Range kRoadLengthRangeWithZero{0, 1e7, false, false, "m"};
// A correlation coefficient.
inline constexpr Range kCorrelationRange{-1, 1, false, false, ""};
// A position along the road (a start, a chainage).
inline constexpr Range kPositionRange{-1e9, 1e9, false, false, "m"};
// A fraction of a whole in [0, 1].
inline constexpr Range kFractionRange{0, 1, false, false, ""};
// A duration (a run length, a transient to drop).
inline constexpr Range kDurationRange{0, 1e6, false, false, "s"};

// A road vehicle's parameters (vehicle/params.h): wide enough for a
// quad bike and a truck, narrow enough that the model stays integrable.
inline constexpr Range kAxleMassRange{0, 1e5, true, false, "kg"};
inline constexpr Range kAxleRollInertiaRange{0, 1e4, true, false, "kg m^2"};
inline constexpr Range kBodyInertiaRange{0, 1e6, true, false, "kg m^2"};
inline constexpr Range kTrackRange{0.3, 4, true, false, "m"};
inline constexpr Range kSpacingRange{0, 4, true, false, "m"};  // and at most the track
inline constexpr Range kWheelbaseRange{0.5, 8, true, false, "m"};
inline constexpr Range kStopTravelRange{0, 1, true, false, "m"};
inline constexpr Range kTyreStiffnessRange{0, 1e8, true, false, "N/m"};
inline constexpr Range kTyreDampingRange{0, 1e6, false, false, "N s/m"};
inline constexpr Range kContactLengthRange{0, 1, false, false, "m"};
inline constexpr Range kStopStiffnessRange{0, 1e8, false, false, "N/m"};
inline constexpr Range kSpringDeflectionRange{-2, 2, false, false, "m"};
inline constexpr Range kDamperVelocityRange{-20, 20, false, false, "m/s"};
inline constexpr Range kForceRange{-1e7, 1e7, false, false, "N"};

// Vehicle variants (vehicle/variant.h): a tyre pressure change, worn or
// stiffened dampers.
inline constexpr Range kTyreFactorRange{0.25, 4, false, false, ""};
inline constexpr Range kDamperFactorRange{0, 10, true, false, ""};

// Integer limits that more than one message names.
inline constexpr int kMaxHiddenLayerSize = 1000;  // neurons in one hidden layer

}  // namespace roadprof
