// What a sensor set estimates, and scoring only that: the estimate file's
// "estimated:" field, written by `estimate` on a sensor set, read back, and
// `evaluate` scoring the front wheels only when the rear is tied to the
// front, against the mean of the true tracks when only their mean is
// estimated; the seven channels unchanged (no field, four wheels).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "roadprof/io/csv.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/testing/cli.h"

namespace roadprof::score {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

const std::string kSensors = std::string(ROADPROF_DATA_DIR) + "/sensors/";

TEST(EstimatedTracksTest, TheFieldReadsBackAndAMalformedOneIsRefused) {
  for (const bool lr : {true, false})
    for (const bool rear : {true, false}) {
      const EstimatedTracks t{lr, rear};
      EXPECT_EQ(ParseEstimatedComment(EstimatedComment(t), "f"), t) << EstimatedComment(t);
    }
  EXPECT_FALSE(ParseEstimatedComment("sensors phone: estimated: left", "f").has_value());
  EXPECT_THROW(ParseEstimatedComment("estimated: tracks=both; rear=own", "f"), InputError);
  // The scored truth: the mean of the tracks under both wheels; two wheels when tied.
  Mat truth(2, 4);
  truth << 1, 3, 5, 7, 2, 4, 6, 8;
  const ScoredTracks s = ScoredTracksOf(truth, {false, false});
  EXPECT_EQ(s.wheels, (std::vector<int>{0, 1}));
  EXPECT_EQ(s.truth_m(0, 0), 2);
  EXPECT_EQ(s.truth_m(0, 1), 2);
  EXPECT_EQ(s.truth_m(1, 3), 7);
  EXPECT_EQ(ScoredTracksOf(truth, {}).truth_m, truth);
}

// Estimates a Kalman run of `set` (empty: the seven channels) and evaluates it.
struct Scored {
  std::vector<std::string> comments;
  nlohmann::json metrics;
  std::string out;
};
Scored EstimateAndEvaluate(const TempDir& dir, const std::string& set) {
  const std::string road = dir.File("road.csv"), run = dir.File("run.csv"),
                    est = dir.File("est.csv"), json = dir.File("m.json");
  EXPECT_EQ(
      RunCli({"road", "--class", "C", "--length", "300", "--seed", "4", "--out", road}).exit_code,
      0);
  std::vector<std::string> sim = {"simulate", "--road", road, "--speed", "20", "--out", run};
  std::vector<std::string> estimate = {"estimate", "--method", "kalman", "--class", "C",
                                       "--data",   run,        "--out",  est};
  if (!set.empty()) {
    sim.insert(sim.end(), {"--sensors", set});
    estimate.insert(estimate.end(), {"--sensors", set});
  }
  EXPECT_EQ(RunCli(sim).exit_code, 0);
  const auto e = RunCli(estimate);
  EXPECT_EQ(e.exit_code, 0) << e.err;
  const auto v = RunCli({"evaluate", "--truth", run, "--estimate", est, "--skip-m", "40", "--band",
                         "0.1,2", "--json", json});
  EXPECT_EQ(v.exit_code, 0) << v.err;
  return {io::ReadCsv(est).comments, nlohmann::json::parse(Slurp(json)), v.out + v.err};
}

bool Has(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

TEST(EstimatedTracksTest, EvaluateScoresOnlyWhatAOneBodyPointSetEstimates) {
  {  // The seven channels: no field, every wheel.
    TempDir dir;
    const Scored s = EstimateAndEvaluate(dir, "");
    EXPECT_FALSE(Has(s.comments, "estimated: tracks="));
    EXPECT_EQ(s.metrics["wheels"].size(), 4u);
    EXPECT_FALSE(s.metrics.contains("estimated"));
  }
  {  // The four axles: both tracks, each axle its own.
    TempDir dir;
    const Scored s = EstimateAndEvaluate(dir, kSensors + "axles4.toml");
    EXPECT_TRUE(Has(s.comments, "estimated: tracks=left,right; rear=own"));
    EXPECT_EQ(s.metrics["wheels"].size(), 4u);
  }
  {  // The phone: left and right (a roll gyro), the rear tied: the front wheels scored.
    TempDir dir;
    const Scored s = EstimateAndEvaluate(dir, kSensors + "phone.toml");
    EXPECT_TRUE(Has(s.comments, "estimated: tracks=left,right; rear=tied"));
    ASSERT_EQ(s.metrics["wheels"].size(), 2u);
    EXPECT_TRUE(s.metrics["wheels"].contains("fl"));
    EXPECT_TRUE(s.metrics["wheels"].contains("fr"));
    EXPECT_NE(s.out.find("scored as the estimate says"), std::string::npos) << s.out;
  }
  {  // One accelerometer on the body: the mean of the tracks, scored against the true mean.
    TempDir dir;
    const std::string one = dir.Write("one.toml", R"(name = "one_accelerometer"
[[sensor]]
column = "acc_z"
kind = "accelerometer"
mount = "body"
axis = "z"
x_m = 0.6
y_m = 0.15
noise_rms = 0.05
)");
    const Scored s = EstimateAndEvaluate(dir, one);
    EXPECT_TRUE(Has(s.comments, "estimated: tracks=mean; rear=tied"));
    ASSERT_EQ(s.metrics["wheels"].size(), 2u);
    // Estimate and truth are the same mean under both wheels: the same scores.
    EXPECT_EQ(s.metrics["wheels"]["fl"]["time_correlation"],
              s.metrics["wheels"]["fr"]["time_correlation"]);
    EXPECT_EQ(s.metrics["wheels"]["fl"]["rms_error_m"], s.metrics["wheels"]["fr"]["rms_error_m"]);
    EXPECT_TRUE(s.metrics.contains("estimated"));
  }
}

}  // namespace
}  // namespace roadprof::score
