#include "roadprof/field/distance.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/common/error.h"

namespace roadprof::field {
namespace {

TEST(DistanceTest, BinMeansOfALinearSignalAreItsValuesAtTheBinCentres) {
  // Uneven positions (changing speed); s = 3 + 2x is linear, so its bin mean
  // is exactly its value at the centre.
  const long n = 500;
  Vec x(n), s(n);
  double pos = 10;
  for (long k = 0; k < n; ++k) {
    x(k) = pos;
    s(k) = 3 + 2 * pos;
    pos += 0.02 + 0.03 * std::sin(0.05 * static_cast<double>(k)) * std::sin(0.05 * k);
  }
  const DistanceGrid g = GridInside(x, 0.1);
  ASSERT_GT(g.size, 10);
  EXPECT_GE(g.At(0) - 0.05, x(0) - 1e-12);
  EXPECT_LE(g.At(g.size - 1) + 0.05, x(n - 1) + 1e-12);
  const Mat m = ToDistance(x, s, g);
  for (long j = 0; j < g.size; ++j) EXPECT_NEAR(m(j, 0), 3 + 2 * g.At(j), 1e-9);
  // And back to the run's positions: linear interpolation of a linear signal.
  const Mat back = ToRunPositions(g, m, x);
  for (long k = 0; k < n; ++k)
    if (x(k) > g.At(0) && x(k) < g.At(g.size - 1)) {
      EXPECT_NEAR(back(k, 0), s(k), 1e-9);
    }
}

TEST(DistanceTest, RefusesDistanceThatDoesNotIncrease) {
  Vec x(3);
  x << 0, 1, 1;
  EXPECT_THROW(ToDistance(x, Vec::Ones(3), GridInside(x, 0.1)), InputError);
}

TEST(DistanceTest, BandIntegrateTwiceInvertsTheSecondDerivativeInBand) {
  // z = sin(2 pi x / 8): z'' = -(2 pi / 8)^2 z. In the band 0.025..2 cycle/m
  // (1/8 = 0.125 is well inside) the double integral of z'' is z.
  const long n = 8000;
  const double dx = 0.1, k = 2 * M_PI / 8;
  Mat curv(n, 1), z(n, 1);
  for (long j = 0; j < n; ++j) {
    z(j, 0) = std::sin(k * dx * static_cast<double>(j));
    curv(j, 0) = -k * k * z(j, 0);
  }
  const Mat back = BandIntegrate(curv, dx, 0.025, 2.0, 2);
  const Mat pass = BandIntegrate(z, dx, 0.025, 2.0, 0);
  // Away from the ends (the record is not periodic in the padded length).
  for (long j = 1000; j < n - 1000; ++j) {
    EXPECT_NEAR(back(j, 0), z(j, 0), 0.01);
    EXPECT_NEAR(pass(j, 0), z(j, 0), 0.01);
  }
}

TEST(DistanceTest, BandIntegrateOnceInvertsTheFirstDerivativeInBand) {
  // z = sin(2 pi x / 8): z' = k cos(k x); its single integral in band is z
  // (a sign or a quarter-wave error would show as -z or cos).
  const long n = 8000;
  const double dx = 0.1, k = 2 * M_PI / 8;
  Mat slope(n, 1);
  for (long j = 0; j < n; ++j) slope(j, 0) = k * std::cos(k * dx * static_cast<double>(j));
  const Mat back = BandIntegrate(slope, dx, 0.025, 2.0, 1);
  for (long j = 1000; j < n - 1000; ++j)
    EXPECT_NEAR(back(j, 0), std::sin(k * dx * static_cast<double>(j)), 0.01);
}

TEST(DistanceTest, BandPassRemovesWavesOutsideTheBand) {
  const long n = 8000;
  const double dx = 0.1;
  Mat hill(n, 1), ripple(n, 1);
  for (long j = 0; j < n; ++j) {
    const double x = dx * static_cast<double>(j);
    hill(j, 0) = std::sin(2 * M_PI * x / 400);     // 0.0025 cycle/m: a tenth of n_min
    ripple(j, 0) = std::sin(2 * M_PI * x / 0.25);  // 4 cycle/m: twice n_max
  }
  const Mat h = BandIntegrate(hill, dx, 0.025, 2.0, 0);
  const Mat r = BandIntegrate(ripple, dx, 0.025, 2.0, 0);
  double hmax = 0, rmax = 0;
  for (long j = 2000; j < n - 2000; ++j) {
    hmax = std::max(hmax, std::abs(h(j, 0)));
    rmax = std::max(rmax, std::abs(r(j, 0)));
  }
  // Butterworth 4th order one decade below: 1e-4; one octave above: 1/16.
  EXPECT_LT(hmax, 0.01);
  EXPECT_LT(rmax, 0.07);
  EXPECT_GT(rmax, 0.04);
}

}  // namespace
}  // namespace roadprof::field
