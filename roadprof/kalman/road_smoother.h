#pragma once
// Model-based road estimation: a Kalman filter and a Rauch-Tung-Striebel
// smoother on the linearised 7-DOF ride model, with the road under each
// wheel as augmented states. Needs no training and works at any speed.
//
// States (22): x = [q (7), q' (7), z (4), p (4)] with q the ride model's
// coordinates (vehicle/model.h, Dof order), z the road height under each
// wheel (fl fr rl rr, m) and p its slope dz/dx (m/m).
//
// Road prior. ISO 8608 gives the displacement PSD Gd(n) = Gd(n0)(n0/n)^2 in
// spatial frequency n. In distance, each wheel's road is the shaping filter
//   dz/dx = p - a z,   dp/dx = -b p + w(x),   E[w(x) w(x')] = q_x delta(x - x'),
// whose one-sided PSD G_z(n) = 2 q_x / ((4 pi^2 n^2 + a^2)(4 pi^2 n^2 + b^2))
// equals Gd(n0)(n0/n)^2 between the corners a = 2 pi n_low and
// b = 2 pi n_high when q_x = 2 pi^2 n0^2 b^2 Gd(n0). The low corner keeps the
// unobservable long waves (hills) bounded; the high corner makes z
// differentiable, so the tyre damper's input r' = v (p - a z) is a state
// (no white noise feeds the accelerations directly). Driven at speed v,
// d/dt = v d/dx: the road's time constants scale with 1/v and the process
// noise intensity in time is v q_x (w(v t) has intensity q_x / v, times v^2).
//
// Vehicle. M q'' + C q' + K q = K_r z + C_r z' (vehicle::LinearModel: tangent
// rates at the static point, equivalent linear dampers), so with
// z' = v (p - a z)
//   q'' = M^-1 (-K q - C q' + (K_r - a v C_r) z + v C_r p).
// Continuous system x' = A(v) x + G w, G = [0; 0; 0; I4]. Measurements: the
// seven accelerations y = Out q'' = H(v) x + e, e ~ N(0, R), R diagonal from
// the sensor noise RMS (a floor stands for model error: the real vehicle's
// curves are not its tangents).
//
// Discretisation over a sample dt at speed v: F = exp(A dt) and
// Q = int_0^dt exp(A s) G Qc G^T exp(A s)^T ds by Van Loan's method (one
// matrix exponential of the 44 x 44 block [[-A, G Qc G^T], [0, A^T]] dt).
// Both depend on v only, so they are computed once per speed and cached, the
// speed rounded to speed_step_m_per_s (a changing speed is then time-varying
// at no extra cost per sample).
//
// Filter: predict x = F x, P = F P F^T + Q; update with the innovation
// e = y - H x, S = H P H^T + R, K = P H^T S^-1, x += K e and the Joseph form
// P = (I - K H) P (I - K H)^T + K R K^T (stays symmetric positive definite
// in floating point), symmetrised. The normalised innovation squared
// e^T S^-1 e is chi-square with 7 degrees of freedom when the model is
// right: its mean is a consistency check. Smoother (RTS, offline):
// J_k = P_k F^T P_{k+1|k}^-1, x_k^s = x_k + J_k (x_{k+1}^s - F x_k),
// P_k^s = P_k + J_k (P_{k+1}^s - P_{k+1|k}) J_k^T. Over the whole run, memory
// is linear in it: the filtered mean and covariance of every sample (22 +
// 22 x 22 doubles); see "Long runs" for the windows.
//
// Long runs (more than window_samples samples). The whole-run smoother
// keeps every sample's filtered mean and, while the filter has not settled
// (always, at a changing speed), its covariance, and recomputes the Riccati
// step per sample. A long run instead takes
//  - steady-state gains per speed model (the cache's 0.05 m/s bins): for
//    each bin, once, the steady prediction covariance (doubling, below),
//    the filter gain K, S^-1, the RTS gain J = P_f F^T P_p^-1 and the
//    steady smoothed covariance P_s = P_f + J (P_s - P_p) J^T (a Stein
//    equation, by doubling: P_s = sum_k J^k C J^kT, C = P_f - J P_p J^T).
//    Per sample the filter and smoother are then matrix-vector work at any
//    speed. The filter covariance of a speed lags the steady one of its bin
//    while the speed changes; measured on the jeep (class C, 8-30 m/s, ramps
//    of 1-2 m/s^2), the smoothed road differs from the time-varying
//    filter's by 0.4-0.6 % of the road's RMS (at most 2.4-3.6 %, at the
//    ramps) outside the start-up, and the mean NIS by 1e-4 of itself. The
//    start-up differs more: x = 0 with the steady gain from the first
//    sample, against the stationary prior's covariance. At the run's end
//    the smoothed covariance is carried back from the filtered one (the
//    front/rear tie weighs by it).
//  - fixed-interval smoothing over overlapping windows: the filter runs
//    once over the whole run (it is causal: no window changes it); every
//    window_samples samples, the RTS pass runs back from the newest sample,
//    overlap_m metres beyond the window's end, starting from its filtered
//    mean, and writes the window. The error of that start decays as
//    J^k: per metre by the smallest exp(-decay) over the bins seen, decay =
//    -ln(spectral radius of J) / (v dt). overlap_m = ln(1 / window_tolerance)
//    / decay (377 m for the jeep with the defaults; more with a lower noise
//    floor, which trusts the data over a longer span), so the windows'
//    result differs from one whole-run pass with the same gains by about
//    window_tolerance of the state's scale (measured 1e-8-1e-7 of the road's
//    RMS). Memory: the window and overlap's filtered means (200 B a
//    sample), independent of the run's length.
// Runs that fit in one window take the whole-run smoother, bit for bit.
// StreamSmoother (below) is the windowed path fed a block of rows at a time
// from a run file read in blocks: its rows leave in order as each window's
// overlap is past, so neither the run nor the estimate is held.
//
// Front and rear. The rear wheels roll over the front tracks a wheelbase
// later in distance. The smoother estimates the four heights separately;
// with tie_front_rear, each track's front and rear estimates of the same
// road point (matched in x, interpolated) are averaged with inverse-variance
// weights from the smoothed covariances, and that one track is written under
// both wheels.
//
// Estimated noise (estimate_noise). Innovation-based adaptive estimation
// by covariance matching (R. K. Mehra, "On the identification of variances
// and adaptive Kalman filtering", IEEE Trans. Autom. Control 15(2), 1970;
// K. A. Myers, B. D. Tapley, "Adaptive sequential estimation with unknown
// noise statistics", IEEE Trans. Autom. Control 21(4), 1976): with the
// right model the innovations e_k = y_k - H x_k|k-1 have covariance
// S_k = H P_k|k-1 H^T + R, so each pass of the filter updates
//   R_cc <- R_cc + mean_k(e_c^2) - mean_k(S_cc)   (floored at 1e-6 mean(e_c^2))
// and the filter is run again, until no channel's RMS moves by more than
// noise_tolerance (2-5 updates from a start 2-20 x off). The passes before
// the last need only the statistics; at one speed with no inflated channel
// they use the steady-state (constant-gain) filter, its Riccati equation
// solved by doubling (Chu, Fan, Lin 2005; see the .cc), so they cost
// matrix-vector work; the last is the full filter and smoother. Only the body
// channels (bounce, pitch, roll) are matched: white noise on a wheel channel
// cannot be told from the road's high-frequency part, which reaches the
// wheel accelerations almost unfiltered (matched per channel, the wheel
// variances fall towards zero pass after pass while the road states take
// the noise in). The wheel channels take the bounce channel's value (the
// same kind of accelerometer). The estimate also takes in model error, as
// the fixed floor does. The mean NIS is then 7 within its chi-square
// bounds on data from the model itself; on ISO roads synthesised only up to
// 1 cycle/m it stays near 3.8, because the prior's roughness up to its high
// corner (4 cycle/m) predicts more wheel acceleration than such a road gives.
//
// Airborne tyres (tyre force zero, as on the paper's F roads at 30 m/s:
// each wheel is off the ground about 45 % of the time) are outside a linear
// model: the estimate there is the model's best fit, not the road, and the
// mean NIS rises (11-12 there, against 2-10 where the tyres stay down).
// airborne_inflation is the simple remedy that was tried and measured, and
// it does NOT help, so it is off by default (kept to reproduce the finding):
// where a wheel's acceleration is below airborne_acc_m_per_s2 (-0.8 g; a
// wheel in the air falls at -g minus its spring force over its mass), that
// wheel channel's noise RMS is multiplied by airborne_noise_factor (100).
// On F roads at 30 m/s (fixed amplitudes, seeds 1-3) in-band r fell from
// 0.710-0.732 to 0.649-0.672; the IRI error fell from 33.5-35.2 % to
// 30.3-33.7 %. With the true contact state in place of the flag the result
// is the same (r 0.650-0.674): the wheel channel is the one that sees the
// wheel move, and without it the model's tyre spring (wrong in the air)
// still ties road and wheel. The flag itself is poor too: wheel hop on the
// ground gives accelerations below -0.8 g (to -7 g on class C at 20 m/s
// with every tyre down, flagging 44-46 % of the samples; to -37 g on F).
// Freeing the road states instead (their process noise RMS x 3 where
// flagged) diverged (r near 0). The known cure is a model per contact
// pattern (tyre force removed for an airborne wheel, its static load an
// input) chosen by an interacting-multiple-model filter.
//
// References: the approach of M. Doumiati, A. Victorino, A. Charara,
// D. Lechner, "Estimation of road profile for vehicle dynamics motion:
// experimental validation", American Control Conference 2011 (Kalman filter
// on a suspension model with the road as a state), and of A. Gonzalez et al.
// on road-profile estimation from vehicle accelerations; the shaping filter
// for ISO 8608 roads follows e.g. J. Y. Wong, Theory of Ground Vehicles, 4th
// ed., ch. 7. RTS smoother: H. E. Rauch, F. Tung, C. T. Striebel, AIAA J.
// 3(8), 1965; S. Sarkka, Bayesian Filtering and Smoothing (Cambridge 2013),
// ch. 8. Van Loan: C. F. Van Loan, IEEE Trans. Autom. Control 23(3), 1978.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/io/field_info.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/sensors.h"

namespace roadprof::kalman {

struct RoadSmootherOptions {
  // Road roughness of the prior, Gd(n0) at n0 = 0.1 cycle/m (m^3); the
  // default is class E's geometric mean (the paper's E and F roads; a
  // rougher prior only trusts the measurements more).
  double gd_n0_m3 = 4096e-6;
  double low_cutoff_cycle_per_m = 0.02;  // a / 2 pi, below the scored band
  double high_cutoff_cycle_per_m = 4.0;  // b / 2 pi, above it
  // Sensor noise RMS on each linear channel (m/s^2) and on pitch and roll
  // (rad/s^2; negative: the same number). Also stands for model error: on
  // the nonlinear jeep (class C-F roads, 10-30 m/s, no sensor noise) 1 m/s^2
  // scored better in band than 0.05 or 0.2 in all but one of 12 cases.
  double noise_rms_m_per_s2 = 1.0;
  double noise_rms_rad_per_s2 = -1;
  // On a gyro of a sensor set (rad/s), the same kind of floor: a model
  // error of about 1 rad/s^2 at the wheel-hop frequencies (8-12 Hz) is
  // about 0.02 rad/s of rate.
  double noise_rms_rad_per_s = 0.02;
  double speed_step_m_per_s = 0.05;  // speed rounding for the F, Q cache
  // Estimate the noise variances from the data (adaptive, innovation based;
  // see "Estimated noise" above): the noise_rms values are then the start.
  bool estimate_noise = false;
  int noise_iterations = 30;      // at most this many updates of R (each a filter pass)
  double noise_tolerance = 0.03;  // stop when no channel's RMS moved by more (relative)
  // Airborne wheels (see "Airborne tyres" above: measured not to help, so
  // off): where a wheel's acceleration is below airborne_acc_m_per_s2, that
  // wheel channel's noise RMS is multiplied by airborne_noise_factor, over
  // the sample and airborne_margin_samples on each side.
  bool airborne_inflation = false;
  double airborne_acc_m_per_s2 = -0.8 * 9.80665;
  double airborne_noise_factor = 100;
  int airborne_margin_samples = 2;
  bool tie_front_rear = true;
  // Long runs (see "Long runs" above): a run of more samples is smoothed in
  // windows of this many with steady-state gains per speed bin; a run of at
  // most this many, whole (time-varying filter). 65536 samples: 5.5 min at
  // 200 Hz, within 300 MiB on the whole-run path at a changing speed.
  long window_samples = 65536;
  // The windows' overlap: the truncated backward pass's start has decayed to
  // this fraction (ln(1/tolerance) / decay metres).
  double window_tolerance = 1e-6;
  // Take the windowed, steady-gain path even for a run that fits in one
  // window (tests and benchmarks: it is then one backward pass over the run).
  bool force_windowed = false;
  // On the windowed path, called after each window with the fraction of the
  // samples done (e.g. to report progress on stderr); may be empty.
  std::function<void(double)> progress;
  // Throws InputError naming the option (its key in VisitFields).
  void Validate() const;

  // The fields `roadprof estimate --method kalman` sets by flag (the prior's
  // roughness and the noise are the command's: a class or a number, "auto").
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "airborne_inflate",
                .help = "Where a wheel's acceleration is below -0.8 g (airborne?), inflate its "
                        "channel's noise x 100. Measured NOT to help on F roads at 30 m/s (in-band "
                        "r 0.71-0.73 -> 0.65-0.67; docs/kalman.md), so off by default",
                .scope = kOnCommandLine},
      airborne_inflation);
    v(FieldInfo{.key = "low_cutoff",
                .help =
                    "Road prior's low corner, cycle/m (long waves the accelerations cannot see)",
                .scope = kOnCommandLine,
                .range = kWavenumberRange},
      low_cutoff_cycle_per_m);
    v(FieldInfo{.key = "high_cutoff",
                .help = "Road prior's high corner, cycle/m",
                .scope = kOnCommandLine,
                .range = kWavenumberRange},
      high_cutoff_cycle_per_m);
  }
};

struct RoadSmootherSummary {
  long samples = 0;
  double mean_nis = 0;   // mean normalised innovation squared (7 if consistent)
  int speed_models = 0;  // distinct (F, Q) pairs computed
  // Noise RMS used per channel (kAccChannels order, or the sensor set's;
  // m/s^2, rad/s^2 for pitch and roll, rad/s for a gyro): the options'
  // values, or the estimate with estimate_noise.
  Vec noise_rms = Vec::Zero(7);
  int noise_iterations = 0;  // updates of R, each followed by a filter pass (0: not estimated)
  // With airborne_inflation: the share of the wheel samples (4 n) whose
  // noise was inflated (flagged airborne); 0 without.
  double airborne_share = 0;
  bool airborne_inflated = false;
  // The windowed path ("Long runs"): windows smoothed (0: the whole run in
  // one pass, time-varying filter) and their overlap (m).
  long windows = 0;
  double overlap_m = 0;
  std::string BriefReport() const;
};

struct RoadEstimate {
  Mat road_m;      // [n x 4] smoothed road heights, fl fr rl rr
  Mat road_std_m;  // [n x 4] their standard deviations (smoothed)
  Vec nis;         // [n] normalised innovation squared per sample
  RoadSmootherSummary summary;
};

// The discrete model at one speed (for tests and diagnostics):
// x_{k+1} = F x_k + w_k, w_k ~ N(0, Q); y_k = H x_k + e_k.
struct DiscreteModel {
  Mat F;  // [22 x 22]
  Mat Q;  // [22 x 22]
  Mat H;  // [7 x 22] (a sensor set: [m x 22])
};
DiscreteModel Discretise(const vehicle::VehicleParams& vehicle, const RoadSmootherOptions& options,
                         double speed_m_per_s, double dt_s);

// The same with the measurements of a sensor set (vehicle/sensors.h): H
// row per sensor (an accelerometer's point on the body or an axle, a gyro's
// rate state), noise from the file with the options' floor of its kind in
// quadrature (noise_rms_m_per_s2, noise_rms_rad_per_s2, noise_rms_rad_per_s).
DiscreteModel Discretise(const vehicle::VehicleParams& vehicle, const vehicle::SensorSet& sensors,
                         const RoadSmootherOptions& options, double speed_m_per_s, double dt_s);

// Estimates the road under each wheel from accelerations acc ([n x 7],
// kAccChannels order) sampled at rate_hz, at speed speed_m_per_s ([n], > 0;
// one value per sample), front-axle positions x_m ([n], for the front/rear
// tie; may be empty when tie_front_rear is off). Throws InputError for bad
// options or data.
RoadEstimate EstimateRoad(const vehicle::VehicleParams& vehicle, const Mat& acc,
                          const Vec& speed_m_per_s, const Vec& x_m, double rate_hz,
                          const RoadSmootherOptions& options);

// The same from the columns of a sensor set (acc [n x m], the set's order).
// Where the set cannot tell the left track from the right (one body point,
// no roll sensor), their mean is written under both wheels. The noise
// estimate (estimate_noise) matches the body sensors; axle accelerometers
// take the first body accelerometer's value or keep their own.
// airborne_inflation is refused (it reads the wheel channels).
RoadEstimate EstimateRoad(const vehicle::VehicleParams& vehicle, const vehicle::SensorSet& sensors,
                          const Mat& acc, const Vec& speed_m_per_s, const Vec& x_m, double rate_hz,
                          const RoadSmootherOptions& options);

// The smoother over a run (vehicle/simulate.h): its accelerations (the
// seven, or a sensor set's columns when `sensors` is given), at the speed
// speed_m_per_s when > 0, else its speed_m_per_s column or x_m
// (vehicle::RunSpeed, naming `source`); the front/rear tie only when the
// run has x_m. What `roadprof estimate --method kalman` and the Python
// module call.
RoadEstimate EstimateRoadOfRun(const vehicle::VehicleParams& vehicle,
                               const vehicle::SensorSet* sensors, const vehicle::Run& run,
                               double speed_m_per_s, const std::string& source,
                               RoadSmootherOptions options);

// Streaming (a run read in blocks, vehicle/run_stream.h): the windowed path
// of "Long runs" fed a block of rows at a time, the seven channels. Each
// window's smoothed rows go through the front/rear tie (which needs the
// rows a wheelbase ahead, held until they are smoothed) and leave in order,
// one call of `sink` a row. Memory: the window and overlap's filtered means
// and rows (about 230 B a sample) and a wheelbase of smoothed rows,
// independent of the run's length. The rows are EstimateRoad's on the
// windowed path (force_windowed, or a run of more than window_samples) bit
// for bit; the summary's mean NIS is summed in row order (Eigen's sum over
// the whole run may round differently in the last bits). The noise estimate
// (estimate_noise: a pass over the run per update) and airborne_inflation
// are refused: they need the run whole. options.progress is not called (the
// caller knows the run's rows and reports by block read).
class StreamSmoother {
 public:
  // row: 0-based index in the run; road_m: the four wheels, fl fr rl rr.
  using RowSink = std::function<void(long row, double t_s, double x_m, const double* road_m)>;
  StreamSmoother(const vehicle::VehicleParams& vehicle, double rate_hz,
                 const RoadSmootherOptions& options, RowSink sink);
  ~StreamSmoother();
  StreamSmoother(const StreamSmoother&) = delete;
  StreamSmoother& operator=(const StreamSmoother&) = delete;
  // The next rows (acc [k x 7], speed and x_m [k]; x_m may be empty when
  // the tie is off, then 0 is passed on as x).
  void Push(const Vec& t_s, const Mat& acc, const Vec& speed_m_per_s, const Vec& x_m);
  // Smooths the last window, sends the remaining rows and returns the summary.
  RoadSmootherSummary Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One line for the estimate's comments: what a sensor set's estimate is
// (which tracks are told apart, how front and rear are found).
std::string WhatIsEstimated(const vehicle::SensorSet& sensors);

}  // namespace roadprof::kalman
