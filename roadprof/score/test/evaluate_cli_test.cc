// roadprof evaluate through the real binary: a run-file truth and a
// road-file truth, and refusals that name the file, line and field.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "roadprof/common/channels.h"
#include "roadprof/common/rng.h"
#include "roadprof/io/csv.h"
#include "roadprof/road/iso8608.h"
#include "roadprof/testing/cli.h"

namespace roadprof::score {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

// A road at 0.15 m spacing, a "run" whose road_* columns sample it (rear
// wheels 2.25 m = 15 samples behind), and an estimate = truth + noise.
struct Files {
  std::string road, run, estimate;
};
Files Make(const TempDir& dir, double noise_m) {
  road::SynthesisOptions so;
  so.road_class = 'E';
  so.length_m = 600;
  so.spacing_m = 0.15;
  so.n_min_cpm = 0.1;
  so.n_max_cpm = 1.0;
  const road::RoadProfile r = road::SynthesizeRoad(so);
  const int lag = 15, n = static_cast<int>(r.size()) - lag;
  Mat run = Mat::Zero(n, 13), est(n, 6);
  Rng rng(3);
  for (int i = 0; i < n; ++i) {
    const int f = i + lag;
    est.row(i) << i / 200.0, f * 0.15, r.left_m[f], r.right_m[f], r.left_m[i], r.right_m[i];
    run.row(i).head(6) = est.row(i);
    for (int c = 2; c < 6; ++c) est(i, c) += noise_m * rng.Normal();
  }
  Files files{dir.File("road.csv"), dir.File("run.csv"), dir.File("est.csv")};
  road::WriteRoadCsv(files.road, r);
  const std::vector<std::string> names = {"t_s", "x_m", "road_fl", "road_fr", "road_rl", "road_rr"};
  std::vector<std::string> run_names = names;  // the accelerations are zero
  for (const auto& c : kAccChannels) run_names.emplace_back(c);
  io::WriteCsv(files.run, run_names, run);
  io::WriteCsv(files.estimate, names, est);
  return files;
}

// `evaluate --truth truth --estimate estimate --json o.json` must refuse
// (exit 2, the message naming `needle`, no o.json); then, with the comment
// line that starts with `line` removed from the estimate, it scores with a
// warning naming `warning`.
void ExpectRefusedThenWarnedWithout(const TempDir& dir, const std::string& truth,
                                    const std::string& estimate, const std::string& needle,
                                    const std::string& line, const std::string& warning) {
  auto r =
      RunCli({"evaluate", "--truth", truth, "--estimate", estimate, "--json", dir.File("o.json")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("o.json")));
  std::string text = Slurp(estimate);
  const size_t at = text.find(line);
  ASSERT_NE(at, std::string::npos) << line;
  text.erase(at, text.find('\n', at) + 1 - at);
  r = RunCli({"evaluate", "--truth", truth, "--estimate", dir.Write("old.csv", text)});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(warning), std::string::npos) << r.err;
}

TEST(EvaluateCliTest, ScoresAgainstARunAndARoadAlike) {
  TempDir dir;
  const Files f = Make(dir, 0.005);
  const auto a = RunCli({"evaluate", "--truth", f.run, "--estimate", f.estimate, "--skip-m", "10",
                         "--json", dir.File("a.json")});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = RunCli({"evaluate", "--truth", f.road, "--estimate", f.estimate, "--wheelbase",
                         "2.25", "--json", dir.File("b.json")});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto ja = nlohmann::json::parse(Slurp(dir.File("a.json")));
  const auto jb = nlohmann::json::parse(Slurp(dir.File("b.json")));
  // 5 mm of noise on a 19 mm RMS road: r = 1 / sqrt(1 + (5/19.2)^2) = 0.968.
  const double r = ja["wheels"]["fl"]["time_correlation"];
  EXPECT_NEAR(r, 1.0 / std::sqrt(1.0 + std::pow(5.0 / 19.2, 2)), 0.01);
  EXPECT_EQ(ja["wheels"]["rr"]["true_class"], "E");
  // The road-file truth (interpolated, rear wheels a wheelbase behind)
  // gives the same scores as the run file that sampled it.
  EXPECT_NEAR(jb["wheels"]["rl"]["time_correlation"].get<double>(),
              ja["wheels"]["rl"]["time_correlation"].get<double>(), 0.005);
}

TEST(EvaluateCliTest, RefusesBadInputNamingFileAndField) {
  TempDir dir;
  const Files f = Make(dir, 0.005);
  const std::string bad =
      dir.Write("bad.csv", "t_s,x_m,road_fl,road_fr,road_rl\n0,0,0,0,0\n0.005,0.15,0,0,0\n");
  auto r = RunCli({"evaluate", "--truth", f.run, "--estimate", bad, "--json", dir.File("o.json")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ":1: field 'road_rr': missing column"), std::string::npos) << r.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("o.json")));
  // An estimate of another run (same rate, other positions) is not scored.
  io::CsvTable other = io::ReadCsv(f.estimate);
  other.data.col(1).array() += 100.0;
  const std::string moved = dir.File("moved.csv");
  io::WriteCsv(moved, other.names, other.data);
  r = RunCli({"evaluate", "--truth", f.run, "--estimate", moved});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(moved + ":2: field 'x_m': differs from the truth"), std::string::npos)
      << r.err;
  r = RunCli({"evaluate", "--truth", f.run, "--estimate", f.estimate, "--band", "1,0.1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("band"), std::string::npos) << r.err;
  r = RunCli({"evaluate", "--truth", f.run, "--estimate", f.estimate, "--skip-m", "1e6"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--skip-m"), std::string::npos) << r.err;
}

// Options are checked before the files (a bad option is not the files'
// fault), and refused as psd and classify refuse them.
TEST(EvaluateCliTest, RefusesBadOptionsNamingTheOption) {
  TempDir dir;
  const Files f = Make(dir, 0.005);
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--wheelbase", "nan"},
                                                {"--wheelbase", "-1"},
                                                {"--skip-m", "nan"}}) {
    std::vector<std::string> args = {"evaluate", "--truth", f.road, "--estimate", f.estimate};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << extra[0];
    EXPECT_NE(r.err.find(extra[0]), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("est.csv"), std::string::npos) << r.err;
  }
  auto r = RunCli({"evaluate", "--truth", f.run, "--estimate", f.estimate, "--segment", "1000000"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--segment"), std::string::npos) << r.err;
  r = RunCli({"evaluate", "--truth", f.run, "--estimate", f.estimate, "--band", "0.1,1000"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--band"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Nyquist"), std::string::npos) << r.err;
}

// An estimate records the identity of the run it came from; evaluate
// refuses the truth of another run of the same length, speed and rate
// (t_s and x_m alike), and warns when an estimate records none.
TEST(EvaluateCliTest, RefusesAnotherRunsTruthByItsIdentity) {
  TempDir dir;
  for (const char* seed : {"1", "2"}) {
    const std::string road = dir.File(std::string("road") + seed + ".csv");
    ASSERT_EQ(RunCli({"road", "--class", "E", "--length", "150", "--band", "0.1,1", "--seed", seed,
                      "--out", road})
                  .exit_code,
              0);
    ASSERT_EQ(
        RunCli({"simulate", "--road", road, "--out", dir.File(std::string("run") + seed + ".csv")})
            .exit_code,
        0);
  }
  const auto t = RunCli({"train", "--data", dir.File("run1.csv"), "--epochs", "2", "--input-delays",
                         "0:2", "--feedback-delays", "none", "--out", dir.File("m.json")});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  ASSERT_EQ(RunCli({"estimate", "--model", dir.File("m.json"), "--data", dir.File("run1.csv"),
                    "--out", dir.File("est.csv")})
                .exit_code,
            0);
  EXPECT_NE(Slurp(dir.File("est.csv")).find("# run identity: fnv1a64 "), std::string::npos);
  auto r = RunCli({"evaluate", "--truth", dir.File("run1.csv"), "--estimate", dir.File("est.csv")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  // Another run's truth: refused; without the identity line: scored, with a warning.
  ExpectRefusedThenWarnedWithout(dir, dir.File("run2.csv"), dir.File("est.csv"),
                                 "another run than " + dir.File("run2.csv"), "# run identity",
                                 "records no run identity");
}

// A run file records the road it was driven over (its heights' identity),
// the estimate carries it on, and evaluate refuses a road file as truth
// that is another road: the Kalman estimate of a run on road 1 scored
// against road 2 (same class, length and band) gave r 0.04 with exit 0.
TEST(EvaluateCliTest, RefusesAnotherRoadAsTruthByTheRunsRoadIdentity) {
  TempDir dir;
  for (const char* seed : {"1", "2"}) {
    ASSERT_EQ(RunCli({"road", "--class", "E", "--length", "150", "--band", "0.1,1", "--seed", seed,
                      "--out", dir.File(std::string("road") + seed + ".csv")})
                  .exit_code,
              0);
  }
  ASSERT_EQ(
      RunCli({"simulate", "--road", dir.File("road1.csv"), "--out", dir.File("run.csv")}).exit_code,
      0);
  EXPECT_NE(Slurp(dir.File("run.csv")).find("# road identity: fnv1a64 "), std::string::npos);
  const auto e = RunCli({"estimate", "--method", "kalman", "--data", dir.File("run.csv"), "--out",
                         dir.File("est.csv")});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(Slurp(dir.File("est.csv")).find("# road identity: fnv1a64 "), std::string::npos);
  auto r =
      RunCli({"evaluate", "--truth", dir.File("road1.csv"), "--estimate", dir.File("est.csv")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  // Another road: refused, naming the field; without the road identity line
  // (an estimate from an older run file): scored, with a warning.
  ExpectRefusedThenWarnedWithout(dir, dir.File("road2.csv"), dir.File("est.csv"),
                                 "field 'road identity': the estimate's run was driven over "
                                 "another road than " +
                                     dir.File("road2.csv"),
                                 "# road identity", "records no road identity");
}

}  // namespace
}  // namespace roadprof::score
