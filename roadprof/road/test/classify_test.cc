#include "roadprof/road/classify.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/road/iso8608.h"

namespace roadprof::road {
namespace {

// The round trip of the issue: every class, 10 seeds, 2 km, band 0.01..10,
// with both kinds of amplitudes. Measured over 100 seeds x 8 classes (build
// a loop like this one): with random amplitudes the worst |Gd/Gd_class - 1|
// is 0.057 with w fixed and 0.106 with w free, the worst |w - 2| 0.031
// (fixed amplitudes: 0.017, 0.028, 0.011); no class is ever wrong. The
// thresholds below (0.15, 0.1) leave a margin of 1.4x or more.
TEST(ClassifyTest, RoundTripEveryClassTenSeeds) {
  for (const Amplitudes amplitudes : {Amplitudes::kRandom, Amplitudes::kFixed}) {
    signal::WelchOptions welch;
    welch.segment_length = 4096;  // 204.8 m: 0.0049 cycle/m bins, 18 segments
    for (const IsoClass& c : IsoClasses()) {
      for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        SynthesisOptions o;
        o.road_class = c.letter;
        o.length_m = 2000;
        o.seed = seed;
        o.tracks = 1;
        o.amplitudes = amplitudes;
        const RoadProfile r = SynthesizeRoad(o);
        const signal::Spectrum p = signal::WelchPsd(r.left_m, 1.0 / r.spacing_m, welch);
        ClassFitOptions f;
        f.n_min_cpm = 0.02;
        f.n_max_cpm = 5.0;
        const ClassFit fixed = FitIsoClass(p, f);
        EXPECT_NEAR(fixed.gd_n0_m3, c.geometric_mean, 0.15 * c.geometric_mean)
            << c.letter << " seed " << seed;
        EXPECT_EQ(fixed.road_class, c.letter);
        f.fix_waviness = false;
        const ClassFit free = FitIsoClass(p, f);
        EXPECT_NEAR(free.waviness, 2.0, 0.1) << c.letter << " seed " << seed;
        EXPECT_NEAR(free.gd_n0_m3, c.geometric_mean, 0.15 * c.geometric_mean);
        EXPECT_EQ(free.road_class, c.letter);
      }
    }
  }
}

TEST(ClassifyTest, ExactPowerLawIsRecovered) {
  signal::Spectrum p;
  p.frequency = Vec::LinSpaced(200, 0.0, 2.0);
  p.density.resize(200);
  for (int k = 0; k < 200; ++k) p.density[k] = k ? IsoPsd(p.frequency[k], 1000e-6, 2.5) : 0.0;
  ClassFitOptions o;
  o.fix_waviness = false;
  const ClassFit f = FitIsoClass(p, o);
  EXPECT_NEAR(f.waviness, 2.5, 1e-12);
  EXPECT_NEAR(f.gd_n0_m3, 1000e-6, 1e-15);
  EXPECT_EQ(f.road_class, 'D');
  EXPECT_EQ(f.bins, 90);  // 0.1..1.0 on a 2/199 grid: bins 10..99
  EXPECT_NEAR(f.rms_log10_residual, 0.0, 1e-12);
}

TEST(ClassifyTest, RefusesAnEmptyBand) {
  signal::Spectrum p;
  p.frequency = Vec::LinSpaced(10, 0.0, 9.0);
  p.density = Vec::Ones(10);
  ClassFitOptions o;  // 0.1..1: only bin 1
  EXPECT_THROW(FitIsoClass(p, o), InputError);
}

}  // namespace
}  // namespace roadprof::road
