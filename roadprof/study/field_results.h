#pragma once
// The field study's results (field_definition.h defines the study; the
// scores are described there): per test row and estimator, and the
// training of the one field model.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/calibrate/calibrate.h"
#include "roadprof/common/types.h"
#include "roadprof/nn/narx_trainer.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/study/field_definition.h"
#include "roadprof/train/trainer.h"

namespace roadprof::study {

struct FieldScore {
  double in_band_r = NAN;  // mean of the four wheels
  double psd_level_error_db = NAN;
  double iri_true_m_per_km = NAN, iri_estimate_m_per_km = NAN;  // means over segments
  double iri_error_pct = NAN;  // mean |est - true| / true per segment and track
  int segments = 0;
  double class_right_share = NAN;          // segments whose estimated class is the true one
  std::string true_class, estimate_class;  // of the whole scored run
};

struct FieldRowResult {
  FieldRow row;
  double speed_min_m_per_s = 0, speed_max_m_per_s = 0;
  double airborne_fraction = 0;  // of samples with any tyre force <= 0
  FieldScore network, kalman, null_baseline;
  std::string warning;  // the field model's out-of-range warning
  // For the figures: the left-front track in the target band on the grid.
  Vec x_m, truth_m, network_m, kalman_m;
  // Per segment (left then right track): true and estimated IRI.
  Vec iri_true, iri_network, iri_kalman;
};

struct FieldStudyResult {
  FieldStudyDefinition study;
  train::TrainSummary training;
  nn::NetworkHealth health;
  bool healthy = true;
  int train_samples = 0;
  double trained_speed_min = 0, trained_speed_max = 0;
  std::vector<FieldRowResult> rows;
  // What the sensor set estimates (score::EstimatedTracks), and so what is
  // scored: every wheel unless it says otherwise.
  score::EstimatedTracks estimated;
  double corpus_time_s = 0, train_time_s = 0, test_time_s = 0, total_time_s = 0;
  // With [calibration]: what the calibration found (the corpus and the
  // Kalman smoother then use its vehicle).
  std::optional<calibrate::CalibrationSummary> calibration;
};

}  // namespace roadprof::study
