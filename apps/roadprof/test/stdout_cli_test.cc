// Data on stdout stays clean: with `--out -` (or `evaluate --json -`) the
// summary lines go to stderr, so the output can be piped; and `evaluate`
// reads the estimate file's open-loop field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "roadprof/io/csv.h"
#include "roadprof/score/estimate_file.h"
#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::TempDir;

class StdoutCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(RunCli({"road", "--class", "D", "--length", "200", "--seed", "5", "--out", road_})
                  .exit_code,
              0);
    ASSERT_EQ(RunCli({"simulate", "--road", road_, "--speed", "20", "--out", run_}).exit_code, 0);
  }
  TempDir dir_;
  const std::string road_ = dir_.File("road.csv"), run_ = dir_.File("run.csv");
};

TEST_F(StdoutCliTest, SimulateToStdoutIsCleanCsv) {
  const auto r = RunCli({"simulate", "--road", road_, "--speed", "20", "--out", "-"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable t = io::ParseCsv(r.out, "stdout");
  EXPECT_TRUE(t.Has("acc_fl"));
  EXPECT_NE(r.err.find("samples"), std::string::npos) << r.err;
}

TEST_F(StdoutCliTest, EstimateToStdoutIsCleanCsvAndTheSummaryGoesToStderr) {
  const auto r = RunCli({"estimate", "--method", "kalman", "--data", run_, "--out", "-"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable t = io::ParseCsv(r.out, "stdout");  // throws on a stray line
  EXPECT_TRUE(t.Has("road_rr"));
  EXPECT_EQ(r.out.find("estimated"), std::string::npos);
  EXPECT_NE(r.err.find("estimated"), std::string::npos) << r.err;
  // To a file, the summary stays on stdout (as before).
  const auto f =
      RunCli({"estimate", "--method", "kalman", "--data", run_, "--out", dir_.File("e.csv")});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_NE(f.out.find("estimated"), std::string::npos) << f.out;
}

TEST_F(StdoutCliTest, EvaluateJsonToStdoutIsCleanAndReadsTheOpenLoopField) {
  const std::string est = dir_.File("e.csv");
  ASSERT_EQ(RunCli({"estimate", "--method", "kalman", "--data", run_, "--out", est}).exit_code, 0);
  const auto r = RunCli({"evaluate", "--truth", run_, "--estimate", est, "--json", "-"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws on the table
  EXPECT_EQ(j["format"], "roadprof.metrics");
  EXPECT_NE(r.err.find("r_time"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("open-loop"), std::string::npos) << r.err;
  // The same estimate marked open loop by the field: evaluate warns.
  score::EstimateFile f = score::ReadEstimateFile(est);
  f.open_loop = true;
  score::WriteEstimateFile(dir_.File("open.csv"), f);
  const auto o = RunCli({"evaluate", "--truth", run_, "--estimate", dir_.File("open.csv")});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.err.find("open-loop diagnostic"), std::string::npos) << o.err;
  EXPECT_NE(o.out.find("r_time"), std::string::npos) << o.out;
}

}  // namespace
}  // namespace roadprof::study
