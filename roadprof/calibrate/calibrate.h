#pragma once
// Calibration of a vehicle to a drive over a reference section: the user's
// vehicle is driven over a road whose profile a profiler measured, and the
// parameters of the vehicle file are adjusted until the ride model,
// driven over that profile at the run's own speed, gives the accelerations
// the run recorded. Response-type roughness systems are calibrated for
// exactly this reason (ASTM E1364, "Standard Test Method for Measuring Road
// Roughness by Static Level Method", and the calibration of response-type
// road roughness measuring systems in ASTM E1082 / World Bank Technical
// Paper 46, Sayers, Gillespie and Queiroz 1986, section 4): a vehicle's
// response to the same road differs from its nominal model.
//
// Method: output error (Ljung, "System Identification: Theory for the
// User", 2nd ed. 1999, ch. 7.3 and 4.3; Walter and Pronzato, "Identification
// of Parametric Models", 1997, ch. 4). For parameters theta (dimensionless
// factors of the start vehicle, or offsets in their units), the residual of
// sample i of channel c is
//   e_ci(theta) = (y_sim_c(t_i; theta) - y_meas_c(t_i)) / s_c,
// y_sim the sensor readings of the ride model simulated over the reference
// (vehicle/simulate.h, vehicle/sensors.h) with per-sensor delay d, gain g
// and bias b applied as y = g y_kin(t - d) + b, and s_c the standard
// deviation of the measured channel, so that channels of different units
// and sizes weigh alike. sum e^2 is minimised by Levenberg-Marquardt with
// bounds (Marquardt's diagonal scaling: (J^T J + lambda diag(J^T J)) dtheta
// = -J^T e over the parameters not held at a bound by their gradient, the
// step projected into the box; Nocedal and Wright, "Numerical
// Optimization", 2nd ed., 10.3 and 16.7). J is by central finite
// differences (one-sided at a bound), the vehicle parameters' columns
// simulated in parallel. The trainers of roadprof/train are not used: they
// have no bounds, and the contact length and delays start on their lower
// bound, where a bounding transform (sin, logistic) has a zero derivative;
// the problem is posed through train::LeastSquaresProblem all the same.
//
// The contact (enveloping) length L enters the tyre's road as a moving
// average, whose effect is to first order (L^2 / 24) z'' (zero slope at
// L = 0): the optimiser's variable is L^2, reported as L.
//
// Identifiability. At the start, the Jacobian's columns are scaled by each
// parameter's typical size and normalised to unit length; the eigenvalues
// of the resulting J^T J (a correlation-like matrix, 1 on its diagonal) show
// flat directions: lambda_min / lambda_max < 1 / condition_limit (default
// 1e6, a combination of columns cancelling to 1e-3 of a column). The
// parameter with the largest component in the flattest eigenvector is held
// at its start value and reported with that eigenvector's other members;
// repeated until the rest is well conditioned. Mass and stiffness scaled
// together move every mode alike, so what ties the scale down is what is
// held fixed (the body inertias and the track, unless freed).
//
// Uncertainty at the optimum: cov = tau s^2 (J^T J)^-1 over the identified
// parameters, s^2 = e^T e / (N - p), and tau >= 1 the residuals'
// integrated autocorrelation time in samples (1 + 2 sum of the initial
// positive autocorrelations, Geyer 1992), since model error leaves
// residuals correlated in time and fewer than N independent samples.
//
// Alignment. A run's x and the reference's may differ by an unknown offset
// (a start marker passed late); it is found within +-max_offset_m by the
// cross-correlation in distance of the measured channels with those of the
// start vehicle simulated over the reference (sum over channels of
// Pearson's r, parabolic peak), then refined with the parameters (the start
// vehicle's own phase errors bias the peak by about a centimetre, which at
// 80 Hz and 15 m/s is a third of a radian on the wheel channels).
//
// Mass bookkeeping of the parameters (params.h): sprung_mass scales the
// sprung mass and cg_x moves its centre of gravity forward; the axle loads
// follow, the body inertias do not (a point load near the CG adds little:
// 150 kg 0.3 m behind it adds 0.6 % of the jeep's pitch inertia; free
// pitch_inertia and roll_inertia for more). unsprung_* scale the axles'
// masses (the axle loads carry them). spring_* scale a spring curve's
// forces, damper_* a damper curve's, tyre_* the tyre's rates. The stops stay
// at their deflections from the spring's free length (as variant.h does).
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/io/field_info.h"
#include "roadprof/road/profile.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::calibrate {

enum class ParameterKind {
  kSprungMass,     // factor of the sprung mass
  kCgX,            // m, sprung CG moved forward
  kPitchInertia,   // factor
  kRollInertia,    // factor
  kUnsprungFront,  // factor of the front axle's mass
  kUnsprungRear,   // factor
  kSpringFront,    // factor of the front spring curve's forces
  kSpringRear,     // factor
  kDamperFront,    // factor of the front damper curve's forces
  kDamperRear,     // factor
  kTyreStiffness,  // factor
  kTyreDamping,    // factor
  kContactLength,  // m (the optimiser's variable is its square)
  kDelay,          // s, one sensor
  kGain,           // factor, one sensor
  kBias,           // the sensor's unit, one sensor
  kOffset,         // m, reference x - run x (always free, from the cross-correlation)
};

// One parameter that can be freed.
struct ParameterSpec {
  std::string name;  // "sprung_mass", "delay.acc_fl"
  ParameterKind kind = ParameterKind::kSprungMass;
  int sensor = -1;   // kDelay, kGain, kBias: the sensor's index in the set
  double start = 0;  // value of the start vehicle (factors: 1)
  double lower = 0;  // bounds, the parameter's unit
  double upper = 0;
  double scale = 1;  // typical size: finite-difference step and identifiability scaling
  std::string unit;  // "x start", "m", "s", "m/s^2"
  std::string help;
  bool vehicle() const { return sensor < 0; }
};

// Every parameter that can be freed for `start` and `sensors`, in the order
// the report lists them: the vehicle's, then delay, gain and bias per
// sensor (names "delay.COLUMN" ...).
std::vector<ParameterSpec> AllParameters(const vehicle::VehicleParams& start,
                                         const vehicle::SensorSet& sensors);

// The default free set: what a loaded vehicle with worn dampers and tyres at
// another pressure gets wrong, and what the sensors add when they sit where
// the file says: sprung_mass, cg_x, unsprung_front, unsprung_rear,
// spring_front, spring_rear, damper_front, damper_rear, tyre_stiffness,
// tyre_damping, contact_length.
inline constexpr std::string_view kDefaultFree =
    "sprung_mass,cg_x,unsprung_front,unsprung_rear,spring_front,spring_rear,damper_front,"
    "damper_rear,tyre_stiffness,tyre_damping,contact_length";

// The parameters `list` names (comma separated): names of AllParameters,
// "default" (kDefaultFree), and "delay", "gain", "bias" for one per sensor.
// Throws InputError naming `field` and listing the valid names for an
// unknown name or a duplicate.
std::vector<ParameterSpec> ParseFree(std::string_view list, const vehicle::VehicleParams& start,
                                     const vehicle::SensorSet& sensors, std::string_view field);

// Per sensor: what the calibration says the sensor adds (start: the sensor
// file's delay and bias, gain 1).
struct SensorCorrection {
  std::string column;
  double delay_s = 0, gain = 1, bias = 0;
};

// The start vehicle with `values` ([k], one per spec, the specs' units) of
// `specs` applied (the vehicle parameters only). Throws InputError when the
// result is not a valid vehicle.
vehicle::VehicleParams ApplyParameters(const vehicle::VehicleParams& start,
                                       const std::vector<ParameterSpec>& specs, const Vec& values);

struct CalibrationOptions {
  std::string free = std::string(kDefaultFree);
  double max_offset_m = 5;    // |x offset| searched between run and reference
  double skip_start_s = 3;    // residuals dropped after the start (the simulation starts at rest)
  double skip_end_s = 1;      // and before the end (filter edges)
  double min_length_m = 100;  // fitted distance needed
  double min_correlation = 0.3;  // mean r of start simulation and run at the offset found
  int max_iterations = 30;
  double condition_limit = 1e6;  // flat direction: lambda_min / lambda_max < 1 / this
  int threads = 1;
  void Validate() const;

  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "free",
                .help = "Free parameters, comma separated (names in --help's list; 'default'; "
                        "'delay', 'gain', 'bias': one per sensor)",
                .scope = kOnCommandLine},
      free);
    v(FieldInfo{.key = "max_offset",
                .help = "Largest x offset between run and reference searched, m",
                .scope = kOnCommandLine,
                .range = Range{0, 50, false, false, "m"}},
      max_offset_m);
    v(FieldInfo{.key = "skip_start",
                .help = "Residuals dropped after the start (the simulation starts at rest), s",
                .scope = kOnCommandLine,
                .range = Range{0, 60, false, false, "s"}},
      skip_start_s);
    v(FieldInfo{.key = "skip_end",
                .help = "Residuals dropped before the end, s",
                .scope = kOnCommandLine,
                .range = Range{0, 60, false, false, "s"}},
      skip_end_s);
    v(FieldInfo{.key = "min_length",
                .help = "Fitted distance needed, m (a shorter overlap is refused)",
                .scope = kOnCommandLine,
                .range = Range{10, 1e6, false, false, "m"}},
      min_length_m);
    v(FieldInfo{.key = "min_correlation",
                .help = "Mean r of run and start simulation needed (below: the run does not "
                        "show this road: too smooth, too noisy or another road)",
                .scope = kOnCommandLine,
                .range = Range{0, 1, false, true, ""}},
      min_correlation);
    v(FieldInfo{.key = "max_iterations",
                .help = "Levenberg-Marquardt iterations",
                .scope = kOnCommandLine,
                .min = 1,
                .max = 1000},
      max_iterations);
    v(FieldInfo{.key = "condition_limit",
                .help = "Flat direction: smallest / largest eigenvalue of the column-normalised "
                        "J^T J below 1 / this",
                .scope = kOnCommandLine,
                .range = Range{10, 1e15, false, false, ""}},
      condition_limit);
    v(FieldInfo{.key = "threads",
                .help = "Simulations in parallel",
                .scope = kOnCommandLine,
                .min = 1,
                .max = 256},
      threads);
  }
};

// Where the inputs came from, for messages.
struct CalibrationSources {
  std::string run = "run";
  std::string road = "road";
};

struct ParameterResult {
  ParameterSpec spec;
  double value = 0;  // identified, or the start value when held
  double sigma = 0;  // standard error (0 when held)
  bool identified = false;
  std::string note;  // why held, or "" when identified
};

struct ChannelFit {
  std::string column;
  double scale = 0;                      // s_c: the measured channel's standard deviation
  double rms_before = 0, rms_after = 0;  // of simulated - measured, the channel's unit
  double r_before = 0, r_after = 0;      // Pearson r of simulated and measured
};

struct CalibrationSummary {
  std::vector<ParameterResult> parameters;  // the free ones, AllParameters' order
  std::vector<int> identified;              // their indices in `parameters`
  Mat correlation;                          // [k x k] among the identified
  std::vector<ChannelFit> channels;
  std::vector<SensorCorrection> sensors;
  vehicle::VehicleParams vehicle;  // the calibrated vehicle
  double x_offset_m = 0;           // reference x = run x + offset (fitted)
  double x_offset_sigma_m = 0;     // its standard error
  double x_offset_xcorr_m = 0;     // the cross-correlation's, the fit's start
  double offset_correlation = 0;   // mean r at that offset (start vehicle)
  double fitted_length_m = 0;
  double fitted_duration_s = 0;
  double speed_min_m_per_s = 0, speed_max_m_per_s = 0;
  long residuals = 0;      // N
  double cost_before = 0;  // sum e^2 / N
  double cost_after = 0;
  double tau = 1;  // residual autocorrelation time used in the standard errors
  int iterations = 0;
  int simulations = 0;
  std::string termination;
  double time_s = 0;
  // One line; with_time false: without the wall time (for outputs that must
  // be the same from run to run, as a study's).
  std::string BriefReport(bool with_time = true) const;
};

using ProgressFunction = std::function<void(const std::string&)>;

// Calibrates `start` (with `sensors`, whose columns `run.acc` holds) to
// `run` over `reference`. run needs t_s, x_m and speed_m_per_s. Throws
// InputError (file = sources.run or .road, field x_m) when the run and the
// reference do not overlap, the overlap is shorter than min_length_m, the
// run does not correlate with the start vehicle on the reference (too
// smooth, too noisy, another road), or no free parameter is identifiable.
CalibrationSummary Calibrate(const vehicle::VehicleParams& start, const vehicle::SensorSet& sensors,
                             const vehicle::Run& run, const road::RoadProfile& reference,
                             const CalibrationOptions& options,
                             const CalibrationSources& sources = {},
                             const ProgressFunction& progress = {});

// The calibrated vehicle's TOML (the vehicle file format), after a comment
// header of `header` lines and the identified figures.
std::string CalibratedVehicleToml(const CalibrationSummary& s,
                                  const std::vector<std::string>& header, bool with_time = true);
// The markdown report: values +- sigma, correlations, per-channel fit
// before and after, parameters held and why.
std::string CalibrationReportMarkdown(const CalibrationSummary& s,
                                      const std::vector<std::string>& header,
                                      bool with_time = true);

}  // namespace roadprof::calibrate
