#include "roadprof/road/iso8608.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/common/units.h"
#include "roadprof/signal/fft.h"
#include "roadprof/signal/stats.h"
#include "roadprof/signal/welch.h"

namespace roadprof::road {
namespace {

// `roadprof road --class E --band 0.1,1 --seed 101` before amplitudes were
// a choice (commit 412eae3): x = 0 left and x = 50 m right.
constexpr double kPaperRoad1Left0 = 0.028527924851357075;
constexpr double kPaperRoad1Right1000 = 0.021618083130801637;

TEST(Iso8608Test, ClassTable) {
  const auto& c = IsoClasses();
  EXPECT_EQ(c[0].letter, 'A');
  EXPECT_DOUBLE_EQ(c[0].geometric_mean, 16e-6);
  EXPECT_DOUBLE_EQ(c[7].geometric_mean, 262144e-6);
  EXPECT_DOUBLE_EQ(c[1].lower, 32e-6);
  EXPECT_DOUBLE_EQ(c[1].upper, 128e-6);
  EXPECT_DOUBLE_EQ(c[7].lower, 131072e-6);
  EXPECT_EQ(ClassOfGd(31e-6), 'A');
  EXPECT_EQ(ClassOfGd(33e-6), 'B');
  EXPECT_EQ(ClassOfGd(4096e-6), 'E');
  EXPECT_EQ(ClassOfGd(1.0), 'H');
  EXPECT_EQ(IsoClassOf("f").letter, 'F');
  EXPECT_THROW(IsoClassOf("Z"), InputError);
  EXPECT_THROW(IsoClassOf("AB"), InputError);
}

TEST(Iso8608Test, VarianceEqualsBandIntegral) {
  for (const char cls : {'A', 'E', 'H'}) {
    SynthesisOptions o;
    o.road_class = cls;
    o.length_m = 2000;
    o.seed = 42;
    o.amplitudes = Amplitudes::kFixed;  // exact variance
    const RoadProfile r = SynthesizeRoad(o);
    const double integral = IsoBandVariance(o.EffectiveGd(), 2.0, o.n_min_cpm, o.n_max_cpm);
    // Over one period (drop the repeated last sample) the mean square is
    // sum Gd(n_i) dn; its mean is zero (no DC bin).
    const Vec period = r.left_m.head(r.size() - 1);
    EXPECT_NEAR(period.mean(), 0.0, 1e-12 * std::sqrt(integral));
    EXPECT_NEAR(signal::Variance(period), SynthesisVariance(o), 1e-9 * integral);
    EXPECT_NEAR(signal::Variance(period), integral, 0.01 * integral) << cls;
    EXPECT_NEAR(signal::Variance(r.right_m.head(r.size() - 1)), integral, 0.01 * integral);
  }
}

TEST(Iso8608Test, MatchesDirectSumOfCosines) {
  // Short road with an awkward length (Bluestein path): compare with the sum.
  SynthesisOptions o;
  o.road_class = 'D';
  o.length_m = 100.35;  // 2007 intervals = 3^2 x 223
  o.n_min_cpm = 0.05;
  o.n_max_cpm = 2.0;
  o.tracks = 1;
  o.amplitudes = Amplitudes::kFixed;
  const RoadProfile r = SynthesizeRoad(o);
  ASSERT_EQ(r.size(), 2008);
  EXPECT_EQ(r.left_m, r.right_m);
  // Rebuild the same phases.
  Rng rng(Rng::Derive(o.seed, 0));
  const double len = 2007 * 0.05, dn = 1.0 / len;
  const long k_lo = std::lround(0.05 / dn), k_hi = std::lround(2.0 / dn);
  std::vector<double> amp, phase;
  for (long k = k_lo; k <= k_hi; ++k) {
    const double lo = std::max(0.05, (k - 0.5) * dn), hi = std::min(2.0, (k + 0.5) * dn);
    amp.push_back(std::sqrt(2.0 * IsoBandVariance(o.EffectiveGd(), 2.0, lo, hi)));
    // Interior bins: the cell integral is Gd(n_k) dn to within
    // (1/2k)^2 w(w+1)/6 = 1/(4k^2) for w = 2.
    if (k > k_lo && k < k_hi) {
      const double ratio = 0.5 * amp.back() * amp.back() / (IsoPsd(k * dn, o.EffectiveGd()) * dn);
      EXPECT_NEAR(ratio, 1.0, 1.05 / (4.0 * k * k)) << k;
    }
    phase.push_back(2.0 * kPi * rng.Uniform());
  }
  for (int j : {0, 1, 500, 2006, 2007}) {
    double z = 0.0;
    for (size_t i = 0; i < amp.size(); ++i)
      z += amp[i] * std::cos(2.0 * kPi * (k_lo + static_cast<long>(i)) * dn * j * 0.05 + phase[i]);
    EXPECT_NEAR(r.left_m[j], z, 1e-12) << j;
  }
}

TEST(Iso8608Test, SameSeedSameRoad) {
  SynthesisOptions o;
  o.road_class = 'E';
  o.seed = 7;
  const RoadProfile a = SynthesizeRoad(o), b = SynthesizeRoad(o);
  EXPECT_EQ(a.left_m, b.left_m);
  EXPECT_EQ(a.right_m, b.right_m);
  EXPECT_EQ(a.size(), 20001);
  EXPECT_NE(a.left_m, a.right_m);  // independent tracks
  o.seed = 8;
  EXPECT_NE(SynthesizeRoad(o).left_m, a.left_m);
  o.seed = 7;
  o.tracks = 1;
  EXPECT_EQ(SynthesizeRoad(o).left_m, a.left_m);  // left track independent of track count
}

TEST(Iso8608Test, CoherenceCorrelatesTracks) {
  SynthesisOptions o;
  o.road_class = 'C';
  o.n_min_cpm = 0.01;
  o.n_max_cpm = 0.2;
  o.amplitudes = Amplitudes::kFixed;  // each track keeps its variance exactly
  const double r_ind =
      signal::PearsonCorrelation(SynthesizeRoad(o).left_m, SynthesizeRoad(o).right_m);
  o.coherence_n_cpm = 1.0;  // rho > 0.8 over the whole band
  const RoadProfile r = SynthesizeRoad(o);
  EXPECT_LT(std::abs(r_ind), 0.3);
  EXPECT_GT(signal::PearsonCorrelation(r.left_m, r.right_m), 0.8);
  // Each track keeps its variance.
  EXPECT_NEAR(signal::Variance(r.right_m), signal::Variance(r.left_m),
              0.02 * signal::Variance(r.left_m));
}

// Random amplitudes: the same phases as fixed ones, Rayleigh moduli whose
// mean square is the fixed amplitude's square, so the expected variance is
// the band integral; one road's variance scatters about it.
TEST(Iso8608Test, RandomAmplitudesAreRayleighWithTheSamePower) {
  SynthesisOptions o;
  o.road_class = 'D';
  o.length_m = 2000;
  o.tracks = 1;
  const double target = SynthesisVariance(o);
  double mean = 0.0;
  const int seeds = 40;
  for (int seed = 1; seed <= seeds; ++seed) {
    o.seed = static_cast<std::uint64_t>(seed);
    o.amplitudes = Amplitudes::kRandom;
    const RoadProfile r = SynthesizeRoad(o);
    o.amplitudes = Amplitudes::kFixed;
    const RoadProfile f = SynthesizeRoad(o);
    EXPECT_NE(r.left_m, f.left_m);
    mean += signal::Variance(r.left_m.head(r.size() - 1)) / seeds;
  }
  // The variance of one road is dominated by the few longest waves (0.01
  // cycle/m upward, w = 2): measured over these 40 seeds its mean is within
  // 6 % of the target; 15 % leaves margin.
  EXPECT_NEAR(mean, target, 0.15 * target);
  // Per-bin power: the periodogram over one period is |c_k|^2 / 4 per side;
  // with Rayleigh moduli |c_k|^2 / a_k^2 is exponential with mean 1 (its
  // standard deviation is 1 too), with fixed ones exactly 1.
  o.seed = 5;
  o.amplitudes = Amplitudes::kRandom;
  const RoadProfile r = SynthesizeRoad(o);
  o.amplitudes = Amplitudes::kFixed;
  const RoadProfile f = SynthesizeRoad(o);
  std::vector<signal::Complex> zr(r.size() - 1), zf(r.size() - 1);
  for (Eigen::Index j = 0; j + 1 < r.size(); ++j) {
    zr[j] = r.left_m[j];
    zf[j] = f.left_m[j];
  }
  const auto cr = signal::Dft(zr, false), cf = signal::Dft(zf, false);
  double sum = 0.0, sq = 0.0;
  int bins = 0;
  for (size_t k = 100; k < 10000; ++k) {  // inside the band, away from its edges
    const double ratio = std::norm(cr[k]) / std::norm(cf[k]);
    sum += ratio;
    sq += ratio * ratio;
    ++bins;
  }
  const double m = sum / bins, sd = std::sqrt(sq / bins - m * m);
  EXPECT_NEAR(m, 1.0, 0.05);   // 9900 bins: standard error 0.01
  EXPECT_NEAR(sd, 1.0, 0.08);  // exponential: sd = mean
}

TEST(Iso8608Test, RandomAmplitudeCoherenceCorrelatesTracks) {
  SynthesisOptions o;
  o.road_class = 'C';
  o.n_min_cpm = 0.01;
  o.n_max_cpm = 0.2;
  o.coherence_n_cpm = 1.0;
  const RoadProfile r = SynthesizeRoad(o);
  EXPECT_GT(signal::PearsonCorrelation(r.left_m, r.right_m), 0.8);
}

TEST(Iso8608Test, FixedAmplitudesAreThePreviousSynthesis) {
  // The paper study's roads must not change: seed 101, class E, 1000 m,
  // 0.1..1 cycle/m, fixed amplitudes; the first samples as synthesised
  // before random amplitudes existed.
  SynthesisOptions o;
  o.road_class = 'E';
  o.n_min_cpm = 0.1;
  o.n_max_cpm = 1.0;
  o.seed = 101;
  o.amplitudes = Amplitudes::kFixed;
  const RoadProfile r = SynthesizeRoad(o);
  EXPECT_EQ(r.size(), 20001);
  EXPECT_EQ(r.left_m[0], kPaperRoad1Left0);
  EXPECT_EQ(r.right_m[1000], kPaperRoad1Right1000);
}

TEST(Iso8608Test, ValidatesOptions) {
  SynthesisOptions o;
  o.length_m = -5;
  EXPECT_THROW(o.Validate(), InputError);
  o = SynthesisOptions{};
  o.road_class = 'Q';
  EXPECT_THROW(o.Validate(), InputError);
  o = SynthesisOptions{};
  o.n_max_cpm = 11.0;  // above Nyquist at 0.05 m
  EXPECT_THROW(o.Validate(), InputError);
  o = SynthesisOptions{};
  o.tracks = 3;
  EXPECT_THROW(o.Validate(), InputError);
  o = SynthesisOptions{};
  o.gd_n0_m3 = 2.0;  // above the plausible range
  EXPECT_THROW(o.Validate(), InputError);
  o = SynthesisOptions{};
  o.length_m = 5e7;  // 1e9 samples
  EXPECT_THROW(o.Validate(), InputError);
  EXPECT_THROW(ParseAmplitudes("rayleigh"), InputError);
  EXPECT_EQ(ParseAmplitudes("fixed"), Amplitudes::kFixed);
  EXPECT_EQ(AmplitudesName(Amplitudes::kRandom), "random");
}

}  // namespace
}  // namespace roadprof::road
