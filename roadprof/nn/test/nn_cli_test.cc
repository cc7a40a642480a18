// The train and estimate commands through the real binary, as a user runs them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>

#include "roadprof/common/channels.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/json_file.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/nn/test/test_util.h"
#include "roadprof/testing/cli.h"

namespace roadprof::nn {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::TempDir;

// A run file: accelerations and profiles from a random 7 -> 4 NARX.
std::string WriteRun(const TempDir& dir, const std::string& name, long n, std::uint64_t seed,
                     double dt = 0.01, bool with_road = true, const std::string& drop = "") {
  NarxModel gen = testutil::RandomModel(7, 4, {0, 1}, {1}, {5}, seed);
  const Mat acc = testutil::RandomInput(n, 7, seed + 1, -5.0, 5.0);
  const Mat road = EstimateClosedLoop(gen, acc);
  std::vector<std::string> names = {"t_s", "x_m"};
  Mat cols(n, 2);
  for (long t = 0; t < n; ++t) {
    cols(t, 0) = t * dt;
    cols(t, 1) = 30.0 * t * dt;
  }
  auto add = [&](const std::string& nm, const Vec& v) {
    if (nm == drop) return;
    names.push_back(nm);
    cols.conservativeResize(Eigen::NoChange, cols.cols() + 1);
    cols.rightCols(1) = v;
  };
  for (int c = 0; c < 7; ++c) add(std::string(kAccChannels[c]), acc.col(c));
  if (with_road)
    for (int c = 0; c < 4; ++c) add(std::string(kRoadChannels[c]), road.col(c));
  const std::string path = dir.File(name);
  io::WriteCsv(path, names, cols, {"test run"});
  return path;
}

using roadprof::testing::Has;

// Only the named files are in the folder (nothing half-written left behind).
void ExpectOnly(const TempDir& dir, std::vector<std::string> names) {
  std::vector<std::string> got = dir.List();
  std::sort(got.begin(), got.end());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(got, names);
}

class NnCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    run_ = WriteRun(dir_, "run.csv", 400, 1);
    model_ = dir_.File("model.json");
    const auto r = RunCli({"train", "--data", run_, "--data", WriteRun(dir_, "run2.csv", 300, 2),
                           "--hidden", "3", "--epochs", "4", "--out", model_});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    train_err_ = r.err;
    train_out_ = r.out;
  }
  TempDir dir_;
  std::string run_, model_, train_err_, train_out_;
};

TEST_F(NnCliTest, TrainsReportsEpochsAndEstimatesFromAccelerationsAlone) {
  EXPECT_TRUE(Has(train_err_, "epoch 1 ")) << train_err_;
  EXPECT_TRUE(Has(train_out_, "wrote")) << train_out_;
  const NarxModel m = LoadNarx(model_);
  EXPECT_EQ(m.sample_rate_hz, 100.0);
  EXPECT_EQ(m.input_channels, AccChannelNames());
  EXPECT_EQ(m.training["sequences"].size(), 2u);
  // Estimate on a file without road_* columns.
  const std::string acc_only = WriteRun(dir_, "acc.csv", 250, 7, 0.01, false);
  const std::string out = dir_.File("est.csv");
  const auto r = RunCli({"estimate", "--model", model_, "--data", acc_only, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvTable est = io::ReadCsv(out);
  EXPECT_EQ(est.names,
            (std::vector<std::string>{"t_s", "x_m", "road_fl", "road_fr", "road_rl", "road_rr"}));
  const RunData d = ReadRunFile(acc_only, AccChannelNames(), RoadChannelNames(), false);
  const Mat expect = EstimateClosedLoop(m, d.inputs);
  EXPECT_EQ(est.data.rightCols(4), expect);  // round-trip precision
  EXPECT_EQ(est.Column("x_m"), d.x_m);
  EXPECT_TRUE(Has(est.comments[1], "closed loop"));
  // Open loop is a diagnostic that says so and needs the true profiles.
  const std::string out2 = dir_.File("open.csv");
  auto r2 = RunCli({"estimate", "--model", model_, "--data", run_, "--out", out2, "--open-loop"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_TRUE(Has(io::ReadCsv(out2).comments[1], "OPEN LOOP DIAGNOSTIC"));
  auto r3 = RunCli({"estimate", "--model", model_, "--data", acc_only, "--out", dir_.File("x.csv"),
                    "--open-loop"});
  EXPECT_EQ(r3.exit_code, 2);
  EXPECT_TRUE(Has(r3.err, "acc.csv")) << r3.err;
  EXPECT_TRUE(Has(r3.err, "road_fl")) << r3.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir_.File("x.csv")));
}

TEST_F(NnCliTest, LookAheadDelaysAreAcceptedWithEquals) {
  const std::string m2 = dir_.File("m2.json");
  const auto r =
      RunCli({"train", "--data", run_, "--hidden", "2", "--epochs", "2", "--input-delays=-2:1",
              "--feedback-delays", "1", "--quiet", "--closed-loop-epochs", "2", "--out", m2});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LoadNarx(m2).input_delays, (std::vector<int>{-2, -1, 0, 1}));
  EXPECT_TRUE(LoadNarx(m2).training.contains("closed_loop"));
  EXPECT_TRUE(Has(r.out, "closed-loop fine-tuning")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(NnCliTest, RefusesAModelOfAnotherVersionOrTruncated) {
  nlohmann::json j = io::ReadJsonFile(model_);
  j["format_version"] = 99;
  const std::string v99 = dir_.Write("v99.json", j.dump());
  const std::string text = roadprof::testing::Slurp(model_);
  const std::string cut = dir_.Write("cut.json", text.substr(0, text.size() / 2));
  const auto before = dir_.List();
  for (const auto& [bad, what] : std::vector<std::pair<std::string, std::string>>{
           {v99, "format_version"}, {cut, "invalid JSON"}}) {
    const auto r =
        RunCli({"estimate", "--model", bad, "--data", run_, "--out", dir_.File("e.csv")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(Has(r.err, bad)) << r.err;
    EXPECT_TRUE(Has(r.err, what)) << r.err;
    EXPECT_FALSE(roadprof::testing::Exists(dir_.File("e.csv")));
  }
  ExpectOnly(dir_, before);
}

TEST_F(NnCliTest, RefusesMissingColumnsOtherSampleRatesAndTooShortData) {
  const std::string no_pitch = WriteRun(dir_, "nopitch.csv", 100, 3, 0.01, true, "acc_pitch");
  const std::string slow = WriteRun(dir_, "slow.csv", 100, 3, 0.02);
  const std::string tiny = WriteRun(dir_, "tiny.csv", 2, 3);
  const auto before = dir_.List();
  struct Case {
    std::vector<std::string> args;
    std::string file, field;
  };
  const std::string e = dir_.File("e.csv"), m = dir_.File("m.json");
  const std::vector<Case> cases = {
      {{"estimate", "--model", model_, "--data", no_pitch, "--out", e}, no_pitch, "acc_pitch"},
      {{"estimate", "--model", model_, "--data", slow, "--out", e}, slow, "'t_s'"},
      {{"estimate", "--model", model_, "--data", tiny, "--out", e}, tiny, "too few"},
      {{"train", "--data", no_pitch, "--out", m}, no_pitch, "acc_pitch"},
      {{"train", "--data", run_, "--data", slow, "--out", m}, slow, "'t_s'"},
      {{"train", "--data", run_, "--input-delays", "0:500", "--out", m}, run_, "too few"},
      {{"train", "--data", run_, "--input-delays", "2:1", "--out", m},
       "--input-delays",
       "last >= first"},
      {{"train", "--data", run_, "--feedback-delays", "0:1", "--out", m},
       "--feedback-delays",
       ">= 1"},
      {{"train", "--data", run_, "--hidden", "6,x", "--out", m}, "--hidden", "[1, 1000]"},
      {{"train", "--data", run_, "--algorithm", "adam", "--out", m}, "--algorithm", "lm, bfgs"},
  };
  for (const auto& c : cases) {
    const auto r = RunCli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << " " << c.field << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.file)) << r.err;
    EXPECT_TRUE(Has(r.err, c.field)) << r.err;
  }
  ExpectOnly(dir_, before);
}

// Crafted model files are refused at load, naming
// the field, before any estimate is written.
TEST_F(NnCliTest, RefusesCraftedModelFiles) {
  const nlohmann::json good = io::ReadJsonFile(model_);
  struct Case {
    std::string name, field, what;
    std::function<void(nlohmann::json&)> edit;
  };
  const std::vector<Case> cases = {
      // 27 889 398 neurons x 154 weights wrapped a 32-bit count to a small one.
      {"huge_layer", "layers", "outside", [](auto& j) { j["layers"][0]["size"] = 27889398; }},
      {"overflow_size", "layers", "outside",
       [](auto& j) { j["layers"][0]["size"] = 4294967299LL; }},
      {"int_min_delay", "input_delays", "outside",
       [](auto& j) { j["input_delays"][0] = -2147483648LL; }},
      {"huge_weight", "weights", "exceeds", [](auto& j) { j["weights"][0] = 1e308; }},
      {"version", "format_version", "99999999999999",
       [](auto& j) { j["format_version"] = 99999999999999LL; }},
      {"dup_output", "output_channels", "appears twice",
       [](auto& j) { j["output_channels"][1] = "road_fl"; }},
      {"odd_output", "output_channels", "time or distance",
       [](auto& j) { j["output_channels"][0] = "t_s"; }},
      {"comma_output", "output_channels", "letters, digits",
       [](auto& j) { j["output_channels"][0] = "road,fl"; }},
      {"scaling_range", "output_scaling", "overflows",
       [](auto& j) {
         j["output_scaling"]["min"][0] = -1.7e308;
         j["output_scaling"]["max"][0] = 1.7e308;
       }},
  };
  const std::string e = dir_.File("e.csv");
  for (const auto& c : cases) {
    nlohmann::json j = good;
    c.edit(j);
    const std::string bad = dir_.Write(c.name + ".json", j.dump());
    const auto r = RunCli({"estimate", "--model", bad, "--data", run_, "--out", e});
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, bad)) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.field)) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.what)) << c.name << ": " << r.err;
    EXPECT_FALSE(roadprof::testing::Exists(e)) << c.name;
  }
}

// A model the loader accepts can still overflow on unscaling;
// the estimate is refused, not written with inf.
TEST_F(NnCliTest, NeverWritesANonFiniteEstimate) {
  nlohmann::json j = io::ReadJsonFile(model_);
  for (auto& w : j["weights"]) w = 1e10;
  for (int c = 0; c < 4; ++c) {
    j["output_scaling"]["min"][c] = -8e307;
    j["output_scaling"]["max"][c] = 8e307;
  }
  const std::string bad = dir_.Write("inf.json", j.dump());
  const std::string e = dir_.File("e.csv");
  const auto r = RunCli({"estimate", "--model", bad, "--data", run_, "--out", e});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "not finite")) << r.err;
  EXPECT_FALSE(roadprof::testing::Exists(e));
}

// Absurd delay ranges are refused by the parser (they
// used to overflow and fill memory), and too little data for the weights.
TEST_F(NnCliTest, RefusesAbsurdDelaysAndTooFewSamplesPerWeight) {
  const std::string m = dir_.File("m.json");
  const auto before = dir_.List();
  auto r = RunCli({"train", "--data", run_, "--input-delays=-2147483648:2147483647", "--out", m});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "--input-delays")) << r.err;
  EXPECT_TRUE(Has(r.err, "outside")) << r.err;
  r = RunCli({"train", "--data", run_, "--feedback-delays", "1:99999", "--out", m});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "--feedback-delays")) << r.err;
  // run.csv is 4 s at 100 Hz: skipping 3.5 s leaves 50 rows, a few dozen
  // training samples for hundreds of weights.
  r = RunCli({"train", "--data", run_, "--skip-s", "1e300", "--out", m});  // lround overflow
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "--skip-s")) << r.err;
  r = RunCli({"train", "--data", run_, "--skip-s", "3.5", "--out", m});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, run_)) << r.err;
  EXPECT_TRUE(Has(r.err, "too few for a network")) << r.err;
  ExpectOnly(dir_, before);
}

// A network that collapsed to a constant is never written as a
// trained model. Profiles that are noise, independent of the accelerations,
// collapse every restart (the best network is the mean).
TEST_F(NnCliTest, RefusesToWriteACollapsedNetwork) {
  const long n = 2000;
  const Mat acc = testutil::RandomInput(n, 7, 21, -5.0, 5.0);
  Rng rng(22);
  std::vector<std::string> names = {"t_s"};
  Mat cols(n, 12);
  for (long t = 0; t < n; ++t) {
    cols(t, 0) = 0.01 * t;
    for (int c = 0; c < 4; ++c) cols(t, 8 + c) = 0.01 * rng.Normal();
  }
  cols.middleCols(1, 7) = acc;
  for (int c = 0; c < 7; ++c) names.emplace_back(kAccChannels[c]);
  for (int c = 0; c < 4; ++c) names.emplace_back(kRoadChannels[c]);
  const std::string noise = dir_.File("noise.csv");
  io::WriteCsv(noise, names, cols, {"profiles unrelated to the accelerations"});
  const std::string m = dir_.File("m.json");
  const auto r = RunCli({"train", "--data", noise, "--hidden", "2", "--input-delays", "0",
                         "--epochs", "30", "--quiet", "--out", m});
  EXPECT_EQ(r.exit_code, 4) << r.err;  // a sound computation that failed
  EXPECT_TRUE(Has(r.err, "collapsed")) << r.err;
  EXPECT_TRUE(Has(r.err, "no model written")) << r.err;
  EXPECT_FALSE(roadprof::testing::Exists(m));
}

// The same inputs give byte-identical model files (no wall-clock
// time in them); the timing is reported on the terminal only.
TEST_F(NnCliTest, ModelFilesAreByteIdenticalForTheSameInputs) {
  // Also across thread counts: the slabs' sums are added in a fixed order.
  const std::string a = dir_.File("a.json"), b = dir_.File("b.json"), c = dir_.File("c.json");
  const std::vector<std::pair<std::string, std::string>> runs = {{a, "1"}, {b, "1"}, {c, "3"}};
  for (const auto& [out, threads] : runs) {
    const auto r = RunCli({"train", "--data", run_, "--hidden", "3", "--epochs", "4", "--quiet",
                           "--threads", threads, "--out", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const std::string text = roadprof::testing::Slurp(a);
  EXPECT_EQ(text, roadprof::testing::Slurp(b));
  EXPECT_EQ(text, roadprof::testing::Slurp(c)) << "--threads 3 differs from --threads 1";
  EXPECT_FALSE(Has(text, "time_s")) << "wall-clock time in the model file";
}

TEST_F(NnCliTest, ThreadsAreDocumentedAndValidated) {
  const auto help = RunCli({"train", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(Has(help.out, "--threads")) << help.out;
  const auto r = RunCli({"train", "--data", run_, "--threads", "-1", "--out", dir_.File("x.json")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "--threads")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_.File("x.json")));
}

}  // namespace
}  // namespace roadprof::nn
