#include "roadprof/signal/filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/common/error.h"
#include "roadprof/common/rng.h"
#include "roadprof/common/units.h"

namespace roadprof::signal {
namespace {

double ButterworthMagnitude(int order, double f, double fc, double fs) {
  const double r = std::tan(kPi * f / fs) / std::tan(kPi * fc / fs);
  return 1.0 / std::sqrt(1.0 + std::pow(r, 2 * order));
}

TEST(FilterTest, ButterworthMatchesClosedFormMagnitude) {
  for (int order : {1, 2, 3, 4, 7}) {
    const SosFilter f = ButterworthLowPass(order, 80.0, 400.0);
    EXPECT_EQ(f.sections.size(), static_cast<std::size_t>((order + 1) / 2));
    EXPECT_NEAR(std::abs(SosResponse(f, 0.0)), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(SosResponse(f, 80.0)), 1.0 / std::sqrt(2.0), 1e-12);
    for (double fr : {5.0, 30.0, 79.0, 120.0, 190.0})
      EXPECT_NEAR(std::abs(SosResponse(f, fr)), ButterworthMagnitude(order, fr, 80.0, 400.0), 1e-12)
          << "order " << order << " f " << fr;
  }
}

TEST(FilterTest, CausalFilterOfSineHasTheDesignedGainAndPhase) {
  const double fs = 1000, f0 = 50;
  const SosFilter f = ButterworthLowPass(4, 60.0, fs);
  const int n = 4000;
  Vec x(n);
  for (int i = 0; i < n; ++i) x[i] = std::sin(2 * kPi * f0 * i / fs);
  const Vec y = FilterCausal(f, x);
  const std::complex<double> h = SosResponse(f, f0);
  for (int i = 2000; i < n; ++i)
    EXPECT_NEAR(y[i], std::abs(h) * std::sin(2 * kPi * f0 * i / fs + std::arg(h)), 1e-9);
}

TEST(FilterTest, FiltFiltIsZeroPhaseAndSquaresTheMagnitude) {
  const double fs = 400, f0 = 60;
  const SosFilter f = ButterworthLowPass(4, 80.0, fs);
  const int n = 4000;
  Vec x(n);
  for (int i = 0; i < n; ++i) x[i] = std::cos(2 * kPi * f0 * i / fs + 0.3);
  const Vec y = FiltFilt(f, x);
  const double g = std::norm(SosResponse(f, f0));
  ASSERT_LT(g, 0.95);  // the check below would not see a missing filter
  for (int i = 500; i < n - 500; ++i) EXPECT_NEAR(y[i], g * x[i], 1e-9);
}

TEST(FilterTest, FiltFiltPassesConstantsExactlyAndRampsInside) {
  const SosFilter f = ButterworthLowPass(4, 10.0, 400.0);
  const Vec c = Vec::Constant(300, 3.25);
  EXPECT_LT((FiltFilt(f, c) - c).cwiseAbs().maxCoeff(), 1e-12);
  // A zero-phase filter with unit DC gain passes a ramp away from the ends
  // (near them the steady-state start assumes a constant: a short transient).
  const Vec r = Vec::LinSpaced(600, -1.0, 2.0);
  EXPECT_LT((FiltFilt(f, r) - r).segment(200, 200).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(FilterTest, DecimateRemovesWhatWouldAliasAndKeepsThePassband) {
  // 400 Hz decimated by 2 to 200 Hz: 10 Hz passes, 150 Hz (would alias to
  // 50 Hz) is removed.
  const int n = 8000;
  Vec low(n), high(n);
  for (int i = 0; i < n; ++i) {
    low[i] = std::sin(2 * kPi * 10.0 * i / 400.0);
    high[i] = std::sin(2 * kPi * 150.0 * i / 400.0);
  }
  const Vec dl = Decimate(low, 2);
  const Vec dh = Decimate(high, 2);
  ASSERT_EQ(dl.size(), n / 2);
  for (int i = 100; i < n / 2 - 100; ++i) EXPECT_NEAR(dl[i], low[2 * i], 1e-4);
  EXPECT_LT(dh.segment(100, n / 2 - 200).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_EQ(Decimate(low, 1), low);
}

TEST(FilterTest, RefusesBadDesigns) {
  EXPECT_THROW(ButterworthLowPass(0, 10, 100), InputError);
  EXPECT_THROW(ButterworthLowPass(4, 50, 100), InputError);
  EXPECT_THROW(ButterworthLowPass(4, -1, 100), InputError);
  EXPECT_THROW(Decimate(Vec::Zero(10), 0), InputError);
}

}  // namespace
}  // namespace roadprof::signal

namespace roadprof::signal {
namespace {

TEST(FilterTest, FiltFiltColumnsEqualsFiltFiltOfEachColumn) {
  const SosFilter f = ButterworthLowPass(5, 30.0, 400.0);
  Rng rng(3);
  Mat x(500, 7);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.Normal();
  Mat y = x;
  FiltFiltColumns(f, y);
  for (int c = 0; c < 7; ++c)
    EXPECT_LT((y.col(c) - FiltFilt(f, x.col(c))).cwiseAbs().maxCoeff(), 1e-13);
}

}  // namespace
}  // namespace roadprof::signal
