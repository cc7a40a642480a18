// The streaming estimator does no heap allocation per sample: malloc is
// interposed (glibc allows the program to define it; we forward to glibc's
// own allocator) and counted while samples are pushed.
#include <gtest/gtest.h>

#include <cstddef>

#include "roadprof/nn/narx.h"
#include "roadprof/nn/test/test_util.h"

namespace {
long g_mallocs = 0;
bool g_counting = false;
}  // namespace
// AddressSanitizer owns malloc; a second definition would break its
// bookkeeping, so under it the counter is left out and the test skipped.
#ifndef __SANITIZE_ADDRESS__
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (g_counting) ++g_mallocs;
  return __libc_malloc(n);
}
#endif

namespace roadprof::nn {
namespace {

TEST(AllocTest, StreamingEstimatorDoesNotAllocatePerSample) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "malloc belongs to AddressSanitizer in this build";
#endif
  const NarxModel m = testutil::RandomModel(7, 4, {-2, 0, 1, 2}, {1, 2}, {6, 6}, 3);
  const Mat u = testutil::RandomInput(500, 7, 4).transpose();  // a sample contiguous
  NarxEstimator est(m);
  double y[4];
  // The counter works: an allocation is seen.
  g_counting = true;
  Vec probe(1000);
  g_counting = false;
  ASSERT_GE(g_mallocs, 1);
  g_mallocs = 0;
  g_counting = true;
  long got = 0;
  for (long t = 0; t < u.cols(); ++t) got += est.Push(u.col(t).data(), y);
  while (est.Flush(y)) ++got;
  g_counting = false;
  EXPECT_EQ(got, 500);
  EXPECT_EQ(g_mallocs, 0);
}

}  // namespace
}  // namespace roadprof::nn
