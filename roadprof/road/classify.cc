#include "roadprof/road/classify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/signal/stats.h"

namespace roadprof::road {

void ClassFitOptions::Validate() const {
  Require(std::isfinite(n_min_cpm) && n_min_cpm > 0.0, "band", "n_min must be positive");
  Require(std::isfinite(n_max_cpm) && n_max_cpm > n_min_cpm, "band", "n_max must exceed n_min");
  Require(std::isfinite(waviness) && waviness > 0.0, "waviness", "must be positive");
}

std::string ClassFit::BriefReport() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "class %c, Gd(n0) = %.4g e-6 m^3, w = %.3f (%s), %d bins over %.4g..%.4g cycle/m, "
                "rms log10 residual %.3f",
                road_class, gd_n0_m3 * 1e6, waviness, waviness_fitted ? "fitted" : "fixed", bins,
                n_min_cpm, n_max_cpm, rms_log10_residual);
  return buf;
}

ClassFit FitIsoClass(const signal::Spectrum& psd, const ClassFitOptions& o) {
  o.Validate();
  std::vector<double> lx, ly;
  ClassFit f;
  f.n_min_cpm = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < psd.size(); ++k) {
    const double n = psd.frequency[k], g = psd.density[k];
    if (n >= o.n_min_cpm && n <= o.n_max_cpm && g > 0.0 && std::isfinite(g)) {
      lx.push_back(std::log10(n / kIsoN0_cpm));
      ly.push_back(std::log10(g));
      f.n_min_cpm = std::min(f.n_min_cpm, n);
      f.n_max_cpm = std::max(f.n_max_cpm, n);
    }
  }
  f.bins = static_cast<int>(lx.size());
  if (f.bins < 3) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "only %d PSD bins with positive density in %.4g..%.4g cycle/m (resolution %.4g); "
                  "widen the band or lengthen the segments",
                  f.bins, o.n_min_cpm, o.n_max_cpm, psd.resolution());
    throw InputError({"", 0, "band"}, buf);
  }
  const Eigen::Map<const Vec> x(lx.data(), f.bins), y(ly.data(), f.bins);
  if (o.fix_waviness) {
    f.waviness = o.waviness;
    const double c = (y + o.waviness * x).mean();
    f.gd_n0_m3 = std::pow(10.0, c);
    f.rms_log10_residual = std::sqrt((y.array() - (c - o.waviness * x.array())).square().mean());
  } else {
    const signal::LineFit line = signal::FitLine(x, y);
    f.waviness = -line.slope;
    f.waviness_fitted = true;
    f.gd_n0_m3 = std::pow(10.0, line.intercept);
    f.rms_log10_residual = line.rms_residual;
  }
  f.road_class = ClassOfGd(f.gd_n0_m3);
  return f;
}

ProfileClass ClassifyProfile(const Vec& height_m, double spacing_m, signal::WelchOptions welch,
                             ClassFitOptions fit) {
  ProfileClass c;
  if (welch.segment_length == 0)
    welch.segment_length = signal::DefaultSegmentLength(height_m.size());
  c.welch = welch;
  Require(fit.n_max_cpm <= 0.5 / spacing_m, "band",
          "NMAX is above the profile's Nyquist wavenumber 1/(2 spacing) = " +
              FormatNumber(0.5 / spacing_m) + " cycle/m");
  c.psd = signal::WelchPsd(height_m, 1.0 / spacing_m, welch);
  fit.fix_waviness = true;
  c.fixed = FitIsoClass(c.psd, fit);
  fit.fix_waviness = false;
  c.free = FitIsoClass(c.psd, fit);
  return c;
}

}  // namespace roadprof::road
