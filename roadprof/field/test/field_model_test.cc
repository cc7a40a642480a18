#include "roadprof/field/field_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "roadprof/common/error.h"
#include "roadprof/field/survey.h"
#include "roadprof/field/test/small_field_model.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/vehicle/params.h"

namespace roadprof::field {
namespace {

// Seed offset for the trained thresholds (as nn/test/test_util.h):
//   for k in 0 1 2 3; do ROADPROF_TEST_SEED_OFFSET=$k build/roadprof/field/field_test; done
std::uint64_t SeedOffset() {
  const char* s = std::getenv("ROADPROF_TEST_SEED_OFFSET");
  return s ? std::strtoull(s, nullptr, 10) : 0;
}

double InBandCorrelation(const FieldEstimate& e, const vehicle::Run& run, const TargetBand& b,
                         long wheel) {
  const Mat truth = BandIntegrate(ToDistance(run.x_m, run.road, e.grid), b.spacing_m,
                                  b.band_min_cycle_per_m, b.band_max_cycle_per_m, 0);
  const Mat est = BandIntegrate(e.road_on_grid_m, b.spacing_m, b.band_min_cycle_per_m,
                                b.band_max_cycle_per_m, 0);
  const long skip = 400, n = e.grid.size - 2 * skip;
  const Vec a =
      truth.col(wheel).segment(skip, n).array() - truth.col(wheel).segment(skip, n).mean();
  const Vec c = est.col(wheel).segment(skip, n).array() - est.col(wheel).segment(skip, n).mean();
  return a.dot(c) / std::sqrt(a.squaredNorm() * c.squaredNorm());
}

TEST(FieldModelTest, OneNetworkEstimatesARoadItNeverSawAtASpeedBetweenItsTrainingSpeeds) {
  const vehicle::Run a = JeepDrive('C', 11, 12, 500), b = JeepDrive('D', 12, 26, 600);
  const vehicle::Run test = JeepDrive('C', 13, 19, 500);
  FieldTrainOptions o;
  o.narx.hidden = {6};
  o.narx.input_delays = {-10, -5, 0, 5, 10};
  o.narx.feedback_delays = {};
  o.narx.epochs = 40;
  o.narx.seed = 1 + SeedOffset();
  const FieldTrainResult r = TrainField({&a, &b}, {"a", "b"}, o);
  EXPECT_TRUE(r.network.healthy);
  EXPECT_NEAR(r.model.speed_min_m_per_s, 12, 0.01);
  EXPECT_NEAR(r.model.speed_max_m_per_s, 26, 0.01);
  const FieldEstimate e = EstimateField(r.model, test, "test");
  EXPECT_TRUE(e.warning.empty());
  double mean = 0;
  for (long w = 0; w < 4; ++w) mean += InBandCorrelation(e, test, o.band, w) / 4;
  std::printf("in-band r %.3f\n", mean);
  // Measured over ROADPROF_TEST_SEED_OFFSET 0..3: 0.982-0.986.
  EXPECT_GT(mean, 0.9);
  ASSERT_EQ(e.road_m.rows(), test.t_s.size());

  // Outside the trained speeds: a warning.
  const vehicle::Run fast = JeepDrive('C', 14, 32, 400);
  EXPECT_FALSE(EstimateField(r.model, fast, "fast").warning.empty());

  // The model file round-trips.
  const std::string path = ::testing::TempDir() + "/field_model_test.json";
  SaveField(path, r.model);
  EXPECT_TRUE(IsFieldModelFile(path));
  const FieldModel back = LoadField(path);
  EXPECT_EQ(back.network.weights, r.model.network.weights);
  EXPECT_EQ(EstimateField(back, test, "test").road_m, e.road_m);
  std::filesystem::remove(path);

  // The survey of the estimate: one class and one IRI per 100 m and track.
  SurveyOptions so;
  const auto segs = SurveyRunEstimate(test.x_m, e.road_m, 0.1, so);
  // Segments at round chainages: 100-200, 200-300, 300-400 inside x = 2.3..500 m, 2 tracks.
  EXPECT_EQ(segs.size(), 6u);
  EXPECT_EQ(segs.front().start_m, 100);
  for (const auto& s : segs) EXPECT_GT(s.iri_m_per_km, 0);
}

}  // namespace
}  // namespace roadprof::field

namespace roadprof::field {
namespace {

// A long run in blocks against the whole run in one DFT: the blocks'
// margin is the band operator's support at block_tolerance (1e-7 of its L1
// norm) plus the network's delays and the wheelbase. Measured (seed 21, a
// 2.5 km drive at 10-28 m/s, 7 blocks of 4096 grid points): max difference
// 4.6e-10-1.1e-9 of the estimate's RMS beyond 300 m of the run's ends
// (threshold 1e-7; 2e-8 beyond 200 m, 2e-5 beyond 100 m), 0.013 within
// 15 m of them (threshold 0.05), where the whole run's DFT wraps.
TEST(FieldModelTest, BlocksMatchTheWholeRun) {
  const FieldTrainResult r = TrainSmallFieldModel();
  const vehicle::Run run = BlocksTestRun();
  FieldEstimateOptions whole;
  whole.block_points = 1L << 24;
  FieldEstimateOptions blocks;
  blocks.block_points = 4096;
  const FieldEstimate x = EstimateField(r.model, run, "run", whole);
  const FieldEstimate y = EstimateField(r.model, run, "run", blocks);
  EXPECT_EQ(x.blocks, 0);
  EXPECT_GE(y.blocks, 5);
  ASSERT_EQ(x.road_m.rows(), y.road_m.rows());
  // Beyond 300 m of the run's ends, and everywhere: the whole-run DFT wraps
  // its record circularly over 80 m of zeros, so its first and last tens
  // of metres are not the blocks' (nor the road's: training drops skip_m).
  double inner = 0, all = 0;
  const double x0 = run.x_m(0), x1 = run.x_m(run.x_m.size() - 1);
  for (int w = 0; w < 4; ++w) {
    const double rms =
        std::sqrt(x.road_m.col(w).squaredNorm() / static_cast<double>(x.road_m.rows()));
    const Vec d = (x.road_m.col(w) - y.road_m.col(w)).cwiseAbs() / rms;
    all = std::max(all, d.maxCoeff());
    for (long k = 0; k < d.size(); ++k)
      if (run.x_m(k) > x0 + 300 && run.x_m(k) < x1 - 300) inner = std::max(inner, d(k));
  }
  std::printf(
      "%ld blocks, margin %ld points: max difference %.3g of the RMS beyond 300 m of "
      "the ends, %.3g everywhere\n",
      y.blocks, y.margin_points, inner, all);
  EXPECT_LT(inner, 1e-7);
  EXPECT_LT(all, 0.05);
  EXPECT_EQ(x.speed_on_grid.size(), y.speed_on_grid.size());
  EXPECT_LT((x.speed_on_grid - y.speed_on_grid).cwiseAbs().maxCoeff(), 1e-9);
}

// The support grows as the band's low corner falls (its impulse response
// decays as exp(-2 pi n_min sin(pi/8) x)) and with the tolerance.
TEST(FieldModelTest, BandSupportFollowsTheLowCorner) {
  const long p = BandSupportPoints(0.1, 0.025, 2.0, 2, 1e-7);
  const long q = BandSupportPoints(0.1, 0.05, 2.0, 2, 1e-7);
  const long r = BandSupportPoints(0.1, 0.025, 2.0, 2, 1e-4);
  std::printf("support %ld, %ld, %ld points\n", p, q, r);
  EXPECT_GT(p, q);
  EXPECT_GT(p, r);
  EXPECT_NEAR(static_cast<double>(p) / static_cast<double>(q), 2.0, 0.3);
}

}  // namespace
}  // namespace roadprof::field
