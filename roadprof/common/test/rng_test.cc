#include "roadprof/common/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace roadprof {

TEST(RngTest, SameSeedSameStream) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    differs |= x != c.Normal();
  }
  EXPECT_TRUE(differs);
}

TEST(RngTest, MomentsOfUniformAndNormal) {
  Rng rng(7);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = rng.Normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.02);
}

TEST(RngTest, DerivedSeedsDiffer) {
  // 100 seeds x 100 streams, neighbours included: 10 000 distinct seeds,
  // none equal to the seed it came from.
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 100; ++seed)
    for (std::uint64_t stream = 0; stream < 100; ++stream) {
      const std::uint64_t d = Rng::Derive(seed, stream);
      EXPECT_TRUE(seen.insert(d).second) << seed << "/" << stream;
      EXPECT_NE(d, seed);
    }
  EXPECT_EQ(seen.size(), 10000u);
}

TEST(RngTest, DerivedSeedsAreAFunctionOfTheirArguments) {
  EXPECT_EQ(Rng::Derive(5, 3), Rng::Derive(5, 3));
  Rng a(Rng::Derive(5, 3)), b(Rng::Derive(5, 3));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.NextU64(), b.NextU64());
}

}  // namespace roadprof
