// The field network fed a block of rows at a time (FieldStream) against
// EstimateField's blocks on the same run: the same rows, bit for bit.
#include <gtest/gtest.h>

#include <vector>

#include "roadprof/common/error.h"
#include "roadprof/field/field_model.h"
#include "roadprof/field/test/small_field_model.h"

namespace roadprof::field {
namespace {

TEST(FieldStreamTest, RowsEqualTheBlocksOfEstimateFieldBitForBit) {
  const FieldModel model = TrainSmallFieldModel().model;
  const vehicle::Run run = BlocksTestRun();
  const long n = run.t_s.size();
  FieldEstimateOptions blocks;
  blocks.block_points = 4096;
  const FieldEstimate whole = EstimateField(model, run, "run", blocks);
  ASSERT_GE(whole.blocks, 5);
  const double x0 = run.x_m(0), x1 = run.x_m(n - 1);
  ASSERT_TRUE(FieldStream::Blocks(model, x0, x1, blocks));
  for (const long block : std::vector<long>{1, 999, n}) {
    SCOPED_TRACE(block);
    Mat road(n, 4);
    Vec t(n), x(n);
    long next = 0;
    FieldStream s(
        model, x0, x1, "run",
        [&](long row, double ti, double xi, const double* z) {
          EXPECT_EQ(row, next);  // in order, each once
          ++next;
          t(row) = ti;
          x(row) = xi;
          for (int c = 0; c < 4; ++c) road(row, c) = z[c];
        },
        blocks);
    for (long k = 0; k < n; k += block) {
      const long m = std::min(block, n - k);
      s.Push(run.t_s.segment(k, m), run.acc.middleRows(k, m), run.speed_m_per_s.segment(k, m),
             run.x_m.segment(k, m));
    }
    const FieldEstimate e = s.Finish();
    EXPECT_EQ(next, n);
    EXPECT_EQ(road, whole.road_m);
    EXPECT_EQ(t, run.t_s);
    EXPECT_EQ(x, run.x_m);
    EXPECT_EQ(e.blocks, whole.blocks);
    EXPECT_EQ(e.margin_points, whole.margin_points);
    EXPECT_EQ(e.speed_min_m_per_s, whole.speed_min_m_per_s);
    EXPECT_EQ(e.speed_max_m_per_s, whole.speed_max_m_per_s);
    EXPECT_EQ(e.warning, whole.warning);
  }
}

}  // namespace
}  // namespace roadprof::field
