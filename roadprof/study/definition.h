#pragma once
// A study: the roads, the vehicle and speed, the network and its trainer,
// and the train/test combinations to score. The built-in default is the
// paper's (Yousefzadeh et al. 2010, Tables 1 and 2): four 1000 m ISO 8608
// roads in the band 0.1-1 cycle/m (E and F for training, E and F for
// testing, distinct seeds), the jeep at 30 m/s, and five combinations.
// Studies are TOML files (DESIGN.md, "Files"); see data/studies/paper.toml.
#include <cstdint>
#include <string>
#include <vector>

#include "roadprof/common/quantities.h"
#include "roadprof/io/fields.h"
#include "roadprof/io/toml_file.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/road/iso8608.h"

namespace roadprof::study {

// The synthesis of a study road by default: roadprof's synthesis with the
// paper's band 0.1-1 cycle/m and no class (a road gives "class" or
// "gd_n0_m3").
road::SynthesisOptions StudyRoadSynthesis();

struct RoadSpec {
  std::string name;  // unique, e.g. "road1"; a file name (io::IsSafeName)
  // Two tracks. Random (Rayleigh) amplitudes by default, as `roadprof road`;
  // the paper's study keeps fixed ones (road/iso8608.h) so that it stays
  // reproducible.
  road::SynthesisOptions synthesis = StudyRoadSynthesis();
  std::string role;  // "training" or "test" (Table 1), informative

  // The [[roads]] keys, in the order study files write them: the name,
  // the synthesis's own file keys (road/iso8608.h), the role.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    v(FieldInfo{.key = "name", .help = "unique road name", .scope = kInFile, .required = true},
      name);
    v.Table(FieldInfo{.key = "", .help = "synthesis", .scope = kInFile}, synthesis);
    v(FieldInfo{.key = "role",
                .help = "training or test (Table 1)",
                .scope = kInFile,
                .omit_empty = true},
      role);
  }
};

struct Combination {
  int id = 0;                            // 1-based, as in Table 2
  std::vector<std::string> train_roads;  // names; two or more are separate sequences
  std::string test_road;                 // name; must not be among train_roads
  double paper_time_correlation = -1;    // Table 3, -1 if none
  double paper_psd_correlation = -1;

  // The [[combinations]] keys; an id left out is the combination's place
  // in the file (ReadStudyToml).
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    v(FieldInfo{.key = "id", .help = "1-based, as in Table 2", .scope = kInFile, .min = 1}, id);
    v(FieldInfo{.key = "train", .help = "training road names", .scope = kInFile}, train_roads);
    v(FieldInfo{.key = "test", .help = "test road name", .scope = kInFile, .required = true},
      test_road);
    v(FieldInfo{.key = "paper_time_correlation",
                .help = "Table 3's r in time (-1: none)",
                .scope = kInFile,
                .range = kCorrelationRange,
                .omit_negative = true},
      paper_time_correlation);
    v(FieldInfo{.key = "paper_psd_correlation",
                .help = "Table 3's r of the PSDs (-1: none)",
                .scope = kInFile,
                .range = kCorrelationRange,
                .omit_negative = true},
      paper_psd_correlation);
  }
};

// The network and its trainer: nn::NarxOptions, the one owner of its
// settings and defaults; a study file's [network] table holds the fields of
// its io::kInFile scope. roadprof's default differs from the paper's in its
// delays only: the paper's NARX (inputs 0:2, feedback 1:2) is trained open
// loop, and in closed loop -- the only honest way to use it on a vehicle
// that knows no true profile -- its feedback turns into a near double
// integrator and drifts (docs/nn.md). roadprof's default feeds back nothing
// and instead looks at the accelerations 0.1 s either side of the estimated
// instant (offline estimation can afford the look-ahead); the paper's own
// configuration is still trained and scored, as a variant. The study sets
// skip_s (from skip_m) when it trains.
using NetworkSpec = nn::NarxOptions;

// Reads a [network]-like table into *n; keys left out keep *n's values;
// unknown keys and bad values name file:line:key.
void ReadNetwork(io::TomlSection& table, NetworkSpec* n);

// The paper's NARX (inputs 0:2, feedback 1:2, 6-6 tanh, LM) trained as
// MATLAB users train it: open loop, then the loop closed and retrained.
NetworkSpec PaperNetwork();

// The trainer options of a network spec (skip_s: start-up dropped per
// sequence), validated.
nn::NarxOptions ToNarxOptions(const NetworkSpec& net, double skip_s);

struct StudyDefinition {
  std::string name = "paper";
  std::vector<RoadSpec> roads;
  std::string vehicle_file;  // empty: the built-in jeep
  double speed_m_per_s = 30.0;
  double rate_hz = 200.0;
  double noise_rms_m_per_s2 = 0.0;  // sensor noise on the accelerations
  std::uint64_t noise_seed = 7;
  double skip_m = 37.7;  // start-up transient dropped (the paper keeps ~960 m of 997.7 m)
  NetworkSpec network;
  std::vector<Combination> combinations;
  // Trainers compared on one combination, as the paper did (LM, BFGS, SCG).
  std::vector<train::Trainer> compare_algorithms = {train::Trainer::kLm, train::Trainer::kBfgs,
                                                    train::Trainer::kScg};
  int compare_combination = 1;  // 0: no comparison
  // Also train the paper's exact network (inputs 0:2, feedback 1:2) on that
  // combination and score it in closed loop (and, as a labelled diagnostic,
  // in open loop with the true profiles fed back).
  bool compare_paper_network = true;
  // Table 3 also for the paper's network trained the MATLAB way (open loop,
  // then closed loop): its own rows, network "paper_narx", beside roadprof's
  // default ("default").
  bool paper_network_rows = true;
  NetworkSpec paper_network = PaperNetwork();
  // Sensitivity to the vehicle model: combination `sensitivity_combination`
  // simulated (training and test runs) with this vehicle file instead and
  // scored the same way; skipped with a note when the file does not exist.
  // Empty: no sensitivity row.
  std::string sensitivity_vehicle_file;
  int sensitivity_combination = 1;
  // Table 3 also for the model-based Kalman filter + RTS smoother
  // (kalman/road_smoother.h): network "kalman", no training; its road prior
  // is the training roads' roughness (the geometric mean of their Gd(n0)),
  // as a network learns from them, never the test road's.
  bool kalman_rows = true;
  double kalman_noise_rms_m_per_s2 = 1.0;  // its measurement noise (and model-error) floor
  // Throws InputError naming the field (and the source, when from a file).
  void Validate() const;

  // The keys of a study file, in the order StudyToToml writes them.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile;
    v(FieldInfo{.key = "name", .help = "study name (reports, CSV comments)", .scope = kInFile},
      name);
    v(FieldInfo{.key = "vehicle_file",
                .help = "vehicle TOML (left out: the built-in jeep)",
                .scope = kInFile,
                .omit_empty = true},
      vehicle_file);
    v(FieldInfo{.key = "speed_m_per_s", .help = "m/s", .scope = kInFile, .range = kSpeedRange},
      speed_m_per_s);
    v(FieldInfo{.key = "rate_hz", .help = "Hz", .scope = kInFile, .range = kSampleRateRange},
      rate_hz);
    v(FieldInfo{.key = "noise_rms_m_per_s2",
                .help = "sensor noise on the accelerations, m/s^2",
                .scope = kInFile,
                .range = kNoiseRmsRange},
      noise_rms_m_per_s2);
    v(FieldInfo{.key = "noise_seed", .help = "seed of the sensor noise", .scope = kInFile},
      noise_seed);
    v(FieldInfo{.key = "skip_m",
                .help = "start-up transient dropped, m",
                .scope = kInFile,
                .range = kRoadLengthRangeWithZero},
      skip_m);
    v.TableArray(FieldInfo{.key = "roads", .help = "Table 1", .scope = kInFile}, roads);
    v.Table(FieldInfo{.key = "network", .help = "roadprof's network", .scope = kInFile}, network);
    v.Table(FieldInfo{.key = "paper_network", .help = "the paper's network", .scope = kInFile},
            io::FieldGroup{[this](auto& w) {
              w(FieldInfo{.key = "enabled", .help = "its Table 3 rows", .scope = kInFile},
                paper_network_rows);
              paper_network.VisitFields(w);
            }});
    v.Table(FieldInfo{.key = "kalman", .help = "the Kalman rows", .scope = kInFile},
            io::FieldGroup{[this](auto& w) {
              w(FieldInfo{.key = "enabled", .help = "its Table 3 rows", .scope = kInFile},
                kalman_rows);
              w(FieldInfo{.key = "noise_rms_m_per_s2",
                          .help = "its measurement noise floor, m/s^2",
                          .scope = kInFile,
                          .range = kNoiseRmsRange},
                kalman_noise_rms_m_per_s2);
            }});
    v.TableArray(FieldInfo{.key = "combinations", .help = "Table 2", .scope = kInFile},
                 combinations);
    v.Table(
        FieldInfo{.key = "compare", .help = "trainers compared", .scope = kInFile},
        io::FieldGroup{[this](auto& w) {
          w.TextList(FieldInfo{.key = "algorithms", .help = "lm, bfgs, scg", .scope = kInFile},
                     compare_algorithms, train::ParseTrainer,
                     [](train::Trainer t) { return std::string(train::TrainerName(t)); });
          w(FieldInfo{.key = "combination",
                      .help = "its combination (0: none)",
                      .scope = kInFile,
                      .min = 0},
            compare_combination);
          w(FieldInfo{.key = "paper_network", .help = "also the paper's network", .scope = kInFile},
            compare_paper_network);
        }});
    // Written only with a vehicle file (its first field).
    v.Table(
        FieldInfo{
            .key = "sensitivity", .help = "another vehicle", .scope = kInFile, .omit_empty = true},
        io::FieldGroup{[this](auto& w) {
          w(FieldInfo{.key = "vehicle_file",
                      .help = "vehicle TOML",
                      .scope = kInFile,
                      .omit_empty = true},
            sensitivity_vehicle_file);
          w(FieldInfo{.key = "combination", .help = "its combination", .scope = kInFile},
            sensitivity_combination);
        }});
  }
  const RoadSpec& Road(const std::string& name) const;

 private:
  // The steps of Validate.
  void ValidateRoads() const;
  void ValidateRun() const;
  void ValidateNetworks() const;
  void ValidateCombinations() const;
  void ValidateComparisons() const;
};

// The paper's study (Tables 1 and 2) with roadprof's defaults.
StudyDefinition PaperStudy();
// A shortened study for tests and smoke runs: shorter roads, fewer epochs,
// two combinations, no trainer comparison beyond LM and SCG.
StudyDefinition QuickStudy();
// Reads a study TOML file; unknown keys and bad values name file:line:key.
StudyDefinition ReadStudyToml(const std::string& path);
// The TOML text of a definition (written beside the results, for the record).
std::string StudyToToml(const StudyDefinition& study);

}  // namespace roadprof::study
