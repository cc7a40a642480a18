#include "roadprof/signal/stats.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roadprof/common/error.h"

namespace roadprof::signal {
namespace {

TEST(StatsTest, PearsonCorrelation) {
  Vec a(5);
  a << 1, 2, 3, 4, 5;
  Vec b(5);
  b << 2, 4, 5, 4, 5;
  // Hand computation: da = -2..2, db = -2, 0, 1, 0, 1; sum da db = 6,
  // sum da^2 = 10, sum db^2 = 6 -> r = 6 / sqrt(60).
  EXPECT_NEAR(PearsonCorrelation(a, b), 6.0 / std::sqrt(60.0), 1e-15);
  EXPECT_NEAR(PearsonCorrelation(a, -3.0 * a + Vec::Constant(5, 7.0)), -1.0, 1e-15);
  // Invariant to offset and scale.
  EXPECT_NEAR(PearsonCorrelation(a, 10 * b + Vec::Constant(5, 3.0)), PearsonCorrelation(a, b),
              1e-14);
  EXPECT_TRUE(std::isnan(PearsonCorrelation(a, Vec::Constant(5, 1.0))));
  EXPECT_THROW(PearsonCorrelation(a, Vec::Zero(4)), InternalError);  // callers check sizes
}

TEST(StatsTest, RmsAndErrors) {
  Vec a(4);
  a << 1, -1, 1, -1;
  EXPECT_DOUBLE_EQ(Rms(a), 1.0);
  EXPECT_DOUBLE_EQ(Rms(a + Vec::Constant(4, 1.0)), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(Variance(a + Vec::Constant(4, 3.0)), 1.0);
  EXPECT_DOUBLE_EQ(RmsError(a, Vec::Zero(4)), 1.0);
  EXPECT_DOUBLE_EQ(RelativeRmsError(Vec::Zero(4), a), 1.0);
  EXPECT_DOUBLE_EQ(RelativeRmsError(a, a), 0.0);
}

TEST(StatsTest, FitLine) {
  const Vec x = Vec::LinSpaced(10, 0, 9);
  const Vec y = 3.0 * x + Vec::Constant(10, -2.0);
  const LineFit f = FitLine(x, y);
  EXPECT_NEAR(f.slope, 3.0, 1e-12);
  EXPECT_NEAR(f.intercept, -2.0, 1e-12);
  EXPECT_NEAR(f.r_squared, 1.0, 1e-12);
  EXPECT_THROW(FitLine(Vec::Constant(3, 1.0), Vec::Zero(3)), InternalError);
}

}  // namespace
}  // namespace roadprof::signal
