// What the tool says when it refuses, through the binary: the option or key
// the user typed (not a struct field), what is wrong (not a consequence of
// it), and numbers in a short %g form.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "roadprof/testing/cli.h"

namespace roadprof::cli {
namespace {

using testing::CliResult;
using testing::RunCli;
using testing::Slurp;
using testing::TempDir;

// Refused with exit 2, the message naming `option` and saying `says`, and
// not saying `never`.
void ExpectRefused(const std::vector<std::string>& args, const std::string& option,
                   const std::string& says, const std::string& never = "") {
  const CliResult r = RunCli(args);
  std::string line;
  for (const auto& a : args) line += a + " ";
  EXPECT_EQ(r.exit_code, 2) << line << "\n" << r.err;
  EXPECT_NE(r.err.find(option), std::string::npos) << line << "\n" << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << line << "\n" << r.err;
  if (!never.empty()) {
    EXPECT_EQ(r.err.find(never), std::string::npos) << line << "\n" << r.err;
  }
  EXPECT_LT(r.err.size(), 1000u) << line;
}

class MessagesCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    road_ = dir_->File("road.csv");
    run_ = dir_->File("run.csv");
    ASSERT_EQ(RunCli({"road", "--class", "C", "--length", "320", "--seed", "4", "--out", road_})
                  .exit_code,
              0);
    ASSERT_EQ(RunCli({"simulate", "--road", road_, "--speed", "20", "--out", run_}).exit_code, 0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
  static std::string road_, run_;
};
TempDir* MessagesCliTest::dir_ = nullptr;
std::string MessagesCliTest::road_, MessagesCliTest::run_;

TEST_F(MessagesCliTest, AMistypedCommandIsNamedWithTheNearestOne) {
  ExpectRefused({"estimat", "--data", "x.csv"}, "unknown command \"estimat\"",
                "the nearest is estimate", "A subcommand is required");
  ExpectRefused({"calibration"}, "unknown command \"calibration\"", "the nearest is calibrate",
                "A subcommand is required");
  ExpectRefused({"Simulate"}, "\"Simulate\"", "the nearest is simulate");
}

TEST_F(MessagesCliTest, NumbersAreShortInMessages) {
  // 1e300 printed by %f is 301 digits.
  ExpectRefused({"psd", "--in", road_, "--overlap", "1e300"}, "--overlap", "got 1e+300", "000000");
  // A run sampled every 1e300 s: its rate, 1e-300 Hz, is no 0.000000 Hz.
  const std::string slow = dir_->Write(
      "slow.csv",
      "t_s,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,acc_roll,road_fl,road_fr,road_rl,"
      "road_rr\n"
      "0,0,0,0,0,0,0,0,0,0,0,0\n1e300,0,0,0,0,0,0,0,0,0,0,0\n2e300,0,0,0,0,0,0,0,0,0,0,0\n");
  const CliResult r = RunCli({"train", "--data", run_, "--data", slow, "--out", "m.json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("sample rate 1e-300 Hz differs from 200 Hz"), std::string::npos) << r.err;
}

// Kalman prior options: the option typed, not high_cutoff_cycle_per_m; a
// corner far past the sampling rate is refused as the option, not met later
// as a NaN in the output.
TEST_F(MessagesCliTest, KalmanOptionsAreNamedAsTyped) {
  TempDir d;
  const std::string out = d.File("e.csv");
  ExpectRefused({"estimate", "--method", "kalman", "--data", run_, "--out", out, "--low-cutoff",
                 "3", "--high-cutoff", "4"},
                "--high-cutoff", "twice the low", "high_cutoff_cycle_per_m");
  ExpectRefused(
      {"estimate", "--method", "kalman", "--data", run_, "--out", out, "--high-cutoff", "1000"},
      "--high-cutoff", "cycle/m", "NaN");
  EXPECT_TRUE(d.List().empty());
}

// The survey of estimate --iri-out: its segment errors name --segment (no
// 'start', which the survey sets itself; no "band", which estimate lacks).
TEST_F(MessagesCliTest, SurveyErrorsNameTheSegmentOption) {
  TempDir d;
  const std::string out = d.File("e.csv"), iri = d.File("iri.csv");
  ExpectRefused({"estimate", "--method", "kalman", "--data", run_, "--out", out, "--iri-out", iri,
                 "--segment", "5000"},
                "--segment", "use a shorter --segment", "'start'");
  ExpectRefused({"estimate", "--method", "kalman", "--data", run_, "--out", out, "--iri-out", iri,
                 "--segment", "3"},
                "--segment", "use a longer --segment", "band");
  EXPECT_TRUE(d.List().empty());
}

// What is wrong, not what follows from it.
TEST_F(MessagesCliTest, MessagesSayWhatIsWrong) {
  TempDir d;
  const std::string out = d.File("run2.csv");
  ExpectRefused({"simulate", "--road", road_, "--duration", "1e-6", "--out", out}, "--duration",
                "at least 2", "road too short");
  ExpectRefused({"simulate", "--road", road_, "--speed", "1e400", "--out", out}, "--speed",
                "not a finite number", "cannot open");
  ExpectRefused({"simulate", "--road", road_, "--speed", "3O", "--out", out}, "--speed",
                "neither a speed", "cannot open");
  // kind = "FIELD": a mistyped kind, not an unknown key.
  const std::string study = d.Write("s.toml", "kind = \"FIELD\"\nname = \"x\"\n");
  ExpectRefused({"reproduce", "--study", study, "--out", d.File("res")}, "kind",
                "must be \"field\"", "unknown key");
  EXPECT_EQ(d.List().size(), 1u);
}

// A job record whose training time says "nan" (JSON has no NaN; an edited
// record) is refused at --merge, naming the key, rather than carried into
// timings.json as null.
TEST_F(MessagesCliTest, ANonFiniteTrainingTimeInAJobRecordIsRefused) {
  TempDir d;
  const std::string out = d.File("out");
  const CliResult j =
      RunCli({"reproduce", "--quick", "--quiet", "--only", "default_1", "--out", out});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const std::string record = out + ".jobs/default_1/job.json";
  std::string text = Slurp(record);
  const size_t at = text.find("\"train_time_s\": ");
  ASSERT_NE(at, std::string::npos) << text;
  const size_t value = at + 16, end = text.find_first_of(",\n", value);
  text.replace(value, end - value, "\"nan\"");
  d.Write("out.jobs/default_1/job.json", text);
  ExpectRefused({"reproduce", "--quick", "--quiet", "--merge", "--out", out}, "train_time_s",
                "must be a time");
  EXPECT_FALSE(testing::Exists(out));
}

}  // namespace
}  // namespace roadprof::cli
