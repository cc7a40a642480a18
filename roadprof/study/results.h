#pragma once
// What a study run produces, in memory: per combination the four wheels'
// scores, the training summary and the traces the figures need; the
// trainer comparison; timings. reproduce.h fills it, report.h writes it.
#include <cstdint>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/score/metrics.h"
#include "roadprof/study/definition.h"
#include "roadprof/train/trainer.h"

namespace roadprof::study {

struct CombinationResult {
  Combination combination;
  // Which Table 3 row this is: "default" (roadprof's network) or
  // "paper_narx" (the paper's, open loop then closed loop).
  std::string network = "default";
  std::string vehicle;        // the vehicle simulated (e.g. "jeep", "jeep_other_reading")
  std::string train_classes;  // e.g. "E, F"
  std::string test_class;     // e.g. "E"
  std::string algorithm;      // trainer used
  std::vector<score::WheelScore> wheels;  // fl, fr, rl, rr
  double mean_time_correlation = 0;
  double mean_psd_log_correlation = 0;
  double mean_psd_linear_correlation = 0;
  score::WheelScores scores;  // the same wheels with every mean (PSD level, IRI)
  // The null baseline: an independent road of the test road's class and
  // length (seed null_seed, used nowhere else) scored as if it were the
  // estimate. What a guess of the right class scores.
  score::WheelScores null_baseline;
  std::uint64_t null_seed = 0;
  train::TrainSummary training;
  train::TrainSummary closed_loop_training;  // epochs 0 if none
  double train_time_s = 0;
  double estimate_time_s = 0;
  double kalman_mean_nis = -1;  // the Kalman smoother's mean NIS (7 if consistent); -1: a network
  // Scored part of the test run (after the start-up transient), for figures.
  Vec x_m;               // [n] front-axle position
  Mat truth_m;           // [n x 4]
  Mat estimate_m;        // [n x 4]
  double spacing_m = 0;  // distance between samples
};

struct ComparisonRow {
  std::string label;  // e.g. "lm", or "paper's NARX (0:2 / 1:2)"
  std::string algorithm;
  std::string input_delays, feedback_delays;
  int combination = 0;
  double mean_time_correlation = 0;
  double left_front_time_correlation = 0;
  double mean_psd_log_correlation = 0;
  // Open loop, true past profiles fed back: a diagnostic a vehicle cannot
  // run (it knows no true profile); -1 when not computed.
  double open_loop_mean_time_correlation = -1;
  train::TrainSummary training;
};

// What the vehicle met on each road (explains where estimation is hard: a
// wheel in the air tells nothing about the road under it).
struct RoadRunSummary {
  std::string name;
  double rms_left_m = 0, rms_right_m = 0;  // profile RMS
  double airborne_fraction = 0;       // of tyre-samples with zero force (lift-off), all 4 tyres
  double max_wheel_acc_m_per_s2 = 0;  // largest |wheel acceleration|
};

struct StudyResult {
  StudyDefinition study;
  std::vector<RoadRunSummary> roads;
  std::vector<CombinationResult> combinations;  // roadprof's default network
  // The paper's network trained the MATLAB way, per combination (empty if
  // study.paper_network_rows is off).
  std::vector<CombinationResult> paper_network;
  // Table 3 by the Kalman smoother (empty when study.kalman_rows is off).
  std::vector<CombinationResult> kalman;
  // Vehicle sensitivity: one combination with the other vehicle reading
  // (empty if none; sensitivity_note says why).
  std::vector<CombinationResult> sensitivity;
  std::string sensitivity_note;
  std::vector<RoadRunSummary> sensitivity_roads;
  std::vector<ComparisonRow> comparison;
  std::string vehicle_description;  // one line: what vehicle was simulated
  double roads_time_s = 0, simulate_time_s = 0, total_time_s = 0;
};

}  // namespace roadprof::study
