// The estimate file's one reader and writer (estimate_file.h) and the truth
// under an estimate (evaluation.h).
#include "roadprof/score/evaluation.h"

#include <gtest/gtest.h>

#include "roadprof/common/error.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/profile.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/score/run_identity.h"
#include "roadprof/testing/cli.h"

namespace roadprof::score {
namespace {

using roadprof::testing::TempDir;

// n rows at 0.1 m, heights a known function of the row.
EstimateFile MakeEstimate(int n) {
  EstimateFile f;
  f.t_s = Vec::LinSpaced(n, 0, (n - 1) * 0.01);
  f.x_m = Vec::LinSpaced(n, 5, 5 + (n - 1) * 0.1);
  f.channels = {"road_fl", "road_fr", "road_rl", "road_rr"};
  f.road_m.resize(n, 4);
  for (int i = 0; i < n; ++i) f.road_m.row(i) << 0.001 * i, -0.001 * i, 0.002 * i, 0.5;
  f.comments = {"made by a test"};
  RunIdentity id;
  id.channels = {"acc_fl"};
  id.rows = n;
  id.hash = 12345;
  f.run = id;
  f.road = RoadIdentity{9, 678};
  return f;
}

TEST(EstimateFileTest, RoundTripsEveryField) {
  TempDir dir;
  for (bool open_loop : {false, true}) {
    EstimateFile f = MakeEstimate(20);
    f.open_loop = open_loop;
    WriteEstimateFile(dir.File("e.csv"), f);
    const EstimateFile g = ReadEstimateFile(dir.File("e.csv"));
    EXPECT_EQ(g.t_s, f.t_s);
    EXPECT_EQ(g.x_m, f.x_m);
    EXPECT_EQ(g.road_m, f.road_m);
    EXPECT_EQ(g.channels, f.channels);
    EXPECT_EQ(g.comments, f.comments);  // the fields are not comments
    ASSERT_TRUE(g.run.has_value());
    EXPECT_EQ(g.run->hash, 12345u);
    ASSERT_TRUE(g.road.has_value());
    EXPECT_EQ(g.road->hash, 678u);
    EXPECT_EQ(g.road->rows, 9);
    EXPECT_EQ(g.open_loop, open_loop);
    EXPECT_EQ(g.LineOf(0), g.header_line + 1);
  }
}

TEST(EstimateFileTest, OlderFilesReadAsClosedLoopUnlessTheySaidOpenLoop) {
  TempDir dir;
  const std::string header = "t_s,x_m,road_fl,road_fr,road_rl,road_rr\n0,0,0,0,0,0\n";
  const EstimateFile old = ReadEstimateFile(dir.Write(
      "old.csv", "# roadprof estimate: model m.json\n# closed loop: estimated\n" + header));
  EXPECT_FALSE(old.open_loop);
  EXPECT_FALSE(old.run.has_value());
  EXPECT_FALSE(old.run_identity_malformed);
  const EstimateFile old_open =
      ReadEstimateFile(dir.Write("old_open.csv",
                                 "# roadprof estimate: model m.json\n# OPEN LOOP DIAGNOSTIC: the "
                                 "TRUE road_* columns of the data were fed back\n" +
                                     header));
  EXPECT_TRUE(old_open.open_loop);
  // A closed-loop comment that merely mentions open loop is not the field.
  EXPECT_FALSE(
      ReadEstimateFile(dir.Write("mention.csv", "# trained open loop only\n" + header)).open_loop);
}

TEST(EstimateFileTest, RefusesAMissingRoadColumnOrXNamingTheFile) {
  TempDir dir;
  const std::string p = dir.Write("e.csv", "t_s,x_m,road_fl,road_fr,road_rl\n0,0,0,0,0\n");
  EXPECT_THROW(ReadEstimateFile(p), InputError);
  const std::string q = dir.Write("q.csv", "t_s,road_fl,road_fr,road_rl,road_rr\n0,0,0,0,0\n");
  EXPECT_EQ(ReadEstimateFile(q).x_m.size(), 0);
  try {
    ReadEstimateFile(q, /*require_x_m=*/true);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, q);
    EXPECT_EQ(e.where().field, "x_m");
  }
}

TEST(EvaluationTest, TruthFromARoadFileIsInterpolatedUnderEachWheel) {
  TempDir dir;
  road::RoadProfile road;
  road.spacing_m = 0.05;
  road.x0_m = 0;
  const int n = 400;
  road.left_m = Vec::LinSpaced(n, 0, (n - 1) * 0.05);  // height = x
  road.right_m = -road.left_m;
  road::WriteRoadCsv(dir.File("road.csv"), road);
  EstimateFile est = MakeEstimate(50);
  est.road = RoadIdentityOf(road);
  const Truth t = TruthAt(dir.File("road.csv"), est, /*wheelbase_m=*/2.0);
  ASSERT_EQ(t.road_m.rows(), 50);
  EXPECT_TRUE(t.warnings.empty());
  for (int i = 0; i < 50; ++i) {
    EXPECT_NEAR(t.road_m(i, 0), est.x_m[i], 1e-9);
    EXPECT_NEAR(t.road_m(i, 1), -est.x_m[i], 1e-9);
    EXPECT_NEAR(t.road_m(i, 2), est.x_m[i] - 2.0, 1e-9);
    EXPECT_NEAR(t.road_m(i, 3), 2.0 - est.x_m[i], 1e-9);
  }
  // A position off the road is the estimate's fault, at its line (the
  // first row: x = 5 m puts the rear wheels at -5 m).
  try {
    TruthAt(dir.File("road.csv"), est, /*wheelbase_m=*/10.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, est.LineOf(0));
    EXPECT_EQ(e.where().field, "x_m");
  }
  // Another road's heights: refused; no road identity: a warning.
  est.road->hash ^= 1;
  EXPECT_THROW(TruthAt(dir.File("road.csv"), est, 2.0), InputError);
  est.road.reset();
  const Truth w = TruthAt(dir.File("road.csv"), est, 2.0);
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_NE(w.warnings[0].find("records no road identity"), std::string::npos) << w.warnings[0];
}

TEST(EvaluationTest, TruthFromARunFileMustBeTheEstimatesRun) {
  TempDir dir;
  const int n = 30;
  Mat run = Mat::Zero(n, 13);
  for (int i = 0; i < n; ++i) run.row(i).head(7) << i * 0.01, 5 + i * 0.1, 0.1 * i, 1, 2, 3, 4;
  const std::string path = dir.File("run.csv");
  io::WriteCsv(path,
               {"t_s", "x_m", "acc_fl", "road_fl", "road_fr", "road_rl", "road_rr", "acc_fr",
                "acc_rl", "acc_rr", "acc_bounce", "acc_pitch", "acc_roll"},
               run);
  EstimateFile est = MakeEstimate(n);
  est.run->hash = HashColumns(run.col(2));
  const Truth t = TruthAt(path, est, 2.0);
  EXPECT_TRUE(t.warnings.empty());
  EXPECT_EQ(t.road_m, run.middleCols(3, 4));
  // Another run's accelerations: refused.
  est.run->hash ^= 1;
  EXPECT_THROW(TruthAt(path, est, 2.0), InputError);
  // No identity: scored, with a warning that it could not be checked.
  est.run.reset();
  const Truth w = TruthAt(path, est, 2.0);
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_NE(w.warnings[0].find("records no run identity"), std::string::npos) << w.warnings[0];
  // Other rows: refused.
  EXPECT_THROW(TruthAt(path, MakeEstimate(n - 1), 2.0), InputError);
}

TEST(EvaluationTest, MetricsJsonHoldsEveryWheelAndTheMeans) {
  WheelScores ws;
  ws.wheels.resize(2);
  ws.wheels[0].wheel = "fl";
  ws.wheels[1].wheel = "fr";
  ws.mean_time_correlation = 0.75;
  ws.spacing_m = 0.15;
  ScoreOptions so;
  so.band_min_cycle_per_m = 0.2;
  const nlohmann::json j = MetricsJson("run.csv", "est.csv", so, 30, ws);
  EXPECT_EQ(j["format"], "roadprof.metrics");
  EXPECT_EQ(j["truth"], "run.csv");
  EXPECT_EQ(j["band_cycle_per_m"][0], 0.2);
  EXPECT_EQ(j["skip_m"], 30.0);
  EXPECT_TRUE(j["wheels"].contains("fr"));
  EXPECT_EQ(j["mean"]["time_correlation"], 0.75);
  EXPECT_TRUE(j["mean"]["iri_true_m_per_km"].is_null());  // NaN: not computed
}

}  // namespace
}  // namespace roadprof::score
