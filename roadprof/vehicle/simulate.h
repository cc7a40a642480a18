#pragma once
// Driving the ride model over a road: time integration, sampling and the
// run file.
//
// Kinematics. The vehicle drives at a constant speed v or under a speed
// profile v(x) of the front axle's distance (speed_profile.h: dx/dt = v(x)
// solved exactly per profile interval, so x(t) carries no integration
// error; at constant speed x_f(t) = x_start + v t, the same numbers as
// before speed profiles existed). The rear axle is at x_f(t) - wheelbase:
// the rear wheels see the front tracks a wheelbase later in distance (at
// constant speed exactly wheelbase / v later in time). Both axles move at
// v(t), so the road's rate under a wheel is v(t) times the local slope. Left
// out: the pitch (and load transfer) that longitudinal acceleration causes
// (m a h / wheelbase moves from the rear axle to the front, h the CG height,
// which the model does not have): with h = 0.6 m about 5 % of a static axle
// load per m/s^2, but it changes as slowly as the speed does, so it tilts the
// body quasi-statically, well below the 1-20 Hz band of the ride outputs. By default the run starts
// with the rear axle on the first road sample and ends when the front axle reaches the last one; a
// road too short for the requested run is an InputError, never zero padding. The road is linear
// between its samples.
//
// Start. The vehicle starts in static equilibrium on the road heights under
// its wheels at t = 0 (RideModel::Equilibrium), so there is no gravity
// settling transient; a flat road gives zero accelerations to round-off.
//
// Integration. Classical 4th-order Runge-Kutta (boost::numeric::odeint::
// runge_kutta4) on a fixed internal step h = 1 / (rate_hz * k), k the
// smallest multiple of 4 making h <= max_step_s (default 1.25 ms at 200 Hz).
// Where a force law changes piece inside a step (tyre lift-off and landing,
// stop contact, damper and spring curve knees: RideModel::Branches), the
// instant is located by bisection on the step's Hermite interpolant and the
// step restarted there, so the kinks and the landing jump do not cost RK4
// its order. The state is a std::array: the stepping loop allocates nothing.
//
// Outputs. The seven accelerations are the model's own, as exact means over
// windows of 1 / (2 rate_hz) (velocity increments of the integrated state,
// so a landing impact is not point-sampled and the outputs do not depend on
// the internal step), flattened by a 3-tap correction of the window's sinc
// response, low-pass filtered with a zero-phase Butterworth filter
// (signal::FiltFiltPaddedRows, order 4, cut-off 0.8 x the output Nyquist
// frequency) at 2 rate_hz and decimated to rate_hz. The road columns are
// the true heights under each wheel (its contact centre) at the output
// instants.
//
// Tyre contact. With tyre.contact_length_m > 0 the tyres are driven by the
// road's moving average over the contact length (tyre_contact.h, the basic
// enveloping model); the road the run needs is then that average's range,
// L/2 shorter at each end. 0 (the default) is point contact, the same
// numbers as before the option existed. Optional sensor
// noise is white Gaussian, added after sampling, seeded.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/field_info.h"
#include "roadprof/road/profile.h"
#include "roadprof/vehicle/gps.h"
#include "roadprof/vehicle/model.h"
#include "roadprof/vehicle/params.h"
#include "roadprof/vehicle/speed_profile.h"

namespace roadprof::vehicle {

// Limits of one simulation (stated in `simulate --help`): about 7 h at
// 200 Hz, some 2 GB of memory.
inline constexpr double kMaxOutputSamples = 5e6;
inline constexpr double kMaxInternalSteps = 2e8;
inline constexpr double kMaxRoadHeight_m = 1000;

inline constexpr std::string_view kSpeedColumn = "speed_m_per_s";

struct SimulationOptions {
  double speed_m_per_s = 30;  // the paper's 30 m/s; in (0, 100]
  // When set, replaces speed_m_per_s: speed as a function of the front
  // axle's distance. It must cover the drive from its start to its end.
  std::optional<SpeedProfile> speed_profile;
  double rate_hz = 200;  // output sample rate
  // Largest internal RK4 step; the step used is 1 / (rate_hz * k) for the
  // smallest multiple k of 4 that meets this bound (1.25 ms at 200 Hz).
  double max_step_s = 1.25e-3;
  // Sensor noise, RMS, white: on the four wheel and the bounce channels
  // (m/s^2) and on pitch and roll (rad/s^2). A negative angular value means
  // "the same number as the linear one" (an angular channel from
  // accelerometers 1 m apart would have about that).
  double noise_rms_m_per_s2 = 0;
  double noise_rms_rad_per_s2 = -1;
  std::uint64_t seed = 1;
  // Front axle position at t = 0 (m); unset: road start + wheelbase (the rear
  // axle on the road's first sample).
  std::optional<double> start_m;
  // Run length (s); 0: until the front axle reaches the road's end.
  double duration_s = 0;
  int anti_alias_order = 4;                 // Butterworth order, 1..16
  double anti_alias_cutoff_fraction = 0.8;  // of the output Nyquist frequency
  // Throws InputError naming the option (its key in VisitFields) and the
  // violated bound.
  void Validate() const;

  // The fields `roadprof simulate` sets by flag (the speed, a number or a
  // speed profile file, and the start are the command's).
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "rate",
                .help = "Output sample rate, Hz",
                .scope = kOnCommandLine,
                .range = kSampleRateRange},
      rate_hz);
    v(FieldInfo{.key = "max_step",
                .help = "Largest internal RK4 step, s (used: 1/(rate k), k the smallest multiple "
                        "of 4 meeting it); tyre lift-off, stop contacts and curve knees are "
                        "located inside a step",
                .scope = kOnCommandLine,
                .range = kMaxStepRange},
      max_step_s);
    v(FieldInfo{.key = "noise_rms",
                .help = "Sensor noise RMS on the wheel and bounce channels, m/s^2 (0: none)",
                .scope = kOnCommandLine,
                .range = kNoiseRmsRange},
      noise_rms_m_per_s2);
    v(FieldInfo{.key = "noise_rms_angular",
                .help = "Sensor noise RMS on pitch and roll, rad/s^2 (negative: same number as "
                        "--noise-rms)",
                .scope = kOnCommandLine,
                .range = kAngularNoiseRmsRange},
      noise_rms_rad_per_s2);
    v(FieldInfo{.key = "seed", .help = "Seed of the sensor noise", .scope = kOnCommandLine}, seed);
    v(FieldInfo{.key = "duration",
                .help = "Run length, s (0: until the front axle reaches the road's end)",
                .scope = kOnCommandLine,
                .range = kDurationRange},
      duration_s);
  }
};

// A simulated (or read) run, sampled at rate_hz.
struct Run {
  Vec t_s;            // [n] time from the start, s
  Vec x_m;            // [n] front axle position on the road, m (empty if not in a file)
  Vec speed_m_per_s;  // [n] front axle speed, m/s (empty if not in a file)
  // [n] WGS 84 position of the front axle, degrees (empty if not in the
  // file): held fixes already interpolated (vehicle/gps.h).
  Vec lat_deg, lon_deg;
  TrackInfo track;  // how lat_deg, lon_deg (and x_m from them) were read
  Mat acc;          // [n x 7] accelerations, roadprof::kAccChannels order
  Mat road;         // [n x 4] true road heights, kRoadChannels order (0 columns if absent)
  // Diagnostics of a simulation (not written to the run file), at the output
  // instants, unfiltered: tyre forces (N) and suspension compressions from
  // static at the springs (m), fl fr rl rr.
  Mat tyre_force_N;  // [n x 4]
  Mat deflection_m;  // [n x 4]
  // Body pitch and roll rates (rad/s) at the output instants, unfiltered:
  // what a gyro reads (vehicle/sensors.h). Not written to the run file.
  Mat body_rate_rad_per_s;  // [n x 2]
  int internal_steps_per_sample = 1;
  long located_events = 0;  // force-law changes located inside internal steps
  double rate_hz() const;   // from t_s
};

// Simulates `params` over `road`. Throws InputError for bad options or a road
// too short for the run (field "x_m").
Run Simulate(const VehicleParams& params, const road::RoadProfile& road,
             const SimulationOptions& options);

// Free response on a flat road at height zero from equilibrium + `offset`
// (14 values: q then q'), with RK4 at step `step_s`, recording every
// `record_every` steps, without filtering. For tests and the eigen check.
struct FreeResponse {
  Vec t_s;           // [m]
  Mat state;         // [m x 14]
  Mat acc;           // [m x 7]
  Vec energy_J;      // [m] RideModel::Energy
  Mat tyre_force_N;  // [m x 4]
};
FreeResponse SimulateFree(const VehicleParams& params, const State& offset, double step_s,
                          int steps, int record_every = 1);

// Run file: t_s,x_m,speed_m_per_s,lat_deg,lon_deg,acc_fl..acc_roll,
// road_fl..road_rr (x_m and speed_m_per_s when run has them, as every
// simulated run does; lat_deg, lon_deg when it has a track; the road
// columns when run.road has 4 columns), '#' comments at the top; written
// atomically.
// The run file's columns (t_s, x_m and speed_m_per_s when the run has
// them, the seven accelerations, road_* when it has them) as a table, with
// `comments`; what WriteRunCsv writes.
io::CsvTable RunTable(const Run& run, const std::vector<std::string>& comments = {});
void WriteRunCsv(const std::string& path, const Run& run,
                 const std::vector<std::string>& comments = {});
// Reads a run file: t_s (at least two rows, increasing, evenly spaced) and
// the seven acc_* columns are required; x_m, speed_m_per_s (> 0; files
// written before it existed have none) and the four road_* columns (all four
// or none) are optional, and so are lat_deg, lon_deg (ReadRunTrack). Errors
// name the file, line and column. The one reader of the format:
// nn::ReadRunFile uses RunFromCsvTable too.
Run ReadRunCsv(const std::string& path);
// The same on a parsed table (table.source names the file in messages).
// accelerations = false: the run's t_s, x_m, speed and road_* only (a run of
// another sensor set, vehicle/sensors.h, read for its truth); acc is [n x 0].
Run RunFromCsvTable(const io::CsvTable& table, bool accelerations = true);
// The readers' handling of a track (both run readers call it last): reads
// lat_deg, lon_deg when the table has them (vehicle/gps.h: checked, held
// fixes interpolated) and, when the run has neither x_m nor a speed, sets
// x_m to the great-circle distance along the track (run->track.x_from_track).
void ReadRunTrack(const io::CsvTable& table, Run* run);

}  // namespace roadprof::vehicle
