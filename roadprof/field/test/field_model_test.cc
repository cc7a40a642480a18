#include "roadprof/field/field_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "roadprof/common/error.h"
#include "roadprof/field/survey.h"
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

vehicle::Run Drive(const char* road_class, std::uint64_t seed, double speed, double length_m) {
  road::SynthesisOptions s;
  s.road_class = road_class[0];
  s.length_m = length_m;
  s.seed = seed;
  const road::RoadProfile road = road::SynthesizeRoad(s);
  vehicle::SimulationOptions o;
  o.speed_m_per_s = speed;
  return vehicle::Simulate(vehicle::DefaultJeep(), road, o);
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
  const vehicle::Run a = Drive("C", 11, 12, 500), b = Drive("D", 12, 26, 600);
  const vehicle::Run test = Drive("C", 13, 19, 500);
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
  const vehicle::Run fast = Drive("C", 14, 32, 400);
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
