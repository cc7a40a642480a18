#pragma once
// ISO 8608 classification of a measured (or estimated) displacement PSD.
//
// Over the bins of a Spectrum whose frequency lies in [n_min, n_max] and whose
// density is positive, fit log10 Gd(n) = log10 Gd(n0) - w log10(n / n0) by
// least squares (every bin weighted equally):
//  - w fixed (ISO 8608's w = 2): log10 Gd(n0) = mean(log10 G_i + w log10(n_i/n0)),
//  - w free: an ordinary straight-line fit in log-log.
// The class is the one whose bounds contain the fitted Gd(n0).
//
// Fitting logs estimates the geometric mean of the PSD, which sits below
// the arithmetic mean when the estimate scatters: for a Welch estimate
// averaging K independent segments, E[ln(P/G)] ~ -1/K. With K ~ 20 that is
// a 5 % low bias, small beside a class width (a factor of 4).
#include <string>

#include "roadprof/common/types.h"
#include "roadprof/signal/welch.h"

namespace roadprof::road {

struct ClassFitOptions {
  double n_min_cpm = 0.1;  // fit band, cycle/m (default: the paper's 0.1..1 band)
  double n_max_cpm = 1.0;
  bool fix_waviness = true;  // true: w = waviness; false: w fitted
  double waviness = 2.0;     // w used when fixed
  void Validate() const;
};

struct ClassFit {
  double gd_n0_m3 = 0.0;  // fitted Gd(n0), m^3
  double waviness = 2.0;  // fixed or fitted w
  char road_class = '?';  // ISO 8608 class of gd_n0_m3
  bool waviness_fitted = false;
  int bins = 0;            // bins used
  double n_min_cpm = 0.0;  // band actually covered by the bins used
  double n_max_cpm = 0.0;
  double rms_log10_residual = 0.0;  // scatter of log10 G about the fit
  std::string BriefReport() const;
};

// Throws InputError (field "band") if fewer than 3 usable bins fall in the band.
ClassFit FitIsoClass(const signal::Spectrum& psd, const ClassFitOptions& options);

// A profile's classification (`roadprof classify`): its Welch PSD and the
// two fits, w fixed at the options' waviness and w free.
struct ProfileClass {
  signal::WelchOptions welch;  // as used (segment_length from the data if 0 was given)
  signal::Spectrum psd;
  ClassFit fixed, free;
};

// Classifies an evenly spaced profile (heights [n], m, every spacing_m):
// welch.segment_length 0 takes DefaultSegmentLength(n); the band must lie
// below the Nyquist wavenumber (field "band"), the fit options'
// fix_waviness is ignored (both fits are made). InputError names the
// options' fields ("band", the Welch keys, "sample_rate").
ProfileClass ClassifyProfile(const Vec& height_m, double spacing_m, signal::WelchOptions welch,
                             ClassFitOptions fit);

}  // namespace roadprof::road
