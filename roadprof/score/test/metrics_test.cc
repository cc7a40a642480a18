#include "roadprof/score/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/road/iso8608.h"

namespace roadprof::score {
namespace {

road::RoadProfile ClassE(std::uint64_t seed) {
  road::SynthesisOptions o;
  o.road_class = 'E';
  o.length_m = 1000;
  o.spacing_m = 0.15;
  o.n_min_cpm = 0.1;
  o.n_max_cpm = 1.0;
  o.seed = seed;
  return road::SynthesizeRoad(o);
}

TEST(ScoreProfileTest, PerfectEstimateScoresOne) {
  const auto r = ClassE(1);
  const WheelScore s = ScoreProfile(r.left_m, r.left_m, r.spacing_m, ScoreOptions{}, "fl");
  EXPECT_NEAR(s.time_correlation, 1.0, 1e-12);
  EXPECT_NEAR(s.psd_log_correlation, 1.0, 1e-12);
  EXPECT_NEAR(s.psd_linear_correlation, 1.0, 1e-12);
  EXPECT_NEAR(s.rms_error_m, 0.0, 1e-15);
  EXPECT_EQ(s.truth_fit.road_class, 'E');
  EXPECT_EQ(s.estimate_fit.road_class, 'E');
}

TEST(ScoreProfileTest, ScaledEstimateKeepsCorrelationButNotClassOrRms) {
  const auto r = ClassE(2);
  const Vec est = 2.0 * r.left_m;  // 4x the PSD: one ISO class up
  const WheelScore s = ScoreProfile(r.left_m, est, r.spacing_m, ScoreOptions{});
  EXPECT_NEAR(s.time_correlation, 1.0, 1e-12);
  EXPECT_NEAR(s.psd_log_correlation, 1.0, 1e-12);
  // RMS error / standard deviation of the truth (its mean is ~0, not exactly).
  EXPECT_NEAR(s.relative_rms_error, 1.0, 1e-6);
  EXPECT_NEAR(s.estimate_fit.gd_n0_m3 / s.truth_fit.gd_n0_m3, 4.0, 1e-9);
  EXPECT_EQ(s.estimate_fit.road_class, 'F');
}

TEST(ScoreProfileTest, UnrelatedRoadCorrelatesInPsdNotInTime) {
  const auto a = ClassE(3), b = ClassE(4);
  const WheelScore s = ScoreProfile(a.left_m, b.left_m, a.spacing_m, ScoreOptions{});
  EXPECT_LT(std::abs(s.time_correlation), 0.1);
  // Same class, same spectrum shape: the PSD correlation is high even though
  // the profile is wrong. This is why the time-domain score is the headline.
  EXPECT_GT(s.psd_log_correlation, 0.8);
}

TEST(ScoreProfileTest, RefusesMismatchedSizes) {
  const auto a = ClassE(5);
  EXPECT_THROW(ScoreProfile(a.left_m, a.left_m.head(100), a.spacing_m, ScoreOptions{}), InputError);
}

// The PSD level error sees what the PSD correlations cannot: the truth at
// half amplitude correlates 1.000 but is 6.02 dB low in every band.
TEST(ScoreProfileTest, LevelErrorAndIriSeeAnEstimateAtHalfAmplitude) {
  const auto r = ClassE(6);
  const WheelScore s = ScoreProfile(r.left_m, 0.5 * r.left_m, r.spacing_m, ScoreOptions{});
  EXPECT_NEAR(s.psd_log_correlation, 1.0, 1e-12);
  EXPECT_EQ(s.psd_level_bands, 11);  // 0.1, 0.125, ..., 0.8, 1 cycle/m
  EXPECT_NEAR(s.psd_level_error_mean_db, 20 * std::log10(2.0), 1e-9);
  EXPECT_NEAR(s.psd_level_error_max_db, 20 * std::log10(2.0), 1e-9);
  // IRI is linear in the profile: half the profile, half the IRI.
  // Whole 100 m segments of the record.
  EXPECT_EQ(s.iri_segments, static_cast<int>((r.left_m.size() - 1) * r.spacing_m / 100 + 1e-9));
  EXPECT_NEAR(s.iri_estimate_m_per_km, 0.5 * s.iri_true_m_per_km, 1e-9);
  EXPECT_NEAR(s.iri_mean_abs_error_pct, 50.0, 1e-6);
  const WheelScore same = ScoreProfile(r.left_m, r.left_m, r.spacing_m, ScoreOptions{});
  EXPECT_NEAR(same.psd_level_error_max_db, 0.0, 1e-12);
  EXPECT_NEAR(same.iri_mean_abs_error_pct, 0.0, 1e-12);
  // An independent road of the class: the right level (within the scatter
  // of a Welch estimate) though the wrong profile.
  const WheelScore other = ScoreProfile(r.left_m, ClassE(7).left_m, r.spacing_m, ScoreOptions{});
  EXPECT_LT(other.psd_level_error_mean_db, 3.0);
}

TEST(ScoreProfileTest, IriNeedsAWholeSegment) {
  const auto r = ClassE(8);
  const WheelScore s =
      ScoreProfile(r.left_m.head(500), r.left_m.head(500), r.spacing_m, ScoreOptions{});
  EXPECT_EQ(s.iri_segments, 0);
  EXPECT_TRUE(std::isnan(s.iri_true_m_per_km));
  EXPECT_TRUE(ToJson(s)["iri_true_m_per_km"].is_null());
}

TEST(ScoreProfileTest, RefusesASegmentLongerThanTheRecordAndABandAboveNyquist) {
  const auto r = ClassE(9);
  ScoreOptions o;
  o.segment_length = 1000000;
  EXPECT_THROW(ScoreProfile(r.left_m, r.left_m, r.spacing_m, o), InputError);
  ScoreOptions b;
  b.band_max_cycle_per_m = 1000;
  EXPECT_THROW(ScoreProfile(r.left_m, r.left_m, r.spacing_m, b), InputError);
}

}  // namespace
}  // namespace roadprof::score
