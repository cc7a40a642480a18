// The streaming estimator does no heap allocation per sample
// (roadprof/testing/allocation_counter.h counts malloc, which Eigen uses).
#include <gtest/gtest.h>

#include "roadprof/nn/narx.h"
#include "roadprof/nn/test/test_util.h"
#include "roadprof/testing/allocation_counter.h"

namespace roadprof::nn {
namespace {

TEST(AllocationTest, StreamingEstimatorDoesNotAllocatePerSample) {
  if (!roadprof::testing::AllocationCounter::CountsMalloc())
    GTEST_SKIP() << "malloc belongs to AddressSanitizer in this build";
  const NarxModel m = testutil::RandomModel(7, 4, {-2, 0, 1, 2}, {1, 2}, {6, 6}, 3);
  const Mat u = testutil::RandomInput(500, 7, 4).transpose();  // a sample contiguous
  NarxEstimator est(m);
  double y[4];
  // The counter works: an Eigen allocation (malloc) is seen.
  roadprof::testing::AllocationCounter counter;
  Vec probe(1000);
  ASSERT_GE(counter.Stop(), 1);
  counter.Restart();
  long got = 0;
  for (long t = 0; t < u.cols(); ++t) got += est.Push(u.col(t).data(), y);
  while (est.Flush(y)) ++got;
  EXPECT_EQ(counter.Stop(), 0);
  EXPECT_EQ(got, 500);
}

}  // namespace
}  // namespace roadprof::nn
