#pragma once
// The field study: one speed-aware model (field/field_model.h)
// trained on a corpus of roads, speeds and sensor noise levels, then tested
// on roads it never saw -- other speeds, a changing speed, a vehicle loaded
// differently from the one it was trained on, the measured profile
// data/profile_1.txt -- beside the Kalman smoother on the same runs and a
// null baseline.
//
// Corpus (training). Run i of `corpus.runs`: class classes[i % nc]; sensor
// noise noise_rms[(i / nc) % nn]; every `varying_every`-th run drives a
// speed profile that changes within the run (three knots drawn uniformly in
// [speed_min, speed_max], linear between), the others constant speeds
// spread evenly over [speed_min, speed_max], both ends included (a model
// must not extrapolate at the range's ends); the road is broadband (0.01-10 cycle/m, random
// amplitudes), seed corpus.seed + i. Test roads take seeds from test.seed on; Validate() refuses
// overlapping seed ranges, so no test road is a training road.
//
// Scores per test row and estimator, in distance (0.1 m grid, `skip_m`
// dropped at each end): the in-band r (truth and estimate band-passed to
// the target band, zero phase, mean of the four wheels); the PSD level
// error (dB, third-octave bands in the target band); IRI per segment
// (segment_m, at round chainages) of the estimate against the TRUE road's
// IRI (unfiltered), mean |error| in %; the ISO class per segment (fitted
// in 0.1-1 cycle/m), share right. The null baseline: an independent
// synthetic road of the truth's fitted class, scored by the same IRI
// comparison (what "the right class" alone is worth).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/field/field_model.h"
#include "roadprof/study/definition.h"
#include "roadprof/vehicle/variant.h"

namespace roadprof::study {

// The field network's defaults are the field module's (also those of
// `roadprof train --kind field`).
using field::FieldNetwork;

// The field study's files have always written numbers with 17 significant
// digits (kDigits), its network table excepted (nn's shortest form).
inline constexpr int kFieldStudyDigits = 17;

// A speed profile's knots as text, "8,25,12" (m/s): as strings, since TOML
// arrays of arrays read poorly in messages.
std::vector<double> ParseKnots(std::string_view text, std::string_view field);
std::string KnotsText(const std::vector<double>& knots);

struct CorpusSpec {
  std::vector<std::string> classes = {"B", "C", "D", "E"};
  double speed_min_m_per_s = 8, speed_max_m_per_s = 30;
  int varying_every = 4;  // every 4th run changes speed within the run; 0: none
  std::vector<double> noise_rms_m_per_s2 = {0.1, 0.5, 2.0};
  int runs = 24;
  double length_m = 500;
  std::uint64_t seed = 1000;

  // The [corpus] keys.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    constexpr int d = kFieldStudyDigits;
    v(FieldInfo{.key = "classes", .help = "ISO classes", .scope = kInFile}, classes);
    v(FieldInfo{.key = "speed_min_m_per_s", .help = "m/s", .scope = kInFile, .digits = d},
      speed_min_m_per_s);
    v(FieldInfo{.key = "speed_max_m_per_s", .help = "m/s", .scope = kInFile, .digits = d},
      speed_max_m_per_s);
    v(FieldInfo{.key = "varying_every", .help = "runs", .scope = kInFile, .min = 0}, varying_every);
    v(FieldInfo{.key = "noise_rms_m_per_s2",
                .help = "sensor noise levels, m/s^2",
                .scope = kInFile,
                .range = kNoiseRmsRange,
                .digits = d},
      noise_rms_m_per_s2);
    v(FieldInfo{.key = "runs", .help = "runs", .scope = kInFile, .min = 2, .max = 10000}, runs);
    v(FieldInfo{.key = "length_m", .help = "m", .scope = kInFile, .digits = d}, length_m);
    v(FieldInfo{.key = "seed", .help = "first road seed", .scope = kInFile}, seed);
  }
};

struct MeasuredRoadSpec {
  std::string file = "data/profile_1.txt";  // two-column text x z (m); relative: to the study file
  double speed_m_per_s = 20;
  double right_shift_m = 137;  // the right track = the left one this far ahead

  // The [[test.measured]] keys.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    constexpr int d = kFieldStudyDigits;
    v(FieldInfo{.key = "file", .help = "profile file", .scope = kInFile, .required = true}, file);
    v(FieldInfo{.key = "speed_m_per_s", .help = "m/s", .scope = kInFile, .digits = d},
      speed_m_per_s);
    v(FieldInfo{.key = "right_shift_m", .help = "m", .scope = kInFile, .digits = d}, right_shift_m);
  }
};

struct FieldTestSpec {
  std::vector<std::string> classes = {"B", "C", "D", "E"};
  std::vector<double> speeds_m_per_s = {8, 15, 22, 30};
  // Speed profiles: knot speeds (m/s) spread evenly over the run, linear between.
  std::vector<std::vector<double>> speed_profiles = {{8, 25, 12}};
  double noise_rms_m_per_s2 = 0.1;  // on every row but the noise rows
  // Rows on class C at 20 m/s: these noise levels, and these payloads (a
  // fraction of the sprung mass, at its centre of gravity; the estimators
  // keep the nominal vehicle: a mis-known load).
  std::vector<double> noise_rows_m_per_s2 = {0.1, 0.5, 2.0};
  std::vector<double> payload_fractions = {-0.15, 0.15};
  std::vector<MeasuredRoadSpec> measured = {MeasuredRoadSpec{}};
  double length_m = 500;
  std::uint64_t seed = 5000;
  // Rows with the speed a GPS receiver gives: updated at gps_update_hz and
  // held, each update with white noise gps_noise_rms_m_per_s, and no x_m
  // (the estimators integrate the speed; scores use the true positions):
  // class C at 20 m/s and at the first speed profile. 0: no such rows.
  double gps_update_hz = 0;
  double gps_noise_rms_m_per_s = 0.1;

  // The [test] keys.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    constexpr int d = kFieldStudyDigits;
    v(FieldInfo{.key = "classes", .help = "ISO classes", .scope = kInFile}, classes);
    v(FieldInfo{.key = "speeds_m_per_s", .help = "m/s", .scope = kInFile, .digits = d},
      speeds_m_per_s);
    v.TextList(FieldInfo{.key = "speed_profiles", .help = "knots, m/s", .scope = kInFile},
               speed_profiles, ParseKnots, KnotsText);
    v(FieldInfo{.key = "noise_rms_m_per_s2",
                .help = "m/s^2",
                .scope = kInFile,
                .range = kNoiseRmsRange,
                .digits = d},
      noise_rms_m_per_s2);
    v(FieldInfo{.key = "noise_rows_m_per_s2",
                .help = "m/s^2",
                .scope = kInFile,
                .range = kNoiseRmsRange,
                .digits = d},
      noise_rows_m_per_s2);
    v(FieldInfo{.key = "payload_fractions",
                .help = "of the sprung mass",
                .scope = kInFile,
                .digits = d},
      payload_fractions);
    v(FieldInfo{.key = "length_m", .help = "m", .scope = kInFile, .digits = d}, length_m);
    v(FieldInfo{.key = "seed", .help = "first road seed", .scope = kInFile}, seed);
    v(FieldInfo{.key = "gps_update_hz",
                .help = "Hz, 0: no GPS rows",
                .scope = kInFile,
                .omit_empty = true,
                .digits = d},
      gps_update_hz);
    // Written only with GPS rows (FieldStudyToToml skips it otherwise).
    v(FieldInfo{.key = "gps_noise_rms_m_per_s", .help = "m/s", .scope = kInFile, .digits = d},
      gps_noise_rms_m_per_s);
    v.TableArray(FieldInfo{.key = "measured", .help = "measured roads", .scope = kInFile},
                 measured);
  }
};

// A calibration before everything else ([calibration], written only when
// enabled): the truth vehicle driven once over a reference road of its own
// (a broadband road of `iso_class`, `length_m` long, seed `seed`, at one
// speed, with the base sensor noise), the vehicle file calibrated to that
// run (calibrate/calibrate.h, the parameters `free`), and the calibrated
// vehicle used wherever the vehicle file was: the corpus (so the network is
// trained for it) and the Kalman smoother. The truth's test runs stay as
// they are. Off: the study is what it was, byte for byte.
struct CalibrationRunSpec {
  bool enabled = false;
  std::string iso_class = "C";
  double length_m = 500;
  double speed_m_per_s = 15;
  double noise_rms_m_per_s2 = 0.1;
  std::uint64_t seed = 9000;
  std::string free = "default";

  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    constexpr int d = kFieldStudyDigits;
    v(FieldInfo{.key = "enabled", .help = "calibrate first", .scope = kInFile}, enabled);
    v(FieldInfo{.key = "class", .help = "ISO class of the reference", .scope = kInFile}, iso_class);
    v(FieldInfo{.key = "length_m", .help = "m", .scope = kInFile, .digits = d}, length_m);
    v(FieldInfo{.key = "speed_m_per_s", .help = "m/s", .scope = kInFile, .digits = d},
      speed_m_per_s);
    v(FieldInfo{.key = "noise_rms_m_per_s2",
                .help = "m/s^2",
                .scope = kInFile,
                .range = kNoiseRmsRange,
                .digits = d},
      noise_rms_m_per_s2);
    v(FieldInfo{.key = "seed", .help = "the reference road's seed", .scope = kInFile}, seed);
    v(FieldInfo{.key = "free", .help = "parameters (calibrate --free)", .scope = kInFile}, free);
  }
};

struct FieldStudyDefinition {
  std::string name = "field";
  std::string source_dir;    // folder of the study file (relative paths), empty: cwd
  std::string vehicle_file;  // empty: the built-in jeep
  // The sensors of every run (vehicle/sensors.h); relative: to the study
  // file; empty: the seven channels. With a set, a noise level L (corpus
  // and test rows) scales each sensor's own noise_rms by L / 0.1 m/s^2, so
  // the test rows' base level 0.1 is the file's noise.
  std::string sensors_file;
  // The vehicle the TEST runs are simulated with: the vehicle file changed
  // as real vehicles differ from their files (payload, tyres, dampers, tyre
  // contact length). The corpus and both estimators keep the vehicle file.
  vehicle::Variant truth_variant;
  double truth_contact_length_m = 0;  // > 0: the truth's tyres envelop over this length
  CalibrationRunSpec calibration;
  double rate_hz = 200;
  field::TargetBand band;
  CorpusSpec corpus;
  NetworkSpec network = FieldNetwork();
  double skip_m = 40;
  double iri_segment_m = 100;
  bool kalman_rows = true;
  double kalman_noise_floor_m_per_s2 = 1.0;  // model-error floor, added in quadrature
  FieldTestSpec test;
  void Validate() const;

  // The keys of a field study file (but its `kind = "field"`), in the
  // order FieldStudyToToml writes them.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    constexpr int d = kFieldStudyDigits;
    v(FieldInfo{.key = "name", .help = "study name", .scope = kInFile}, name);
    v(FieldInfo{.key = "vehicle_file", .help = "vehicle TOML", .scope = kInFile}, vehicle_file);
    v(FieldInfo{.key = "sensors_file",
                .help = "sensor TOML, relative to the study file",
                .scope = kInFile,
                .omit_empty = true},
      sensors_file);
    v(FieldInfo{.key = "rate_hz", .help = "Hz", .scope = kInFile, .digits = d}, rate_hz);
    v(FieldInfo{.key = "skip_m", .help = "m", .scope = kInFile, .digits = d}, skip_m);
    v(FieldInfo{.key = "iri_segment_m", .help = "m", .scope = kInFile, .digits = d}, iri_segment_m);
    v.Table(
        FieldInfo{.key = "target_band", .help = "the model's band", .scope = kInFile},
        io::FieldGroup{[this](auto& w) {
          w(FieldInfo{.key = "spacing_m", .help = "m", .scope = kInFile, .digits = d},
            band.spacing_m);
          w(
              FieldInfo{
                  .key = "band_min_cycle_per_m", .help = "cycle/m", .scope = kInFile, .digits = d},
              band.band_min_cycle_per_m);
          w(
              FieldInfo{
                  .key = "band_max_cycle_per_m", .help = "cycle/m", .scope = kInFile, .digits = d},
              band.band_max_cycle_per_m);
        }});
    v.Table(FieldInfo{.key = "corpus", .help = "training runs", .scope = kInFile}, corpus);
    v.Table(FieldInfo{.key = "network", .help = "the field network", .scope = kInFile}, network);
    v.Table(
        FieldInfo{.key = "kalman", .help = "the Kalman rows", .scope = kInFile},
        io::FieldGroup{[this](auto& w) {
          w(FieldInfo{.key = "enabled", .help = "its rows", .scope = kInFile}, kalman_rows);
          w(
              FieldInfo{
                  .key = "noise_floor_m_per_s2", .help = "m/s^2", .scope = kInFile, .digits = d},
              kalman_noise_floor_m_per_s2);
        }});
    v.Table(FieldInfo{.key = "test", .help = "test rows", .scope = kInFile}, test);
    // Written only when the truth differs from the vehicle file
    // (FieldStudyToToml skips it otherwise).
    v.Table(FieldInfo{.key = "truth_vehicle", .help = "the test runs' vehicle", .scope = kInFile},
            io::FieldGroup{[this](auto& w) {
              truth_variant.VisitFields(w);
              w(FieldInfo{.key = "contact_length_m",
                          .help = "m",
                          .scope = kInFile,
                          .range = kContactLengthRange,
                          .digits = d},
                truth_contact_length_m);
            }});
    // Written only when enabled (FieldStudyToToml skips it otherwise).
    v.Table(FieldInfo{.key = "calibration",
                      .help = "calibrate the vehicle file to the truth first",
                      .scope = kInFile},
            calibration);
  }
};

FieldStudyDefinition DefaultFieldStudy();
// Fewer and shorter roads, fewer epochs: for tests and smoke runs.
FieldStudyDefinition QuickFieldStudy();
// True when the TOML file's top-level `kind` is "field" (peeks; false on any error).
bool IsFieldStudyFile(const std::string& path);
FieldStudyDefinition ReadFieldStudyToml(const std::string& path);
std::string FieldStudyToToml(const FieldStudyDefinition& study);

// One test row, expanded from FieldTestSpec.
struct FieldRow {
  std::string label;      // e.g. "C 15 m/s", "payload +15 %", "measured profile_1"
  std::string group;      // "speed", "speed profile", "noise", "payload", "measured"
  std::string iso_class;  // empty for a measured road
  std::vector<double> speed_knots_m_per_s;  // one value: constant
  double noise_rms_m_per_s2 = 0;
  double payload_fraction = 0;
  std::string measured_file;
  double right_shift_m = 0;
  std::uint64_t seed = 0;
  double gps_update_hz = 0;  // > 0: the estimators get a GPS-like speed and no x_m
  double gps_noise_rms_m_per_s = 0;
};
std::vector<FieldRow> ExpandTests(const FieldStudyDefinition& study);

}  // namespace roadprof::study
