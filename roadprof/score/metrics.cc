#include "roadprof/score/metrics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/road/iri.h"
#include "roadprof/signal/stats.h"

namespace roadprof::score {

void ScoreOptions::Validate() const {
  Require(band_min_cycle_per_m > 0 && band_max_cycle_per_m > band_min_cycle_per_m, "band",
          "needs 0 < NMIN < NMAX (cycle/m)");
  Require(std::isfinite(band_min_cycle_per_m) && std::isfinite(band_max_cycle_per_m), "band",
          "must be finite numbers (cycle/m)");
  Require(segment_length == 0 || segment_length >= 16, "segment_length", "must be 0 or >= 16");
  Require(std::isfinite(iri_segment_m) && iri_segment_m > 0, "iri_segment_m", "must be > 0 m");
}

namespace {

// PSD level error over third-octave bands (metrics.h).
void ScorePsdLevel(const signal::Spectrum& truth, const signal::Spectrum& est, double n_min,
                   double n_max, WheelScore* s) {
  double sum = 0, worst = 0;
  int bands = 0;
  for (int k = static_cast<int>(std::floor(10 * std::log10(n_min))) - 1;
       k <= static_cast<int>(std::ceil(10 * std::log10(n_max))) + 1; ++k) {
    const double centre = std::pow(10.0, k / 10.0);
    if (centre < n_min * (1 - 1e-9) || centre > n_max * (1 + 1e-9)) continue;
    const double lo = std::max(n_min, centre * std::pow(10.0, -0.05));
    const double hi = std::min(n_max, centre * std::pow(10.0, 0.05));
    const double pt = truth.BandPower(lo, hi);
    if (!(pt > 0)) continue;  // no bin in the band (short record)
    // An estimate with no power there: cap the error at 300 dB, not infinity.
    const double pe = std::max(est.BandPower(lo, hi), pt * 1e-30);
    const double db = std::abs(10 * std::log10(pe / pt));
    sum += db;
    worst = std::max(worst, db);
    ++bands;
  }
  s->psd_level_bands = bands;
  s->psd_level_error_mean_db = bands > 0 ? sum / bands : 0.0;
  s->psd_level_error_max_db = worst;
}

// IRI per segment of truth and estimate (metrics.h).
void ScoreIri(const Vec& truth, const Vec& est, double spacing_m, double segment_m, WheelScore* s) {
  road::IriOptions io;
  io.segment_m = segment_m;
  if (static_cast<double>(truth.size() - 1) * spacing_m < segment_m) return;  // no whole segment
  const auto it = road::ComputeIri(truth, 0.0, spacing_m, io);
  const auto ie = road::ComputeIri(est, 0.0, spacing_m, io);
  const size_t n = std::min(it.size(), ie.size());
  if (n == 0) return;
  double t = 0, e = 0, err = 0;
  for (size_t i = 0; i < n; ++i) {
    t += it[i].iri_m_per_km / n;
    e += ie[i].iri_m_per_km / n;
    err += 100 * std::abs(ie[i].iri_m_per_km - it[i].iri_m_per_km) /
           std::max(it[i].iri_m_per_km, 1e-12) / n;
  }
  s->iri_segments = static_cast<int>(n);
  s->iri_true_m_per_km = t;
  s->iri_estimate_m_per_km = e;
  s->iri_mean_abs_error_pct = err;
}

}  // namespace

void FillMeans(WheelScores* out) {
  const double k = 1.0 / std::max<size_t>(1, out->wheels.size());
  out->mean_time_correlation = out->mean_psd_log_correlation = 0;
  out->mean_psd_linear_correlation = out->mean_psd_level_error_mean_db = 0;
  out->mean_psd_level_error_max_db = 0;
  double iri_err = 0, iri_t = 0, iri_e = 0;
  bool iri = !out->wheels.empty();
  for (const WheelScore& w : out->wheels) {
    out->mean_time_correlation += k * w.time_correlation;
    out->mean_psd_log_correlation += k * w.psd_log_correlation;
    out->mean_psd_linear_correlation += k * w.psd_linear_correlation;
    out->mean_psd_level_error_mean_db += k * w.psd_level_error_mean_db;
    out->mean_psd_level_error_max_db += k * w.psd_level_error_max_db;
    iri = iri && w.iri_segments > 0;
    iri_err += k * w.iri_mean_abs_error_pct;
    iri_t += k * w.iri_true_m_per_km;
    iri_e += k * w.iri_estimate_m_per_km;
  }
  out->mean_iri_mean_abs_error_pct = iri ? iri_err : NAN;
  out->mean_iri_true_m_per_km = iri ? iri_t : NAN;
  out->mean_iri_estimate_m_per_km = iri ? iri_e : NAN;
}

WheelScores ScoreWheels(const Mat& truth_m, const Mat& estimate_m, const Vec& x_m, double skip_m,
                        const ScoreOptions& options, const std::vector<int>& wheels) {
  Require(truth_m.cols() == 4 && estimate_m.cols() == 4, "road", "need four wheel columns");
  Require(truth_m.rows() == estimate_m.rows() && x_m.size() == truth_m.rows(), "road",
          "truth, estimate and x_m differ in length");
  Require(skip_m >= 0, "skip_m", "must be >= 0");
  const Eigen::Index n = x_m.size();
  WheelScores out;
  while (out.first < n && x_m[out.first] - x_m[0] < skip_m) ++out.first;
  const Eigen::Index m = n - out.first;
  if (m < 64) throw InputError({"", 0, "skip_m"}, "leaves fewer than 64 samples to score");
  out.spacing_m = (x_m[n - 1] - x_m[0]) / static_cast<double>(n - 1);
  Require(!wheels.empty(), "road", "no wheel to score");
  for (int w : wheels) {
    ROADPROF_CHECK(w >= 0 && w < 4, "a wheel column");
    out.wheels.push_back(ScoreProfile(truth_m.col(w).segment(out.first, m),
                                      estimate_m.col(w).segment(out.first, m), out.spacing_m,
                                      options, std::string(kWheelNames[w])));
  }
  FillMeans(&out);
  return out;
}

namespace {

nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

nlohmann::json ToJson(const WheelScore& s) {
  return {{"samples", s.samples},
          {"time_correlation", s.time_correlation},
          {"psd_log_correlation", s.psd_log_correlation},
          {"psd_linear_correlation", s.psd_linear_correlation},
          {"rms_error_m", s.rms_error_m},
          {"relative_rms_error", s.relative_rms_error},
          {"true_class", std::string(1, s.truth_fit.road_class)},
          {"true_gd_n0_m3", s.truth_fit.gd_n0_m3},
          {"estimated_class", std::string(1, s.estimate_fit.road_class)},
          {"estimated_gd_n0_m3", s.estimate_fit.gd_n0_m3},
          {"psd_level_bands", s.psd_level_bands},
          {"psd_level_error_mean_db", s.psd_level_error_mean_db},
          {"psd_level_error_max_db", s.psd_level_error_max_db},
          {"iri_segments", s.iri_segments},
          {"iri_true_m_per_km", JsonNumber(s.iri_true_m_per_km)},
          {"iri_estimate_m_per_km", JsonNumber(s.iri_estimate_m_per_km)},
          {"iri_mean_abs_error_pct", JsonNumber(s.iri_mean_abs_error_pct)}};
}

nlohmann::json MeansToJson(const WheelScores& s) {
  return {{"time_correlation", s.mean_time_correlation},
          {"psd_log_correlation", s.mean_psd_log_correlation},
          {"psd_linear_correlation", s.mean_psd_linear_correlation},
          {"psd_level_error_mean_db", s.mean_psd_level_error_mean_db},
          {"psd_level_error_max_db", s.mean_psd_level_error_max_db},
          {"iri_true_m_per_km", JsonNumber(s.mean_iri_true_m_per_km)},
          {"iri_estimate_m_per_km", JsonNumber(s.mean_iri_estimate_m_per_km)},
          {"iri_mean_abs_error_pct", JsonNumber(s.mean_iri_mean_abs_error_pct)}};
}

signal::WelchOptions ScoreWelchOptions(int n, const ScoreOptions& options) {
  signal::WelchOptions w;
  if (options.segment_length > 0) {
    // As `psd` refuses it: a segment longer than the record has no meaning.
    Require(options.segment_length <= n, "segment_length",
            "must not exceed the scored record (" + std::to_string(n) + " samples)");
    w.segment_length = options.segment_length;
  } else {
    int l = 16;
    while (l * 2 <= std::min(1024, n / 4)) l *= 2;
    w.segment_length = l;
  }
  return w;
}

WheelScore ScoreProfile(const Vec& truth, const Vec& estimate, double spacing_m,
                        const ScoreOptions& options, const std::string& wheel) {
  options.Validate();
  Require(truth.size() == estimate.size(), "estimate", "has another length than the truth");
  Require(truth.size() >= 64, "samples", "need at least 64 samples to score");
  Require(spacing_m > 0, "spacing_m", "must be > 0");
  Require(options.band_max_cycle_per_m <= 0.5 / spacing_m * (1 + 1e-9), "band",
          "NMAX is above the profile's Nyquist wavenumber 1/(2 spacing) = " +
              FormatNumber(0.5 / spacing_m) + " cycle/m");
  WheelScore s;
  s.wheel = wheel;
  s.samples = static_cast<int>(truth.size());
  s.time_correlation = signal::PearsonCorrelation(estimate, truth);
  s.rms_error_m = signal::RmsError(estimate, truth);
  s.relative_rms_error = signal::RelativeRmsError(estimate, truth);

  const signal::WelchOptions wo = ScoreWelchOptions(s.samples, options);
  const signal::Spectrum pt = signal::WelchPsd(truth, 1.0 / spacing_m, wo);
  const signal::Spectrum pe = signal::WelchPsd(estimate, 1.0 / spacing_m, wo);
  s.psd_log_correlation = signal::SpectrumCorrelation(pe, pt, options.band_min_cycle_per_m,
                                                      options.band_max_cycle_per_m, true);
  s.psd_linear_correlation = signal::SpectrumCorrelation(pe, pt, options.band_min_cycle_per_m,
                                                         options.band_max_cycle_per_m, false);

  road::ClassFitOptions fo;
  fo.n_min_cpm = options.band_min_cycle_per_m;
  fo.n_max_cpm = options.band_max_cycle_per_m;
  s.truth_fit = road::FitIsoClass(pt, fo);
  s.estimate_fit = road::FitIsoClass(pe, fo);
  ScorePsdLevel(pt, pe, options.band_min_cycle_per_m, options.band_max_cycle_per_m, &s);
  ScoreIri(truth, estimate, spacing_m, options.iri_segment_m, &s);
  return s;
}

}  // namespace roadprof::score
