#pragma once
// The field estimator: one network for every speed, working in distance.
//
// A run (accelerations in time, the front axle's position x_m and speed v)
// is moved to a regular distance grid (distance.h, bin means), where the
// road lives and where the rear axle sees the front's road at a fixed lag
// (the wheelbase), whatever the speed. Physics features per grid point:
//   zw_*  the wheel accelerations divided by v^2 (~ d^2 z_wheel / dx^2),
//         integrated twice in x over the target band: the wheel's own
//         height, which follows the road below the wheel-hop mode;
//   aw_*  the wheel accelerations band-passed: the tyre deflection (road
//         minus wheel) follows from m_u a_u / k_t, linear in them at every
//         speed (a / v^2 instead made the network form v^2 products, and
//         its short waves came out 4-7 dB low: docs/field.md);
//   zb_*, ab_* the same for bounce, pitch and roll;
//   speed the speed, so that one network covers the speed range (the
//         wheel-hop and body modes sit at fixed frequencies, i.e. at
//         wavelengths that scale with v).
// A NARX network without feedback (nn/narx.h) maps a window of features
// (input delays in grid samples, e.g. -10:5:10 = +-1 m) to the four wheels'
// road heights in the target band; front and rear estimates of each track
// are then averaged at the same road position (rear at x - wheelbase), as
// the Kalman smoother ties them. The estimate goes back to the run's rows
// by linear interpolation.
//
// Calibration. A least-squares network shrinks what it cannot predict
// towards zero, so its profiles come out a few per cent smooth and their IRI
// low (5-10 % on the corpus). As response-type roughness meters are
// calibrated against reference profiles (ASTM E1364), the trained model
// carries gains at kCalibrationKnots speeds over its trained range: the
// ratio of true to estimated IRI summed over the training runs' 100 m
// segments (never a test road) driven nearest each speed, applied to the
// estimate at the local speed (linear between the knots). IRI is linear in
// the profile's amplitude, so this removes the bias on average without
// touching correlations; without it the corpus's IRI comes out 11 % high
// at 8 m/s and 5 % low at 22-30 m/s (data/studies/field.toml).
//
// The target band. Very long waves leave no acceleration (a road wave of
// wavelength L at speed v excites (2 pi v / L)^2 z), so no estimator
// recovers hills; the estimate targets wavelengths 0.5-40 m (0.025-2
// cycle/m, the upper limit below the simulate anti-alias cut-off of 80 Hz
// at 30 m/s and 200 Hz). IRI's band (about 1.3-30 m) is inside. Training
// targets are the true profiles band-passed to it, and scores are taken in
// it (study/field_definition.h).
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/field/distance.h"
#include "roadprof/io/field_info.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/vehicle/sensors.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::field {

inline constexpr int kCalibrationKnots = 4;

struct TargetBand {
  double spacing_m = 0.1;               // distance grid
  double band_min_cycle_per_m = 0.025;  // 40 m waves
  double band_max_cycle_per_m = 2.0;    // 0.5 m waves
  void Validate() const;
};

// The feature columns, in order (15).
std::vector<std::string> FeatureNames();

// Features on `grid` from accelerations and speed already on the grid
// ([g x 7] kAccChannels order, [g]).
Mat Features(const Mat& acc_on_grid, const Vec& speed_on_grid, const TargetBand& band);

// The feature columns of a sensor set (vehicle/sensors.h), from what is
// there: per accelerometer or angular accelerometer z_<column> (a / v^2
// integrated twice over the band) and a_<column> (band-passed); per gyro
// i_<column> (rate / v integrated once: the angle in distance) and
// g_<column> (band-passed); then speed.
std::vector<std::string> FeatureNames(const vehicle::SensorSet& sensors);
Mat SensorFeatures(const vehicle::SensorSet& sensors, const Mat& on_grid, const Vec& speed_on_grid,
                   const TargetBand& band);

struct FieldModel {
  TargetBand band;
  double wheelbase_m = 2.28;                            // front/rear tie
  double speed_min_m_per_s = 0, speed_max_m_per_s = 0;  // trained range
  // Calibration (see above): gains at increasing speeds; empty: gain 1.
  std::vector<double> calibration_speeds_m_per_s, calibration_gains;
  nn::NarxModel network;
  // The sensor set the model was trained on (its run columns and features);
  // unset: the seven channels and FeatureNames().
  std::optional<vehicle::SensorSet> sensors;
  double GainAt(double speed_m_per_s) const;  // held at the ends        // inputs FeatureNames(),
                                              // outputs road_fl..road_rr; rate = 1/spacing
};

inline constexpr const char* kFieldFormat = "roadprof-field";
inline constexpr int kFieldFormatVersion = 1;
nlohmann::json FieldToJson(const FieldModel& model);
FieldModel FieldFromJson(const nlohmann::json& j, const std::string& source);
void SaveField(const std::string& path, const FieldModel& model);
FieldModel LoadField(const std::string& path);
// True when the JSON file's "format" is kFieldFormat (peeks; false on any error).
bool IsFieldModelFile(const std::string& path);

// The field network's settings (the field study's [network] defaults and
// `roadprof train --kind field`'s): one hidden layer of 8 tanh, feature
// delays -10:5:10 grid samples (+-1 m), no feedback, LM, 300 epochs.
nn::NarxOptions FieldNetwork();

// One training run: accelerations, x_m, speed and the true road (4 columns).
struct FieldTrainOptions {
  TargetBand band;
  double wheelbase_m = 2.28;
  double skip_m = 40;                     // dropped at each end of every run (start-up, DFT edges)
  nn::NarxOptions narx = FieldNetwork();  // input delays in grid samples; feedback must be empty
  // The runs' columns are this set's (run.acc [n x m]); unset: the seven channels.
  std::optional<vehicle::SensorSet> sensors;
  void Validate() const;

  // The command line's keys (`roadprof train --kind field`; the field study
  // reads its own tables); the network's are narx's own (NarxOptions).
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "skip_m",
                .help = "Dropped at each end of every run (start-up, band-pass edges), m",
                .scope = kOnCommandLine,
                .range = {0, 1e6, false, false, "m"}},
      skip_m);
    v(FieldInfo{.key = "wheelbase_m",
                .help = "Wheelbase: the rear wheels roll over the front's track this much later, m",
                .scope = kOnCommandLine,
                .range = {0.5, 20, false, false, "m"},
                .flag = "wheelbase"},
      wheelbase_m);
    v(FieldInfo{.key = "spacing_m",
                .help = "Distance grid of the features and the estimate, m",
                .scope = kOnCommandLine,
                .range = {0.01, 1, false, false, "m"},
                .flag = "spacing"},
      band.spacing_m);
    v(FieldInfo{.key = "band_min_cycle_per_m",
                .help = "Lower edge of the target band, cycle/m",
                .scope = kOnCommandLine,
                .range = {1e-4, 50, false, false, "cycle/m"},
                .flag = "band-min"},
      band.band_min_cycle_per_m);
    v(FieldInfo{.key = "band_max_cycle_per_m",
                .help = "Upper edge of the target band, cycle/m",
                .scope = kOnCommandLine,
                .range = {1e-4, 50, false, false, "cycle/m"},
                .flag = "band-max"},
      band.band_max_cycle_per_m);
  }
};

struct FieldTrainResult {
  FieldModel model;
  nn::NarxTrainResult network;
};

// Trains on `runs` (each with its true road: run.road [n x 4]), validation
// blocks and the collapse guard as nn::TrainNarx; calibrates on them
// (above).
//
// Fine-tuning (`init` given): the network starts from init's weights and
// scaling (nn::TrainNarx), and init's band, wheelbase and sensor set must be
// options' (the caller copies them). The trained speed range is the union of
// init's and the runs'; the calibration knots spread over it, each gain from
// the runs' segments nearest it as above, or init's gain at that speed where
// the runs have none (a few drives at one or two speeds leave the other
// knots where init had them).
FieldTrainResult TrainField(const std::vector<const vehicle::Run*>& runs,
                            const std::vector<std::string>& names, const FieldTrainOptions& options,
                            const nn::NarxEpochCallback& callback = {},
                            const FieldModel* init = nullptr);

struct FieldEstimate {
  DistanceGrid grid;   // front-axle positions
  Mat road_on_grid_m;  // [grid.size x 4], road under each wheel, front axle at grid x
  Mat road_m;          // [n x 4] at the run's rows
  Vec speed_on_grid;   // [grid.size] m/s
  double speed_min_m_per_s = 0, speed_max_m_per_s = 0;  // of the run
  std::string warning;     // non-empty when the run's speed leaves the trained range
  long blocks = 0;         // blocks of a long run (0: the whole run in one)
  long margin_points = 0;  // their margin either side
};

// Long runs. The features are convolutions in distance (BandIntegrate's
// zero-phase operator, whose impulse response decays exponentially: its
// nearest singularity is the high-pass corner's, n_min e^(i pi / 8)), the
// network a window of them and the front/rear tie a wheelbase: every
// estimate depends on a finite stretch of road. A run of more than
// block_points grid points is cut into blocks of that many, each computed
// on the block plus a margin either side: the operator's support (where
// its impulse response's tail, summed, falls below block_tolerance of the
// whole, for each power the features use: 730 m for the default band's
// band-pass, 240 m for its double integral) plus the network's delays and
// the wheelbase. Memory then follows the block, not the run, save the
// estimate's own columns (FieldStream, below, holds neither). Runs of at
// most block_points take the whole-run path (one DFT), bit for bit.
struct FieldEstimateOptions {
  long block_points = 131072;     // 13 km at 0.1 m
  double block_tolerance = 1e-7;  // the operator's tail beyond the margin, of its L1 norm
};

// A long run fed a block of rows at a time (a run file read in blocks,
// vehicle/run_stream.h), the seven channels: the grid from the run's first
// and last x_m (known before its rows: RunStream reads the last one first),
// each block of the grid computed once the rows that cover it and its margin
// have come, exactly as EstimateField's blocks, and the estimate at the
// run's rows sent in order to `sink` as soon as the grid points around them
// are done. Memory: a block and its margins of rows and grid points,
// independent of the run's length. Only for a run whose grid holds more
// than block_points (a shorter one takes EstimateField's whole-run path);
// the rows are EstimateField's bit for bit.
class FieldStream {
 public:
  using RowSink = std::function<void(long row, double t_s, double x_m, const double* road_m)>;
  // True when a run from first_x_m to last_x_m takes the block path.
  static bool Blocks(const FieldModel& model, double first_x_m, double last_x_m,
                     const FieldEstimateOptions& options = {});
  FieldStream(const FieldModel& model, double first_x_m, double last_x_m, std::string source,
              RowSink sink, const FieldEstimateOptions& options = {});
  ~FieldStream();
  FieldStream(const FieldStream&) = delete;
  FieldStream& operator=(const FieldStream&) = delete;
  // The next rows: t_s, x_m, speed [k], acc [k x 7].
  void Push(const Vec& t_s, const Mat& acc, const Vec& speed_m_per_s, const Vec& x_m);
  // The last blocks and rows; the estimate's speed range, warning, blocks
  // and margin (its columns are left empty).
  FieldEstimate Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Estimates from the run's accelerations and speed alone (never its road).
FieldEstimate EstimateField(const FieldModel& model, const vehicle::Run& run,
                            const std::string& source, const FieldEstimateOptions& options = {});

// BandIntegrate's support for one power: the smallest half-width P (grid
// points) with sum_{|j| > P} |h_j| <= tolerance sum_j |h_j|, h its impulse
// response on the grid.
long BandSupportPoints(double spacing_m, double n_min_cycle_per_m, double n_max_cycle_per_m,
                       int power, double tolerance);

}  // namespace roadprof::field
