#pragma once
// Scores of an estimated road profile against the true one (DESIGN.md,
// "Scores"; the paper's Table 3):
//
// - time-domain Pearson correlation r = sum(dx dy) / sqrt(sum dx^2 sum dy^2)
//   (the paper's Eq. 6 puts the product inside one square root: a typo);
// - correlation of the two Welch PSDs over the band, both of log10 PSD
//   ("psd_log_correlation": what a log-log plot shows, every decade
//   counting alike) and of the linear PSD ("psd_linear_correlation":
//   dominated by the longest waves, the larger number);
// - RMS error and relative RMS error (RMS error / standard deviation of the
//   truth);
// - the ISO 8608 class and Gd(n0) fitted (w = 2) to truth and estimate;
// - the PSD level error: |10 log10(G_est / G_true)| in dB per third-octave
//   band (centres 10^(k/10) cycle/m inside the band, edges at 10^(+-1/20)
//   times the centre, clipped to the band; G the mean Welch density over
//   the band's bins), its mean and maximum over the bands. The PSD
//   correlations are blind to a level error (the truth at half amplitude
//   correlates 1.000); this is not;
// - IRI (ASTM E1926, road/iri.h) per 100 m segment of truth and estimate:
//   the mean absolute error in % of the true IRI, and both means. IRI
//   weights wavelengths of about 1.2-30 m; a profile limited to 0.1-1
//   cycle/m (1-10 m) holds only part of them, so this IRI is that of the
//   band-limited profile, not the road's.
//
// Profiles are sampled evenly in distance (spacing = speed / rate for a run),
// so PSDs are spatial: cycle/m and m^3.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/road/classify.h"
#include "roadprof/signal/welch.h"

namespace roadprof::score {

struct ScoreOptions {
  double band_min_cycle_per_m = 0.1;  // PSD correlation and class-fit band
  double band_max_cycle_per_m = 1.0;
  // Welch segment length in samples; 0 picks the largest power of two that
  // is at most a quarter of the record and at most 1024.
  int segment_length = 0;
  double iri_segment_m = 100.0;  // IRI segment length, > 0
  void Validate() const;
};

struct WheelScore {
  std::string wheel;                    // "fl", "fr", "rl", "rr"
  int samples = 0;                      // samples scored
  double time_correlation = 0.0;        // Pearson, estimate vs truth
  double psd_log_correlation = 0.0;     // Pearson of log10 PSDs over the band
  double psd_linear_correlation = 0.0;  // Pearson of linear PSDs over the band
  double rms_error_m = 0.0;
  double relative_rms_error = 0.0;  // rms_error / standard deviation of the truth
  road::ClassFit truth_fit;         // Gd(n0), class of the truth
  road::ClassFit estimate_fit;      // Gd(n0), class of the estimate
  // PSD level error over third-octave bands in the band, dB (see above).
  int psd_level_bands = 0;
  double psd_level_error_mean_db = 0.0;
  double psd_level_error_max_db = 0.0;
  // IRI per segment (m/km); iri_segments = 0 and NaN values when the
  // record holds no whole segment.
  int iri_segments = 0;
  double iri_true_m_per_km = NAN;       // mean over the segments
  double iri_estimate_m_per_km = NAN;   // mean over the segments
  double iri_mean_abs_error_pct = NAN;  // mean of |est - true| / true * 100
};

// Scores one profile. truth and estimate have the same size and spacing.
WheelScore ScoreProfile(const Vec& truth_m, const Vec& estimate_m, double spacing_m,
                        const ScoreOptions& options, const std::string& wheel = "");

// The four wheels (columns in kRoadChannels order) of one record, after
// dropping the first skip_m metres (the start-up transient). x_m is the
// front axle's position per row, evenly spaced.
struct WheelScores {
  std::vector<WheelScore> wheels;  // fl, fr, rl, rr (those scored)
  double mean_time_correlation = 0;
  double mean_psd_log_correlation = 0;
  double mean_psd_linear_correlation = 0;
  double mean_psd_level_error_mean_db = 0;
  double mean_psd_level_error_max_db = 0;  // mean over wheels of each wheel's max
  double mean_iri_mean_abs_error_pct = NAN;
  double mean_iri_true_m_per_km = NAN, mean_iri_estimate_m_per_km = NAN;
  Eigen::Index first = 0;  // first scored row
  double spacing_m = 0;
};
// `wheels`: the columns scored (an estimate of fewer tracks: ScoredTracks,
// estimate_file.h), in that order in WheelScores::wheels and in its means.
WheelScores ScoreWheels(const Mat& truth_m, const Mat& estimate_m, const Vec& x_m, double skip_m,
                        const ScoreOptions& options, const std::vector<int>& wheels = {0, 1, 2, 3});

// The means over the wheels of the per-wheel scores (fills the mean_* of
// `scores` from scores.wheels).
void FillMeans(WheelScores* scores);

// The scores of one wheel as a JSON object (table3.json, evaluate --json);
// scores not computed (NaN) are null.
nlohmann::json ToJson(const WheelScore& score);
// The means over the wheels (the mean_* of `scores`) as a JSON object
// (table3.json, evaluate --json); NaN IRI means are null.
nlohmann::json MeansToJson(const WheelScores& scores);

// The Welch options ScoreProfile uses for a record of n samples.
signal::WelchOptions ScoreWelchOptions(int n, const ScoreOptions& options);

}  // namespace roadprof::score
