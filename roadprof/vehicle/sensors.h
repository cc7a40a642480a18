#pragma once
// The sensors a user has: a list of channels declared in a TOML file
// (docs/sensors.md), each one a column of the run file, and what the ride
// model says each one measures.
//
// Kinematics (vehicle/model.h: z up, x forward, y to the left, pitch theta
// nose-down positive, roll phi left side up). A point on the sprung body at
// (x, y) from its centre of gravity moves by z_b - x theta + y phi, so a
// vertical accelerometer there reads
//   a = z_b'' - x theta'' + y phi''.
// A point on a beam axle at y from the axle centre moves by z_a + y phi_a:
//   a = z_a'' + y phi_a''
// (the wheel channels acc_fl..acc_rr are these at y = +-track/2). A gyro on
// the body reads theta' or phi' (the same everywhere on a rigid body), an
// angular accelerometer theta'' or phi''. Every reading is linear in the
// model's accelerations and rates, so the simulator's seven anti-aliased
// outputs give any accelerometer exactly (a linear filter commutes with a
// linear combination): the axle's bounce is the mean of its two wheel
// channels, its roll the difference over the track.
//
// Imperfections, per sensor: white Gaussian noise of RMS noise_rms (seeded
// per column, so adding a sensor does not change the others' noise), a
// constant bias, and a delay: the sensor reports at t what happened at
// t - delay_s (linear interpolation between samples, the first sample held
// before it), as an anti-alias filter's group delay or a late time stamp
// does.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/types.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/fields.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::vehicle {

struct Run;

// At most this many sensors in a set (the Kalman smoother keeps its
// matrices of that size on the stack).
inline constexpr int kMaxSensors = 32;

enum class SensorKind { kAccelerometer, kGyro, kAngularAccelerometer };
enum class SensorMount { kBody, kFrontAxle, kRearAxle };
// z: vertical (translational); pitch, roll: rotations.
enum class SensorAxis { kZ, kPitch, kRoll };

SensorKind ParseSensorKind(const std::string& text, std::string_view field);
std::string SensorKindText(SensorKind kind);
SensorMount ParseSensorMount(const std::string& text, std::string_view field);
std::string SensorMountText(SensorMount mount);
SensorAxis ParseSensorAxis(const std::string& text, std::string_view field);
std::string SensorAxisText(SensorAxis axis);

struct SensorSpec {
  std::string column;  // the run file's column
  SensorKind kind = SensorKind::kAccelerometer;
  SensorMount mount = SensorMount::kBody;
  SensorAxis axis = SensorAxis::kZ;  // accelerometer: z; gyro, angular: pitch | roll
  double x_m = 0;                    // body: forward of the sprung CG; axle: 0
  double y_m = 0;                    // left of the centre line (axle: of its centre)
  double noise_rms = 0;              // m/s^2, rad/s (gyro) or rad/s^2 (angular accelerometer)
  double bias = 0;                   // optional, same unit, added to every sample
  double delay_s = 0;                // optional, >= 0: reports at t what happened at t - delay_s
  // Where the table and its x_m, y_m keys are in the file (for messages);
  // not fields.
  InputLocation where, where_x, where_y;

  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo;
    constexpr unsigned kFile = io::kInFile;
    v(FieldInfo{.key = "column", .help = "the run file's column", .scope = kFile, .required = true},
      column);
    v.Text(FieldInfo{.key = "kind",
                     .help = "accelerometer | gyro | angular_accelerometer",
                     .scope = kFile,
                     .required = true},
           kind, ParseSensorKind, SensorKindText);
    v.Text(FieldInfo{.key = "mount",
                     .help = "body | front_axle | rear_axle",
                     .scope = kFile,
                     .required = true},
           mount, ParseSensorMount, SensorMountText);
    v.Text(FieldInfo{.key = "axis",
                     .help = "z (accelerometer) | pitch | roll",
                     .scope = kFile,
                     .required = true},
           axis, ParseSensorAxis, SensorAxisText);
    v(FieldInfo{.key = "x_m",
                .help = "forward of the sprung CG (body) or 0 (axle), m",
                .scope = kFile,
                .required = true},
      x_m);
    v(FieldInfo{.key = "y_m",
                .help = "left of the centre line (body) or of the axle centre, m",
                .scope = kFile,
                .required = true},
      y_m);
    v(FieldInfo{.key = "noise_rms",
                .help = "white noise RMS, m/s^2, rad/s (gyro) or rad/s^2",
                .scope = kFile,
                .required = true},
      noise_rms);
    v(
        FieldInfo{
            .key = "bias", .help = "constant bias, the sensor's unit (optional)", .scope = kFile},
        bias);
    v(FieldInfo{.key = "delay_s",
                .help = "the sensor reports at t what happened at t - delay_s (optional)",
                .scope = kFile},
      delay_s);
  }
};

// The speed the user has (optional [speed] table): written by simulate as
// the run's speed_m_per_s column, held between updates like a GPS receiver's
// (update_hz 0: every sample), with white noise; x_m written or not.
struct SpeedSensorSpec {
  double update_hz = 0;          // 0: every sample
  double noise_rms_m_per_s = 0;  // white, per update
  bool write_x_m = true;         // false: the run has no x_m (readers integrate the speed)
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo;
    v(FieldInfo{.key = "update_hz",
                .help = "speed updates per second (0: every sample)",
                .scope = io::kInFile},
      update_hz);
    v(FieldInfo{.key = "noise_rms_m_per_s",
                .help = "white noise on each speed update, m/s",
                .scope = io::kInFile},
      noise_rms_m_per_s);
    v(FieldInfo{.key = "write_x_m",
                .help = "write the x_m column (false: x from the speed)",
                .scope = io::kInFile},
      write_x_m);
  }
};

struct SensorSet {
  std::string name;
  std::string source;  // the file it was read from ("" for the built-in set)
  std::vector<SensorSpec> sensors;
  SpeedSensorSpec speed;

  std::vector<std::string> Columns() const;
  // Refuses a mount point outside `vehicle` (a body point beyond the axles or
  // the track, an axle point off the axle or beyond its track ends), naming
  // the file, line and key.
  void Validate(const VehicleParams& vehicle) const;
  // True when the set is the seven channels of the paper, in their order
  // (acc_fl..acc_roll at the wheel ends, the CG, pitch and roll).
  bool IsPaperSeven(const VehicleParams& vehicle) const;
  // What the set can tell apart (see docs/sensors.md).
  bool SeparatesLeftRight() const;
  bool HasWheelChannels() const;  // an accelerometer on each axle
};

// Reads a sensor file: top-level `name`, one [[sensor]] table per channel
// (every key required but bias and delay_s; unknown keys refused), an
// optional [speed] table. Refuses an unknown kind, mount or axis, a gyro or
// angular accelerometer with a translational axis or off the body, an
// accelerometer with a rotational axis, a duplicated column (file:line:key).
SensorSet ReadSensorToml(const std::string& path);
// The same from text in memory (`source` names it in messages).
SensorSet ParseSensorToml(const std::string& text, const std::string& source);
// The seven channels of the paper for `vehicle`, as a set.
SensorSet PaperSevenSensors(const VehicleParams& vehicle);
// The TOML text of a set (reads back to the same set).
std::string SensorSetToToml(const SensorSet& set);

// Each sensor's reading as a linear map of the ride model's outputs:
// reading = acc_row . (the seven channels, kAccChannels order) +
// rate_row . (pitch rate, roll rate).
struct SensorMap {
  Mat acc;   // [m x 7]
  Mat rate;  // [m x 2]
};
SensorMap MapSensors(const SensorSet& set, const VehicleParams& vehicle);

// The sensors' columns of a simulated run ([n x m], the set's order): the
// kinematics above from run.acc (noise-free, kAccChannels) and
// run.body_rate_rad_per_s, then delay, bias and noise (seeded from `seed`
// and each column's name).
Mat SensorReadings(const SensorSet& set, const VehicleParams& vehicle, const Run& run,
                   std::uint64_t seed);

// The speed column the user's speed sensor gives (held between updates,
// noisy, kept > 0), from the true speed.
Vec SensedSpeed(const SpeedSensorSpec& spec, const Vec& t_s, const Vec& speed_m_per_s,
                std::uint64_t seed);

// Writes a run with the set's columns: t_s, x_m (when run has it),
// speed_m_per_s, run.acc ([n x m], the set's columns in order), road_*.
void WriteSensorRunCsv(const std::string& path, const SensorSet& set, const Run& run,
                       const std::vector<std::string>& comments = {});

// How a run's speed and position were read.
struct RunSpeedInfo {
  bool x_from_speed = false;    // the run had no x_m: x = integral of speed
  bool speed_held = false;      // the speed column holds its value in steps (GPS-like)
  double speed_update_s = 0;    // median time between its changes when held
  std::string Comment() const;  // "" when neither
};

// What the readers do with a run's speed and position (ReadSensorRunCsv,
// and the study's GPS rows): a speed held in steps is interpolated between
// its updates; a run without x_m but with a speed gets x as its integral.
RunSpeedInfo PrepareSensedSpeed(Run* run);

// Reads a run with the set's columns: t_s (evenly spaced), every declared
// column (a missing one names the file, the header line and the column),
// optional x_m, speed_m_per_s (> 0) and road_*. run.acc is [n x m] in the
// set's order. A run without x_m but with a speed gets x as the integral of
// its speed (trapezoid, from 0). A speed held in steps (fewer changes than
// one per five rows) is interpolated linearly between its updates, since
// holding lags the true speed by half an update interval.
Run ReadSensorRunCsv(const std::string& path, const SensorSet& set, RunSpeedInfo* info = nullptr);
// The same on a table already read (its comments are the caller's).
Run SensorRunFromCsvTable(const io::CsvTable& table, const SensorSet& set,
                          RunSpeedInfo* info = nullptr);

}  // namespace roadprof::vehicle
