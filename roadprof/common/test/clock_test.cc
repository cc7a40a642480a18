#include "roadprof/common/clock.h"

#include <gtest/gtest.h>

#include <thread>

namespace roadprof {

TEST(ClockTest, SecondsSinceCountsElapsedTime) {
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double s = SecondsSince(t0);
  EXPECT_GE(s, 0.02);
  EXPECT_LT(s, 10.0);
  EXPECT_LT(SecondsSince(std::chrono::steady_clock::now()), s);
}

}  // namespace roadprof
