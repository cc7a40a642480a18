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

#include "roadprof/io/toml_file.h"
#include "roadprof/road/iso8608.h"

namespace roadprof::study {

struct RoadSpec {
  std::string name;          // unique, e.g. "road1"; a file name (io::IsSafeName)
  std::string iso_class;     // "A".."H"; the class's geometric-mean Gd(n0)
  double gd_n0_m3 = 0.0;     // > 0 overrides the class (m^3); 0: use the class
  double length_m = 1000.0;  // > wheelbase
  double spacing_m = 0.05;   // synthesis spacing
  double band_min_cycle_per_m = 0.1;
  double band_max_cycle_per_m = 1.0;
  std::uint64_t seed = 1;
  std::string role;  // "training" or "test" (Table 1), informative
  // Random (Rayleigh) amplitudes by default, as `roadprof road`; the paper's
  // study keeps fixed ones (road/iso8608.h) so that it stays reproducible.
  road::Amplitudes amplitudes = road::Amplitudes::kRandom;
};

struct Combination {
  int id = 0;                            // 1-based, as in Table 2
  std::vector<std::string> train_roads;  // names; two or more are separate sequences
  std::string test_road;                 // name; must not be among train_roads
  double paper_time_correlation = -1;    // Table 3, -1 if none
  double paper_psd_correlation = -1;
};

// The network and its trainer. roadprof's default differs from the paper's
// in its delays only: the paper's NARX (inputs 0:2, feedback 1:2) is
// trained open loop, and in closed loop -- the only honest way to use it on
// a vehicle that knows no true profile -- its feedback turns into a near
// double integrator and drifts (docs/nn.md). roadprof's default feeds back
// nothing and instead looks at the accelerations 0.1 s either side of the
// estimated instant (offline estimation can afford the look-ahead); the
// paper's own configuration is still trained and scored, as a variant.
struct NetworkSpec {
  std::vector<int> hidden = {6, 6};
  std::string input_delays = "-20:2:20";
  std::string feedback_delays = "none";
  std::string algorithm = "lm";  // lm | bfgs | scg
  int epochs = 1000;
  int max_fail = 6;
  int restarts = 1;
  std::uint64_t seed = 1;
  // After open-loop training, epochs of closed-loop retraining with dynamic
  // derivatives (MATLAB's closeloop + train; nn/narx_trainer.h); 0: none.
  int closed_loop_epochs = 0;
  double closed_loop_window_s = 5.0;  // closed-loop runs cut into windows this long
};

// Reads a [network]-like table into *n; keys left out keep *n's values;
// unknown keys and bad values name file:line:key.
void ReadNetwork(io::TomlSection& table, NetworkSpec* n);

// The paper's NARX (inputs 0:2, feedback 1:2, 6-6 tanh, LM) trained as
// MATLAB users train it: open loop, then the loop closed and retrained.
NetworkSpec PaperNetwork();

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
  std::vector<std::string> compare_algorithms = {"lm", "bfgs", "scg"};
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
  const RoadSpec& Road(const std::string& name) const;
};

// The synthesis options of a study road (two tracks).
road::SynthesisOptions ToSynthesisOptions(const RoadSpec& spec);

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
