#include "roadprof/signal/welch.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/common/units.h"
#include "roadprof/signal/fft.h"
#include "roadprof/signal/stats.h"

namespace roadprof::signal {
namespace {

Vec WhiteNoise(Eigen::Index n, std::uint64_t seed, double sigma) {
  Rng rng(seed);
  Vec x(n);
  for (Eigen::Index i = 0; i < n; ++i) x[i] = sigma * rng.Normal();
  return x;
}

TEST(FftTest, BluesteinMatchesDirectDft) {
  for (int n : {7, 11, 97, 128, 210, 1009}) {
    std::vector<Complex> x(n);
    Rng rng(n);
    for (auto& v : x) v = {rng.Normal(), rng.Normal()};
    for (bool inverse : {false, true}) {
      const auto y = Dft(x, inverse);
      const double sign = inverse ? 1.0 : -1.0;
      for (int k : {0, 1, n / 3, n - 1}) {
        Complex ref(0, 0);
        for (int j = 0; j < n; ++j)
          ref += x[j] * std::polar(1.0, sign * 2.0 * kPi *
                                            static_cast<double>(static_cast<long>(j) * k % n) / n);
        EXPECT_NEAR(std::abs(y[k] - ref), 0.0, 1e-9 * n) << "n=" << n << " k=" << k;
      }
    }
  }
  EXPECT_TRUE(IsSmoothLength(20000));
  EXPECT_FALSE(IsSmoothLength(1009));
}

TEST(WelchTest, ParsevalOnWhiteNoise) {
  const double fs = 200.0, sigma = 0.7;
  for (Window w : {Window::kHann, Window::kHamming, Window::kRectangular}) {
    const Vec x = WhiteNoise(200000, 3, sigma);
    WelchOptions o;
    o.segment_length = 1000;  // not a power of two on purpose
    o.window = w;
    const Spectrum p = WelchPsd(x, fs, o);
    ASSERT_EQ(p.size(), 501);
    EXPECT_NEAR(p.frequency[500], 100.0, 1e-9);
    const double power = p.density.sum() * p.resolution();
    EXPECT_NEAR(power, Variance(x), 0.01 * Variance(x)) << WindowName(w);
    // Flat at sigma^2 / (fs/2) (one-sided).
    const double level = sigma * sigma / (fs / 2.0);
    EXPECT_NEAR(p.density.segment(10, 480).mean(), level, 0.02 * level);
  }
}

TEST(WelchTest, ParsevalWithOddAndPrimeSegments) {
  // Odd lengths have no Nyquist bin; 997 is prime (Bluestein path).
  const Vec x = WhiteNoise(100000, 9, 2.0);
  for (int len : {999, 997}) {
    WelchOptions o;
    o.segment_length = len;
    const Spectrum p = WelchPsd(x, 10.0, o);
    EXPECT_EQ(p.size(), len / 2 + 1);
    EXPECT_NEAR(p.density.sum() * p.resolution(), Variance(x), 0.015 * Variance(x)) << len;
  }
}

TEST(FftTest, PlanIsReusable) {
  DftPlan plan(97, false);
  std::vector<Complex> x(97, {0.0, 0.0}), y;
  x[1] = {1.0, 0.0};
  plan.Execute(x, y);
  plan.Execute(x, y);  // same answer the second time
  for (int k = 0; k < 97; ++k)
    EXPECT_NEAR(std::abs(y[k] - std::polar(1.0, -2 * kPi * k / 97)), 0.0, 1e-12);
  EXPECT_THROW(plan.Execute(std::vector<Complex>(5), y), InternalError);
}

TEST(WelchTest, SinusoidPowerInTheRightBin) {
  const double fs = 100.0, f0 = 12.5, a = 2.0;  // f0 on bin 128 of 1024
  const Eigen::Index n = 50000;
  Vec x(n);
  for (Eigen::Index i = 0; i < n; ++i) x[i] = a * std::sin(2 * kPi * f0 * i / fs + 0.3);
  WelchOptions o;
  o.segment_length = 1024;
  const Spectrum p = WelchPsd(x, fs, o);
  Eigen::Index kmax;
  p.density.maxCoeff(&kmax);
  EXPECT_EQ(kmax, 128);  // 12.5 Hz / (100/1024 Hz)
  EXPECT_NEAR(p.frequency[kmax], f0, p.resolution() / 2);
  EXPECT_NEAR(p.BandPower(f0 - 1.0, f0 + 1.0), a * a / 2, 1e-3 * a * a / 2);
}

TEST(WelchTest, SpatialUnits) {
  // spacing 0.05 m -> sample rate 20 /m -> bins up to 10 cycle/m.
  const Vec x = WhiteNoise(8192, 5, 1e-3);
  WelchOptions o;
  o.segment_length = 2048;
  const Spectrum p = WelchPsd(x, 1.0 / 0.05, o);
  EXPECT_NEAR(p.frequency[p.size() - 1], 10.0, 1e-12);
  EXPECT_NEAR(p.resolution(), 20.0 / 2048, 1e-15);
  EXPECT_EQ(p.segments, 7);  // (8192 - 2048) / 1024 + 1
}

TEST(WelchTest, DetrendRemovesMeanAndLine) {
  Vec x = Vec::LinSpaced(4096, 5.0, 9.0);
  WelchOptions o;
  o.segment_length = 512;
  o.detrend = Detrend::kLinear;
  EXPECT_LT(WelchPsd(x, 1.0, o).density.maxCoeff(), 1e-20);
  o.detrend = Detrend::kMean;
  EXPECT_GT(WelchPsd(x, 1.0, o).density.maxCoeff(), 1e-3);
}

TEST(WelchTest, SpectrumCorrelation) {
  WelchOptions o;
  o.segment_length = 256;
  Vec x = WhiteNoise(20000, 1, 1.0);
  for (Eigen::Index i = 1; i < x.size(); ++i) x[i] += 0.9 * x[i - 1];  // red spectrum
  const Spectrum a = WelchPsd(x, 1.0, o);
  Spectrum b = a;
  b.density *= 7.0;  // a scaled copy correlates perfectly both ways
  EXPECT_NEAR(SpectrumCorrelation(a, b, 0.01, 0.5, true), 1.0, 1e-12);
  EXPECT_NEAR(SpectrumCorrelation(a, b, 0.01, 0.5, false), 1.0, 1e-12);
  const Spectrum w = WelchPsd(WhiteNoise(20000, 2, 1.0), 1.0, o);  // flat vs red
  EXPECT_LT(SpectrumCorrelation(a, w, 0.01, 0.5, true), 0.5);
  Spectrum c = a;
  c.frequency *= 2.0;
  EXPECT_THROW(SpectrumCorrelation(a, c, 0.01, 0.5, true), InternalError);
  EXPECT_THROW(SpectrumCorrelation(a, b, 0.2, 0.201, true), InputError);
}

TEST(WelchTest, ValidatesOptions) {
  WelchOptions o;
  o.overlap = 1.0;
  EXPECT_THROW(o.Validate(), InputError);
  o = WelchOptions{};
  o.segment_length = 4;
  EXPECT_THROW(o.Validate(), InputError);
  EXPECT_THROW(WelchPsd(Vec::Zero(100), 1.0, WelchOptions{}), InputError);
  EXPECT_THROW(WelchPsd(Vec::Zero(10000), 0.0, WelchOptions{}), InputError);
  EXPECT_THROW(ParseWindow("kaiser"), InputError);
  EXPECT_EQ(ParseWindow("hamming"), Window::kHamming);
}

}  // namespace
}  // namespace roadprof::signal
