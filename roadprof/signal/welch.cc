#include "roadprof/signal/welch.h"

#include <cmath>
#include <string>
#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"
#include "roadprof/signal/fft.h"
#include "roadprof/signal/stats.h"

namespace roadprof::signal {

Window ParseWindow(std::string_view name, std::string_view field) {
  if (name == "hann" || name == "hanning") return Window::kHann;
  if (name == "hamming") return Window::kHamming;
  if (name == "rectangular" || name == "rect" || name == "boxcar") return Window::kRectangular;
  throw InputError({"", 0, std::string(field)}, "unknown window \"" + std::string(name) +
                                                    "\" (use hann, hamming or rectangular)");
}

std::string WindowName(Window w) {
  switch (w) {
    case Window::kHann:
      return "hann";
    case Window::kHamming:
      return "hamming";
    case Window::kRectangular:
      return "rectangular";
  }
  return "?";
}

Detrend ParseDetrend(std::string_view name, std::string_view field) {
  if (name == "none") return Detrend::kNone;
  if (name == "mean" || name == "constant") return Detrend::kMean;
  if (name == "linear") return Detrend::kLinear;
  throw InputError({"", 0, std::string(field)},
                   "unknown detrend \"" + std::string(name) + "\" (use none, mean or linear)");
}

std::string DetrendName(Detrend d) {
  switch (d) {
    case Detrend::kNone:
      return "none";
    case Detrend::kMean:
      return "mean";
    case Detrend::kLinear:
      return "linear";
  }
  return "?";
}

Vec MakeWindow(Window window, int length) {
  Vec w(length);
  for (int j = 0; j < length; ++j) {
    const double c = std::cos(2.0 * kPi * j / length);
    switch (window) {
      case Window::kHann:
        w[j] = 0.5 - 0.5 * c;
        break;
      case Window::kHamming:
        w[j] = 0.54 - 0.46 * c;
        break;
      case Window::kRectangular:
        w[j] = 1.0;
        break;
    }
  }
  return w;
}

void WelchOptions::Validate() const {
  Require(segment_length >= 8 && segment_length <= kMaxSegmentLength, "segment",
          "must be in [8, " + std::to_string(kMaxSegmentLength) + "] samples, got " +
              std::to_string(segment_length));
  RequireIn(overlap, kOverlapRange, "overlap");
  const int shift = segment_length - static_cast<int>(std::lround(overlap * segment_length));
  Require(shift >= 1, "overlap", "leaves no shift between segments");
}

double Spectrum::BandPower(double f_lo, double f_hi) const {
  const double df = resolution();
  double sum = 0.0;
  for (Eigen::Index k = 0; k < size(); ++k)
    if (frequency[k] >= f_lo && frequency[k] <= f_hi) sum += density[k];
  return sum * df;
}

int DefaultSegmentLength(Eigen::Index n, int max_length) {
  long p = 8;
  while (p * 2 <= n / 4 && p * 2 <= max_length) p *= 2;
  return static_cast<int>(p);
}

Spectrum WelchPsd(const Vec& x, double sample_rate, const WelchOptions& options) {
  options.Validate();
  Require(std::isfinite(sample_rate) && sample_rate > 0.0, "sample_rate",
          "must be positive and finite");
  const int len = options.segment_length;
  Require(x.size() >= len, "segment",
          "the signal has " + std::to_string(x.size()) + " samples, fewer than one segment of " +
              std::to_string(len));
  const int shift = len - static_cast<int>(std::lround(options.overlap * len));
  const Eigen::Index segments = (x.size() - len) / shift + 1;
  const Vec w = MakeWindow(options.window, len);
  const double scale = 1.0 / (sample_rate * w.squaredNorm());
  const int bins = len / 2 + 1;

  // Least-squares line basis for linear detrending (centred abscissa).
  const Vec t = Vec::LinSpaced(len, -0.5 * (len - 1), 0.5 * (len - 1));
  const double tt = t.squaredNorm();

  Vec acc = Vec::Zero(bins);
  std::vector<Complex> buf(len), f(len);
  DftPlan plan(len, false);
  Vec seg(len);
  for (Eigen::Index s = 0; s < segments; ++s) {
    seg = x.segment(s * shift, len);
    if (options.detrend != Detrend::kNone) seg.array() -= seg.mean();
    if (options.detrend == Detrend::kLinear) seg -= (t.dot(seg) / tt) * t;
    for (int j = 0; j < len; ++j) buf[j] = Complex(seg[j] * w[j], 0.0);
    plan.Execute(buf, f);
    for (int k = 0; k < bins; ++k) acc[k] += std::norm(f[k]);
  }
  Spectrum out;
  out.segments = static_cast<int>(segments);
  out.frequency = Vec::LinSpaced(bins, 0.0, static_cast<double>(bins - 1)) * (sample_rate / len);
  out.density = acc * (scale / static_cast<double>(segments));
  for (int k = 1; k < bins; ++k)
    if (!(len % 2 == 0 && k == len / 2)) out.density[k] *= 2.0;
  return out;
}

double SpectrumCorrelation(const Spectrum& a, const Spectrum& b, double f_lo, double f_hi,
                           bool log10) {
  // Both spectra come from one set of Welch options (metrics.cc): a bug otherwise.
  ROADPROF_CHECK(a.size() == b.size() && a.size() > 0 &&
                     std::abs(a.frequency[a.size() - 1] - b.frequency[b.size() - 1]) <=
                         1e-9 * std::abs(a.frequency[a.size() - 1]),
                 "the spectra must share one frequency grid");
  std::vector<double> xa, xb;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    if (a.frequency[k] < f_lo || a.frequency[k] > f_hi) continue;
    if (log10) {
      if (!(a.density[k] > 0.0) || !(b.density[k] > 0.0)) continue;
      xa.push_back(std::log10(a.density[k]));
      xb.push_back(std::log10(b.density[k]));
    } else {
      xa.push_back(a.density[k]);
      xb.push_back(b.density[k]);
    }
  }
  Require(xa.size() >= 3, "band", "fewer than 3 spectrum bins in the band");
  const Eigen::Map<const Vec> va(xa.data(), static_cast<Eigen::Index>(xa.size()));
  const Eigen::Map<const Vec> vb(xb.data(), static_cast<Eigen::Index>(xb.size()));
  return PearsonCorrelation(va, vb);
}

}  // namespace roadprof::signal
