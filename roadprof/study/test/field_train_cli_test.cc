// `roadprof train --kind field` through the binary: a field model from run
// files (their road_* columns, or a reference road per run), fine-tuning
// with --init, sensor sets, and the refusals; the time-domain NARX kind
// unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/field/field_model.h"
#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

const std::string kSensors = std::string(ROADPROF_DATA_DIR) + "/sensors/";

// A road and a run over it; returns the run's path.
std::string Drive(const TempDir& dir, const std::string& name, const std::string& cls, int seed,
                  double speed, const std::vector<std::string>& extra = {}) {
  const std::string road = dir.File(name + "_road.csv"), run = dir.File(name + ".csv");
  EXPECT_EQ(RunCli({"road", "--class", cls, "--length", "300", "--band", "0.01,10", "--seed",
                    std::to_string(seed), "--out", road})
                .exit_code,
            0);
  std::vector<std::string> args = {"simulate", "--road", road, "--speed", std::to_string(speed),
                                   "--out",    run};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = RunCli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return run;
}

// Small and quick: the model's quality is measured in docs/field.md, not here.
const std::vector<std::string> kQuick = {"--hidden", "3", "--epochs", "8", "--quiet"};

std::vector<std::string> Train(const std::vector<std::string>& runs, const std::string& out,
                               std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"train", "--kind", "field", "--out", out};
  for (const auto& r : runs) args.insert(args.end(), {"--data", r});
  args.insert(args.end(), kQuick.begin(), kQuick.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// The run file without its road_* columns (a real drive: no truth in it).
std::string WithoutRoad(const TempDir& dir, const std::string& run) {
  std::ifstream in(run);
  std::ofstream out(dir.File("noroad.csv"));
  std::string line;
  long keep = -1;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') continue;  // comments carry the road's identity
    std::vector<std::string> cells;
    for (size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = std::min(line.find(',', a), line.size());
      cells.push_back(line.substr(a, b - a));
    }
    if (keep < 0) keep = std::find(cells.begin(), cells.end(), "road_fl") - cells.begin();
    for (long c = 0; c < keep; ++c) out << (c ? "," : "") << cells[c];
    out << "\n";
  }
  return dir.File("noroad.csv");
}

TEST(FieldTrainCliTest, TrainsAFieldModelThatEstimateReads) {
  TempDir dir;
  const std::string a = Drive(dir, "a", "C", 11, 12), b = Drive(dir, "b", "D", 12, 24);
  const std::string model = dir.File("field.json");
  const auto t = RunCli(Train({a, b}, model));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("field model: speeds 12..24 m/s"), std::string::npos) << t.out;
  const field::FieldModel m = field::LoadField(model);
  EXPECT_FALSE(m.sensors.has_value());
  EXPECT_NEAR(m.speed_min_m_per_s, 12, 0.01);
  EXPECT_NEAR(m.speed_max_m_per_s, 24, 0.01);
  EXPECT_EQ(m.calibration_gains.size(), static_cast<size_t>(field::kCalibrationKnots));
  EXPECT_EQ(m.network.input_delays, (std::vector<int>{-10, -5, 0, 5, 10}));  // field defaults
  EXPECT_EQ(m.network.training["command"], "roadprof train --kind field");
  EXPECT_EQ(m.network.training["samples"]["validation"].get<int>() > 0, true);
  const std::string test = Drive(dir, "test", "C", 13, 18);
  const auto e = RunCli({"estimate", "--model", model, "--data", test, "--out", dir.File("e.csv")});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(io::ReadCsv(dir.File("e.csv")).rows(), io::ReadCsv(test).rows());
  // The same training again: the same bytes (seeded).
  ASSERT_EQ(RunCli(Train({a, b}, dir.File("again.json"))).exit_code, 0);
  EXPECT_EQ(Slurp(model), Slurp(dir.File("again.json")));
}

TEST(FieldTrainCliTest, AReferenceRoadPerRunStandsForItsRoadColumns) {
  TempDir dir;
  const std::string a = Drive(dir, "a", "C", 21, 15);
  const std::string bare = WithoutRoad(dir, a);
  ASSERT_FALSE(io::ReadCsv(bare).Has("road_fl"));
  const auto no_truth = RunCli(Train({bare}, dir.File("x.json")));
  EXPECT_EQ(no_truth.exit_code, 2);
  EXPECT_NE(no_truth.err.find("road_fl"), std::string::npos) << no_truth.err;
  ASSERT_EQ(RunCli(Train({a}, dir.File("cols.json"))).exit_code, 0);
  const auto r = RunCli(Train({bare}, dir.File("ref.json"), {"--road", dir.File("a_road.csv")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The simulator's road_* are the road under each wheel: the same truth.
  const field::FieldModel cols = field::LoadField(dir.File("cols.json"));
  const field::FieldModel ref = field::LoadField(dir.File("ref.json"));
  EXPECT_LT((cols.network.weights - ref.network.weights).cwiseAbs().maxCoeff(), 1e-6);
  // One reference per run, and a road the run fits on.
  const auto two =
      RunCli(Train({bare, bare}, dir.File("y.json"), {"--road", dir.File("a_road.csv")}));
  EXPECT_EQ(two.exit_code, 2);
  EXPECT_NE(two.err.find("--road"), std::string::npos) << two.err;
  const std::string other_road = dir.File("other_road.csv");
  ASSERT_EQ(RunCli({"road", "--class", "C", "--length", "100", "--out", other_road}).exit_code, 0);
  const auto off = RunCli(Train({bare}, dir.File("z.json"), {"--road", other_road}));
  EXPECT_EQ(off.exit_code, 2);
  EXPECT_NE(off.err.find("outside the reference"), std::string::npos) << off.err;
  for (const char* f : {"x.json", "y.json", "z.json"})
    EXPECT_FALSE(std::filesystem::exists(dir.File(f))) << f;
}

TEST(FieldTrainCliTest, InitFineTunesAnExistingModelAndKeepsItsSetting) {
  TempDir dir;
  const std::string a = Drive(dir, "a", "C", 31, 10), b = Drive(dir, "b", "D", 32, 26);
  const std::string base = dir.File("base.json");
  ASSERT_EQ(RunCli(Train({a, b}, base, {"--spacing", "0.2", "--input-delays=-5:5:5"})).exit_code,
            0);
  // A heavier vehicle with softer tyres, at one speed.
  const std::string c =
      Drive(dir, "c", "C", 33, 18, {"--payload", "150@-0.3", "--tyre-factor", "0.9"});
  const std::string tuned = dir.File("tuned.json");
  const auto t = RunCli(Train({c}, tuned, {"--init", base}));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("(fine-tuned)"), std::string::npos) << t.out;
  const field::FieldModel m0 = field::LoadField(base), m = field::LoadField(tuned);
  // The grid, delays, shape and scaling are the initial model's, not the defaults.
  EXPECT_EQ(m.band.spacing_m, 0.2);
  EXPECT_EQ(m.network.input_delays, (std::vector<int>{-5, 0, 5}));
  EXPECT_EQ(m.network.shape.num_parameters(), m0.network.shape.num_parameters());
  EXPECT_EQ(m.network.input_scaling.min, m0.network.input_scaling.min);
  EXPECT_NE(m.network.weights, m0.network.weights);
  EXPECT_EQ(m.network.training["init"], base);
  // The speeds it knew stay known; a knot the drive is not near keeps its gain.
  EXPECT_NEAR(m.speed_min_m_per_s, 10, 0.01);
  EXPECT_NEAR(m.speed_max_m_per_s, 26, 0.01);
  EXPECT_NEAR(m.calibration_gains.front(), m0.calibration_gains.front(), 1e-12);
  EXPECT_NEAR(m.calibration_gains.back(), m0.calibration_gains.back(), 1e-12);
  // Refused: several restarts (each would start from the same weights), --init
  // for the NARX, a sensor set other than the model's.
  const auto restarts = RunCli(Train({c}, dir.File("x.json"), {"--init", base, "--restarts", "2"}));
  EXPECT_EQ(restarts.exit_code, 2);
  EXPECT_NE(restarts.err.find("--restarts"), std::string::npos) << restarts.err;
  const auto narx = RunCli({"train", "--data", c, "--init", base, "--out", dir.File("x.json")});
  EXPECT_EQ(narx.exit_code, 2);
  EXPECT_NE(narx.err.find("--init"), std::string::npos) << narx.err;
  const auto set = RunCli(
      Train({c}, dir.File("x.json"), {"--init", base, "--sensors", kSensors + "phone.toml"}));
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.err.find("other sensors"), std::string::npos) << set.err;
  EXPECT_FALSE(std::filesystem::exists(dir.File("x.json")));
}

TEST(FieldTrainCliTest, SensorSetsForBothKinds) {
  TempDir dir;
  const std::string phone = kSensors + "phone.toml";
  const std::string a = Drive(dir, "a", "C", 41, 14, {"--sensors", phone});
  const std::string b = Drive(dir, "b", "D", 42, 22, {"--sensors", phone});
  const std::string model = dir.File("phone.json");
  const auto t = RunCli(Train({a, b}, model, {"--sensors", phone}));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const field::FieldModel m = field::LoadField(model);
  ASSERT_TRUE(m.sensors.has_value());
  EXPECT_EQ(m.sensors->Columns(), (std::vector<std::string>{"acc_z", "gyro_pitch", "gyro_roll"}));
  ASSERT_EQ(
      RunCli({"estimate", "--model", model, "--data", a, "--out", dir.File("e.csv")}).exit_code, 0);
  // Without --sensors the runs are read as seven-channel ones: the missing column named.
  const auto seven = RunCli(Train({a}, dir.File("x.json")));
  EXPECT_EQ(seven.exit_code, 2);
  EXPECT_NE(seven.err.find("acc_fl"), std::string::npos) << seven.err;
  // The time-domain NARX takes the seven channels only, as a file too (the same model).
  const auto narx = RunCli({"train", "--data", a, "--sensors", phone, "--out", dir.File("x.json")});
  EXPECT_EQ(narx.exit_code, 2);
  EXPECT_NE(narx.err.find("--kind field"), std::string::npos) << narx.err;
  const std::string s = Drive(dir, "s", "C", 43, 20);
  const std::vector<std::string> narx_args = {"train", "--data", s, "--epochs", "3", "--quiet"};
  auto with = narx_args, without = narx_args;
  with.insert(with.end(), {"--sensors", kSensors + "paper7.toml", "--out", dir.File("n7.json")});
  without.insert(without.end(), {"--out", dir.File("n.json")});
  ASSERT_EQ(RunCli(with).exit_code, 0);
  ASSERT_EQ(RunCli(without).exit_code, 0);
  EXPECT_EQ(Slurp(dir.File("n7.json")), Slurp(dir.File("n.json")));
  // Flags of the other kind are refused, not ignored.
  const auto skip = RunCli(Train({s}, dir.File("x.json"), {"--skip-s", "1"}));
  EXPECT_EQ(skip.exit_code, 2);
  EXPECT_NE(skip.err.find("--skip-m"), std::string::npos) << skip.err;
  const auto kind = RunCli({"train", "--kind", "time", "--data", s, "--out", dir.File("x.json")});
  EXPECT_EQ(kind.exit_code, 2);
  EXPECT_NE(kind.err.find("--kind"), std::string::npos) << kind.err;
  EXPECT_FALSE(std::filesystem::exists(dir.File("x.json")));
}

}  // namespace
}  // namespace roadprof::study
