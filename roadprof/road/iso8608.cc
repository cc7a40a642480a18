#include "roadprof/road/iso8608.h"

#include <cctype>
#include <cmath>
#include <limits>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/rng.h"
#include "roadprof/common/units.h"
#include "roadprof/signal/fft.h"

namespace roadprof::road {

const std::array<IsoClass, 8>& IsoClasses() {
  static const std::array<IsoClass, 8> classes = [] {
    std::array<IsoClass, 8> c{};
    for (int i = 0; i < 8; ++i) {
      const double gm = 16.0 * std::pow(4.0, i) * kMicro;
      c[i] = {static_cast<char>('A' + i), gm, i == 0 ? 0.0 : gm / 2.0,
              i == 7 ? std::numeric_limits<double>::infinity() : gm * 2.0};
    }
    return c;
  }();
  return classes;
}

const IsoClass& IsoClassOf(std::string_view letter, std::string_view field) {
  if (letter.size() == 1) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(letter[0])));
    if (c >= 'A' && c <= 'H') return IsoClasses()[c - 'A'];
  }
  throw InputError({"", 0, std::string(field)},
                   "unknown ISO 8608 class \"" + std::string(letter) + "\" (use A..H)");
}

char ClassOfGd(double gd_n0_m3) {
  Require(std::isfinite(gd_n0_m3) && gd_n0_m3 > 0.0, "gd_n0", "Gd(n0) must be positive");
  for (const IsoClass& c : IsoClasses())
    if (gd_n0_m3 < c.upper) return c.letter;
  return 'H';
}

Amplitudes ParseAmplitudes(std::string_view name, std::string_view field) {
  if (name == "random") return Amplitudes::kRandom;
  if (name == "fixed") return Amplitudes::kFixed;
  throw InputError({"", 0, std::string(field)},
                   "unknown amplitudes " + QuoteForMessage(name) + " (use random or fixed)");
}

std::string AmplitudesName(Amplitudes a) { return a == Amplitudes::kFixed ? "fixed" : "random"; }

void SynthesisOptions::Validate() const {
  Require(std::isfinite(gd_n0_m3) && gd_n0_m3 >= 0.0, "gd_n0",
          "must be positive (or 0 to use the class)");
  Require(gd_n0_m3 == 0.0 || (gd_n0_m3 >= kMinGdN0_m3 && gd_n0_m3 <= kMaxGdN0_m3), "gd_n0",
          "must be in the plausible range " + FormatNumber(kMinGdN0_m3) + ".." +
              FormatNumber(kMaxGdN0_m3) + " m^3 (class H's geometric mean is 0.262 m^3)");
  if (gd_n0_m3 == 0.0) IsoClassOf(std::string_view(&road_class, 1), "class");
  Require(std::isfinite(waviness) && waviness > 0.0 && waviness < 10.0, "waviness",
          "must be in (0, 10)");
  Require(std::isfinite(length_m) && length_m > 0.0, "length", "must be positive");
  Require(std::isfinite(spacing_m) && spacing_m > 0.0, "spacing", "must be positive");
  Require(length_m / spacing_m >= 8.0, "spacing", "must give at least 8 samples over the length");
  Require(length_m / spacing_m <= kMaxSynthesisSamples, "length",
          "length / spacing = " + FormatNumber(length_m / spacing_m) +
              " samples per track, above roadprof's limit of " +
              FormatNumber(kMaxSynthesisSamples) + " (shorten the road or widen the spacing)");
  Require(std::isfinite(n_min_cpm) && n_min_cpm > 0.0, "band", "n_min must be positive");
  Require(std::isfinite(n_max_cpm) && n_max_cpm > n_min_cpm, "band", "n_max must exceed n_min");
  Require(n_max_cpm <= 0.5 / spacing_m * (1.0 + 1e-12), "band",
          "n_max exceeds the Nyquist frequency 1/(2 spacing) = " + FormatNumber(0.5 / spacing_m) +
              " cycle/m");
  Require(tracks == 1 || tracks == 2, "tracks", "must be 1 or 2");
  Require(std::isfinite(coherence_n_cpm) && coherence_n_cpm >= 0.0, "coherence",
          "must be >= 0 (0: independent tracks)");
  Require(std::isfinite(x0_m), "x0", "must be finite");
}

double SynthesisOptions::EffectiveGd() const {
  return gd_n0_m3 > 0.0 ? gd_n0_m3 : IsoClassOf(std::string_view(&road_class, 1)).geometric_mean;
}

namespace {
struct Grid {
  long intervals;   // M = round(L / dx)
  double dn;        // 1 / (M dx)
  long k_lo, k_hi;  // bins k_lo..k_hi (inclusive) are summed
};

Grid MakeGrid(const SynthesisOptions& o) {
  Grid g;
  g.intervals = std::lround(o.length_m / o.spacing_m);
  const double length = static_cast<double>(g.intervals) * o.spacing_m;
  g.dn = 1.0 / length;
  // Small tolerance so that a band edge on a bin (0.01 cycle/m at L = 1000 m)
  // includes that bin despite round-off.
  // Bin k owns the cell [(k - 1/2) dn, (k + 1/2) dn]; every bin whose cell
  // meets the band is summed.
  g.k_lo = std::max(1L, std::lround(o.n_min_cpm / g.dn));
  g.k_hi = std::lround(o.n_max_cpm / g.dn);
  // Strictly below Nyquist (k < M/2).
  g.k_hi = std::min(g.k_hi, (g.intervals - 1) / 2);
  return g;
}
// a_k^2 / 2: the integral of Gd over bin k's cell clipped to the band.
double CellPower(const Grid& g, long k, double gd, const SynthesisOptions& o) {
  const double lo = std::max(o.n_min_cpm, (static_cast<double>(k) - 0.5) * g.dn);
  const double hi = std::min(o.n_max_cpm, (static_cast<double>(k) + 0.5) * g.dn);
  return hi > lo ? IsoBandVariance(gd, o.waviness, lo, hi) : 0.0;
}
}  // namespace

long SynthesisBins(const SynthesisOptions& o) {
  o.Validate();
  const Grid g = MakeGrid(o);
  return std::max(0L, g.k_hi - g.k_lo + 1);
}

double SynthesisVariance(const SynthesisOptions& o) {
  o.Validate();
  const Grid g = MakeGrid(o);
  const double gd = o.EffectiveGd();
  double sum = 0.0;
  for (long k = g.k_lo; k <= g.k_hi; ++k) sum += CellPower(g, k, gd, o);
  return sum;
}

double IsoBandVariance(double gd, double w, double n1, double n2) {
  const double n0 = kIsoN0_cpm;
  if (std::abs(w - 1.0) < 1e-12) return gd * n0 * std::log(n2 / n1);
  return gd * std::pow(n0, w) * (std::pow(n2, 1.0 - w) - std::pow(n1, 1.0 - w)) / (1.0 - w);
}

namespace {

// The right track's coefficient: its own `cr`, or mixed with the left's `cl`
// so that the tracks' coherence at wavenumber n is exp(-n / coherence_n).
signal::Complex RightCoefficient(signal::Complex cl, signal::Complex cr, double a, double n,
                                 double coherence_n_cpm, bool random) {
  if (coherence_n_cpm <= 0.0) return cr;
  const double rho = std::exp(-n / coherence_n_cpm);
  const signal::Complex mix = rho * cl + std::sqrt(1.0 - rho * rho) * cr;
  // Two independent complex Gaussians mixed so: again complex Gaussian,
  // E|c|^2 = a^2, correlation rho with the left coefficient.
  if (random) return mix;
  // Mixed coefficient keeps |c| = a only on average over the phases;
  // normalise so that each track keeps its exact amplitude.
  const double mag = std::abs(mix);
  return mag > 0.0 ? mix * (a / mag) : cr;
}

// z_j = Re sum_k c_k exp(2 pi i k j / M), an unscaled inverse DFT, with the
// periodic end sample z_M = z_0.
Vec TrackOf(const std::vector<signal::Complex>& c) {
  const long m = static_cast<long>(c.size());
  const std::vector<signal::Complex> z = signal::Dft(c, true);
  Vec track(m + 1);
  for (long j = 0; j < m; ++j) track[j] = z[j].real();
  track[m] = track[0];
  return track;
}

}  // namespace

RoadProfile SynthesizeRoad(const SynthesisOptions& o) {
  o.Validate();
  const Grid g = MakeGrid(o);
  const long m = g.intervals;
  const double gd = o.EffectiveGd();
  Rng rng_left(Rng::Derive(o.seed, 0)), rng_right(Rng::Derive(o.seed, 1));
  // Amplitude streams of their own, so that the phases do not depend on the
  // choice of amplitudes.
  Rng amp_left(Rng::Derive(o.seed, 2)), amp_right(Rng::Derive(o.seed, 3));
  const bool random = o.amplitudes == Amplitudes::kRandom;
  // Rayleigh factor sqrt(-ln U), U on (0, 1]: E[factor^2] = 1.
  auto rayleigh = [](Rng& rng) { return std::sqrt(-std::log(1.0 - rng.Uniform())); };

  std::vector<signal::Complex> left(m, {0.0, 0.0}), right;
  const bool two = o.tracks == 2;
  if (two) right.assign(m, {0.0, 0.0});
  for (long k = g.k_lo; k <= g.k_hi; ++k) {
    const double n = k * g.dn;
    const double a = std::sqrt(2.0 * CellPower(g, k, gd, o));
    // Phases are drawn for every bin in order, from both streams, so the left
    // track does not depend on the number of tracks.
    const double phi_l = 2.0 * kPi * rng_left.Uniform();
    const double phi_r = 2.0 * kPi * rng_right.Uniform();
    // Both amplitude streams advance for every bin, as the phase streams do.
    const double f_l = random ? rayleigh(amp_left) : 1.0;
    const double f_r = random ? rayleigh(amp_right) : 1.0;
    const signal::Complex cl = std::polar(a * f_l, phi_l);
    left[k] = cl;
    if (two) {
      const signal::Complex cr = std::polar(a * f_r, phi_r);
      right[k] = RightCoefficient(cl, cr, a, n, o.coherence_n_cpm, random);
    }
  }
  RoadProfile r;
  r.x0_m = o.x0_m;
  r.spacing_m = o.spacing_m;
  r.left_m = TrackOf(left);
  r.right_m = two ? TrackOf(right) : r.left_m;
  return r;
}

}  // namespace roadprof::road
