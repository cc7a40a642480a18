#pragma once
// ISO 8608 road classes and random road synthesis.
//
// ISO 8608 describes a road track by its displacement PSD in spatial
// frequency n (cycle/m),
//   Gd(n) = Gd(n0) (n / n0)^-w,   n0 = 0.1 cycle/m, w = 2 (waviness),
// and sorts roads into classes A..H by Gd(n0): class geometric means
// 16, 64, 256, ..., 262 144 x 1e-6 m^3 (a factor of 4 apart), class bounds
// at the geometric midpoints (A < 32, B 32..128, ..., H > 131 072 x 1e-6 m^3).
//
// Synthesis (DESIGN.md, "Physics: the road"): a sum of cosines with random
// phases and deterministic amplitudes,
//   z(x) = sum_i a_i cos(2 pi n_i x + phi_i),  a_i = sqrt(2 Gd(n_i) dn),
//   n_i = i dn, dn = 1/L, phi_i ~ U[0, 2 pi),
// where L is the road length. Bin i stands for the cell [n_i - dn/2,
// n_i + dn/2], and a_i^2/2 is taken as the exact integral of Gd over that
// cell clipped to the band [nmin, nmax]: inside the band this is
// Gd(n_i) dn to within (dn / 2 n_i)^2 w(w+1)/6 (6e-4 at the lowest bin of a
// 2 km road from 0.01 cycle/m), and the two edge cells are half cells. So
// the variance is exactly the integral of Gd over the band, where the plain
// rectangle rule would be 2.5 % high for a 2 km road from 0.01 cycle/m.
// Because every n_i completes a whole number of cycles over L, z is
// L-periodic and its samples at x_j = j dx, j = 0..M-1, M = L/dx, are the
// real part of an inverse DFT of length M with coefficients
// c_i = a_i exp(i phi_i): O(M log M) instead of O(M x bins). The last sample
// x = L repeats x = 0. Bins at or above the Nyquist frequency 1/(2 dx) are
// left out: a cosine at Nyquist is aliased to cos(phi) (-1)^j, whose power
// depends on its phase (so a band reaching Nyquist loses its last half cell).
//
// Amplitudes (SynthesisOptions::amplitudes):
//  - kRandom (the default): c_i is a complex Gaussian coefficient with
//    E|c_i|^2 = a_i^2, i.e. a Rayleigh amplitude |c_i| = a_i sqrt(-ln U)
//    (U uniform on (0, 1]) and the uniform phase phi_i. This is what a
//    stationary Gaussian road is (Rice's representation), so two roads of one
//    class differ in their amplitude spectra too, as measured roads do; the
//    periodogram of one road scatters about Gd(n_i) (an exponential
//    distribution per bin), and a Welch estimate averages that scatter down.
//  - kFixed: |c_i| = a_i exactly (the paper's and the usual textbook
//    synthesis): the periodogram equals Gd(n_i), the only randomness is the
//    phase, and all roads of a class share one amplitude spectrum (an F road
//    is then an E road times 2 in amplitude). The paper study keeps it.
// Both draw the same phases from the seed (the amplitudes come from streams
// of their own), so a fixed and a random road of one seed share their phases.
//
// Tracks: left and right are independent by default (separate phase streams
// derived from the seed). An optional coherence model mixes them: the right
// coefficient is rho(n) c_left + sqrt(1 - rho^2) c_own, with
// rho(n) = exp(-n / coherence_n_cpm), so that long waves are common to both
// tracks and short ones independent. With random amplitudes the mix is again
// complex Gaussian with the same expected power, and its coherence is rho^2
// exactly (rho the correlation of the coefficients); with fixed amplitudes it
// is rescaled to the bin's amplitude a_i, so that each track keeps the ISO
// PSD exactly (the coherence is then about rho^2, not exactly;
// the exponential form is an assumption, in the spirit of ISO/TR 8608's
// remarks and of measured left/right coherences that fall with n).
//
// References: ISO 8608:2016; C. J. Dodds, J. D. Robson, J. Sound Vib. 31
// (1973); M. Agostinacchio et al., Eur. Transp. Res. Rev. 6 (2014).
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "roadprof/common/quantities.h"
#include "roadprof/common/types.h"
#include "roadprof/io/field_info.h"
#include "roadprof/road/profile.h"

namespace roadprof::road {

inline constexpr double kIsoN0_cpm = 0.1;  // reference spatial frequency n0, cycle/m

struct IsoClass {
  char letter;            // 'A'..'H'
  double geometric_mean;  // Gd(n0), m^3
  double lower;           // class lower bound on Gd(n0), m^3 (0 for A)
  double upper;           // class upper bound, m^3 (+inf for H)
};

// The eight classes, A first.
const std::array<IsoClass, 8>& IsoClasses();
// Class of a letter (case-insensitive); throws InputError naming `field`.
const IsoClass& IsoClassOf(std::string_view letter, std::string_view field = "class");
// The letter of a class named by `text` (case-insensitive); throws
// InputError naming `field`.
inline char ParseIsoClass(std::string_view text, std::string_view field) {
  return IsoClassOf(text, field).letter;
}
// The letter as text: "" for '\0' (no class given).
inline std::string IsoClassText(char letter) {
  return letter == '\0' ? std::string() : std::string(1, letter);
}
// Class whose bounds contain Gd(n0) (m^3; must be > 0, else throws).
char ClassOfGd(double gd_n0_m3);
// ISO 8608 PSD at n (cycle/m).
inline double IsoPsd(double n_cpm, double gd_n0_m3, double waviness = 2.0);

// Amplitudes of the synthesised cosines (see above).
enum class Amplitudes { kFixed, kRandom };
// "fixed" / "random"; ParseAmplitudes throws InputError naming `field`.
Amplitudes ParseAmplitudes(std::string_view name, std::string_view field = "amplitudes");
std::string AmplitudesName(Amplitudes a);

// Plausible range of Gd(n0), m^3: from 1e-10 (1/160 000 of class A's mean)
// to 1 (4x class H's geometric mean, 0.262 m^3; a road rougher than that is
// a boulder field: its rms height over 0.01..10 cycle/m is a metre).
inline constexpr double kMinGdN0_m3 = kGdN0Range.min;
inline constexpr double kMaxGdN0_m3 = kGdN0Range.max;
// At most kMaxRoadSamples = 4e6 samples per track (200 km at 0.05 m; the
// road's limit, profile.h), so that the road CSV (about 56 bytes a row)
// stays below the readers' 256 MiB input limit and can be read back.
// Measured at the cap (199 999 m at 0.05 m, two tracks):
// 1.1 GB peak memory for `roadprof road`, a 216 MB file, 0.5 GB to read it
// back with `roadprof psd`.
inline constexpr double kMaxSynthesisSamples = kMaxRoadSamples;

struct SynthesisOptions {
  double gd_n0_m3 = 0.0;         // Gd(n0), m^3; 0 means "use road_class"
  char road_class = 'C';         // ISO class letter 'A'..'H', used when gd_n0_m3 == 0
  double waviness = 2.0;         // w, > 0
  double length_m = 1000.0;      // L, > 0
  double spacing_m = 0.05;       // dx, > 0, <= L / 8
  double n_min_cpm = 0.01;       // band, cycle/m, 0 < n_min < n_max
  double n_max_cpm = 10.0;       // <= Nyquist 1/(2 dx)
  int tracks = 2;                // 1 (right = left) or 2
  double coherence_n_cpm = 0.0;  // 0: independent tracks; > 0: rho = exp(-n / this)
  std::uint64_t seed = 1;
  Amplitudes amplitudes = Amplitudes::kRandom;
  double x0_m = 0.0;  // position of the first sample
  // Throws InputError naming the field by its key (VisitFields).
  void Validate() const;
  // Gd(n0) actually used (gd_n0_m3 or the class's geometric mean).
  double EffectiveGd() const;

  // The keys of a study road ([[roads]], in this order) and the flags of
  // `roadprof road` (whose Gd(n0), in 1e-6 m^3, and band NMIN,NMAX are its
  // own); the tracks, waviness and coherence are the command line's.
  template <class V>
  void VisitFields(V& v) {
    using io::FieldInfo, io::kInFile, io::kOnCommandLine;
    v.Text(FieldInfo{.key = "class",
                     .help = "ISO 8608 class A..H (Gd(n0) = its geometric mean)",
                     .omit_empty = true},
           road_class, ParseIsoClass, IsoClassText);
    v(FieldInfo{.key = "gd_n0_m3",
                .help = "Gd(n0), m^3, > 0 overrides the class",
                .scope = kInFile,
                .omit_empty = true},
      gd_n0_m3);
    v(FieldInfo{.key = "waviness",
                .help = "waviness w of Gd(n) = Gd(n0)(n/n0)^-w, 1",
                .scope = kOnCommandLine,
                .range = kWavinessRange},
      waviness);
    v(FieldInfo{.key = "length_m",
                .help = "road length, m",
                .range = kRoadLengthRange,
                .flag = "length"},
      length_m);
    v(FieldInfo{.key = "spacing_m",
                .help = "sample spacing, m (with --from: default the source's own if even, else "
                        "0.05; uneven sources are resampled by linear interpolation)",
                .range = kRoadLengthRange,
                .flag = "spacing"},
      spacing_m);
    v(FieldInfo{.key = "band_min_cycle_per_m",
                .help = "band, cycle/m",
                .scope = kInFile,
                .range = kWavenumberRange},
      n_min_cpm);
    v(FieldInfo{.key = "band_max_cycle_per_m",
                .help = "band, cycle/m",
                .scope = kInFile,
                .range = kWavenumberRange},
      n_max_cpm);
    v(FieldInfo{.key = "tracks",
                .help = "1 (right = left) or 2 tracks",
                .scope = kOnCommandLine,
                .min = 1,
                .max = 2},
      tracks);
    v(FieldInfo{.key = "coherence_cycle_per_m",
                .help = "left/right coherence scale n_c, cycle/m: rho(n) = exp(-n/n_c); 0 = "
                        "independent",
                .scope = kOnCommandLine,
                .range = kCoherenceRange,
                .flag = "coherence"},
      coherence_n_cpm);
    v(FieldInfo{.key = "seed",
                .help = "random seed, an integer in [0, 2^64-1] (same seed, same road)"},
      seed);
    v.Text(FieldInfo{.key = "amplitudes",
                     .help = "random: Rayleigh amplitudes and uniform phases (a Gaussian road; "
                             "two seeds differ in their spectra too); fixed: amplitude sqrt(2 Gd "
                             "dn) per bin, random phases only (the paper study's choice)"},
           amplitudes, ParseAmplitudes, AmplitudesName);
  }
};

// Number of cosines (bins) the synthesis sums; also the samples it returns
// are round(L/dx) + 1 (x = 0..L).
long SynthesisBins(const SynthesisOptions& options);
// Mean square of each synthesised track over one period: sum of a_i^2 / 2, m^2.
double SynthesisVariance(const SynthesisOptions& options);
// Integral of Gd over [n_min, n_max] in closed form, m^2.
double IsoBandVariance(double gd_n0_m3, double waviness, double n_min_cpm, double n_max_cpm);

// Synthesises a road; the same options (seed included) give the same road,
// bit for bit, on every run.
RoadProfile SynthesizeRoad(const SynthesisOptions& options);

inline double IsoPsd(double n_cpm, double gd_n0_m3, double waviness) {
  return gd_n0_m3 * std::pow(n_cpm / kIsoN0_cpm, -waviness);
}

}  // namespace roadprof::road
