#pragma once
// Welch's power spectral density estimate.
//
// The signal x (n samples at rate fs) is cut into segments of L samples that
// overlap by round(overlap * L); each segment is detrended, multiplied by a
// window w and Fourier transformed, X_k = sum_j w_j x_j exp(-2 pi i jk/L).
// The one-sided density of one segment is
//   P_k = s_k |X_k|^2 / (fs sum_j w_j^2),  s_k = 2 for 0 < k < L/2, else 1,
// at frequency f_k = k fs / L, k = 0..floor(L/2), and the estimate is the mean
// over segments (trailing samples that do not fill a segment are dropped, as
// in scipy.signal.welch). This scaling makes sum_k P_k fs/L equal the mean
// square of the windowed, detrended signal, so for white noise it equals the
// variance (Parseval); a sinusoid of amplitude a contributes a^2/2 spread over
// the main lobe of the window.
//
// Units: with fs in Hz the density is in unit^2/Hz; with fs = 1/spacing
// (samples per metre) it is a spatial PSD in unit^2/(cycle/m), i.e. m^3 for a
// road profile in m, the unit of ISO 8608's Gd(n).
//
// Windows are periodic (the DFT-even form used for spectral analysis):
// Hann w_j = 0.5 - 0.5 cos(2 pi j/L), Hamming 0.54 - 0.46 cos(2 pi j/L).
// P. D. Welch, IEEE Trans. Audio Electroacoust. 15(2), 1967.
#include <string>
#include <string_view>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/io/field_info.h"

namespace roadprof::signal {

enum class Window { kHann, kHamming, kRectangular };
enum class Detrend { kNone, kMean, kLinear };

// Parses "hann", "hamming", "rectangular" (also "boxcar", "rect"); throws
// InputError naming `field` otherwise.
Window ParseWindow(std::string_view name, std::string_view field = "window");
std::string WindowName(Window w);
Detrend ParseDetrend(std::string_view name, std::string_view field = "detrend");
std::string DetrendName(Detrend d);

// The longest Welch segment a flag may ask for (2^26 samples: 512 MiB of
// spectrum work, above any input the readers accept).
inline constexpr int kMaxSegmentLength = 1 << 26;

// The window's L samples.
Vec MakeWindow(Window window, int length);

struct WelchOptions {
  int segment_length = 4096;  // samples per segment, >= 8
  double overlap = 0.5;       // fraction of a segment shared with the next, [0, 1)
  Window window = Window::kHann;
  Detrend detrend = Detrend::kMean;  // applied to each segment before windowing
  // Throws InputError naming the field by its key (VisitFields).
  void Validate() const;

  // The flags of `roadprof psd` and `roadprof classify`; a command may
  // start segment_length at 0 for "from the data" (DefaultSegmentLength).
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kOnCommandLine;
    v(FieldInfo{.key = "segment",
                .help = "Welch segment length, samples; 0 = largest power of 2 <= samples/4, at "
                        "most 4096",
                .scope = kOnCommandLine,
                .min = 0,
                .max = kMaxSegmentLength},
      segment_length);
    v(FieldInfo{.key = "overlap",
                .help = "Welch segment overlap, fraction",
                .scope = kOnCommandLine,
                .range = kOverlapRange},
      overlap);
    v.Text(FieldInfo{.key = "window",
                     .help = "Welch window: hann, hamming or rectangular",
                     .scope = kOnCommandLine},
           window, ParseWindow, WindowName);
    v.Text(FieldInfo{.key = "detrend",
                     .help = "per-segment detrend: none, mean or linear",
                     .scope = kOnCommandLine},
           detrend, ParseDetrend, DetrendName);
  }
};

struct Spectrum {
  Vec frequency;     // [floor(L/2)+1] Hz, or cycle/m for a spatial PSD
  Vec density;       // [same] one-sided PSD, unit^2/Hz (or m^3 for a profile)
  int segments = 0;  // number of segments averaged

  Eigen::Index size() const { return frequency.size(); }
  // Bin spacing fs / L.
  double resolution() const { return frequency.size() > 1 ? frequency[1] - frequency[0] : 0.0; }
  // Integral of the density over [f_lo, f_hi] by the rectangle rule over the
  // bins whose centre lies in the interval (mean square in that band).
  double BandPower(double f_lo, double f_hi) const;
};

// A default segment length for n samples: the largest power of two <= n/4
// (so about 7 half-overlapping segments are averaged), capped at
// `max_length`, and at least 8.
int DefaultSegmentLength(Eigen::Index n, int max_length = 4096);

// Welch PSD of x sampled at `sample_rate` (Hz, or 1/spacing_m for a spatial
// PSD). Throws InputError if the options are invalid, the sample rate is not
// positive and finite, or x has fewer samples than one segment.
Spectrum WelchPsd(const Vec& x, double sample_rate, const WelchOptions& options);

// Pearson correlation of two spectra on the same frequency grid over the
// bins with f_lo <= f <= f_hi: of log10 density if `log10` (bins where
// either density is not positive are skipped), else of the density itself.
// The paper's "PSD correlation" does not say which; report both. Throws
// InputError if the grids differ or fewer than 3 bins remain.
double SpectrumCorrelation(const Spectrum& a, const Spectrum& b, double f_lo, double f_hi,
                           bool log10);

}  // namespace roadprof::signal
