// The bounds on what an input may make roadprof allocate or compute, through
// the binary: a run whose x_m disagrees with its speed, a network too large
// for its data, a sparse or enormous profile for the IRI, a road outside the
// road's limits. Each is refused with exit 2 and a message naming the file
// (and line) or the option, before anything is allocated, written or
// replaced; or, where the input is sound, finishes with work bounded by its
// samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "roadprof/common/channels.h"
#include "roadprof/field/field_model.h"
#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::cli {
namespace {

using roadprof::testing::CliResult;
using roadprof::testing::Exists;
using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

using roadprof::testing::Has;

// Runs `roadprof args...` with at most `kib` KiB of address space.
CliResult RunCliCapped(long kib, const std::vector<std::string>& args) {
  return roadprof::testing::RunCliLimited(kib, 0, args);
}

// A road and a run over it (front axle from the road's start).
void MakeRun(const TempDir& dir, double length_m, double duration_s, const std::string& run) {
  const std::string road =
      dir.File("road_for_" + std::to_string(static_cast<long>(length_m)) + ".csv");
  if (!Exists(road)) {
    const CliResult r = RunCli({"road", "--class", "D", "--length", std::to_string(length_m),
                                "--seed", "5", "--out", road});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const CliResult r = RunCli({"simulate", "--road", road, "--speed", "30", "--duration",
                              std::to_string(duration_s), "--out", run});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Rewrites column `name` of a CSV through `f(row, value)`; drops `drop` if given.
void EditColumn(const std::string& path, const std::string& name,
                const std::function<double(int, double)>& f, const std::string& drop = "") {
  const io::CsvTable t = io::ReadCsv(path);
  std::vector<std::string> names;
  std::vector<int> keep;
  for (size_t c = 0; c < t.names.size(); ++c)
    if (t.names[c] != drop) {
      names.push_back(t.names[c]);
      keep.push_back(static_cast<int>(c));
    }
  Mat m(t.rows(), static_cast<long>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) m.col(static_cast<long>(k)) = t.data.col(keep[k]);
  const int col = t.Index(name);
  const auto it = std::find(keep.begin(), keep.end(), col);
  for (int i = 0; i < t.rows(); ++i) m(i, it - keep.begin()) = f(i, t.data(i, col));
  io::WriteCsv(path, names, m);
}

// A refusal: exit 2, the message has every `needle`, and `keep` still holds "PRECIOUS".
void ExpectRefused(const CliResult& r, const std::vector<std::string>& needles,
                   const std::vector<std::string>& untouched) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  for (const auto& n : needles) EXPECT_TRUE(Has(r.err, n)) << "no '" << n << "' in: " << r.err;
  for (const auto& p : untouched) EXPECT_EQ(Slurp(p), "PRECIOUS\n") << p << " was replaced";
}

std::string Precious(const TempDir& dir, const std::string& name) {
  return dir.Write(name, "PRECIOUS\n");
}

// A tiny field model (its quality is not the point: that estimate refuses
// the run before using it).
std::string FieldModel(const TempDir& dir) {
  const std::string run_path = dir.File("field_train_run.csv");
  MakeRun(dir, 700, 20, run_path);
  const vehicle::Run run = vehicle::ReadRunCsv(run_path);
  field::FieldTrainOptions o;
  o.narx.hidden = {2};
  o.narx.input_delays = {0};
  o.narx.feedback_delays = {};
  o.narx.epochs = 1;
  o.narx.restarts = 1;
  const field::FieldTrainResult r = field::TrainField({&run}, {"a"}, o);
  const std::string path = dir.File("field.json");
  field::SaveField(path, r.model);
  return path;
}

// A 300 m run whose x_m steps 5000 m per row (once 4.6 GB for the network
// survey, 5.3 GB for the field model, 27 s and exit 0 for the Kalman
// smoother) is refused by the run reader naming file, line and x_m.
TEST(BoundsCliTest, ARunWhoseDistanceDisagreesWithItsSpeedIsRefusedByLine) {
  TempDir dir;
  const std::string run = dir.File("jumpy.csv");
  MakeRun(dir, 400, 10, run);  // 300 m at 30 m/s
  EditColumn(run, "x_m", [](int i, double) { return 5000.0 * i; });
  const std::string out = Precious(dir, "e.csv"), iri = Precious(dir, "s.csv");
  const std::string needle = "jumpy.csv:";
  ExpectRefused(
      RunCli({"estimate", "--method", "kalman", "--data", run, "--out", out, "--iri-out", iri}),
      {needle, "x_m", "integrated over t_s", "2 % + 1 m"}, {out, iri});
  ExpectRefused(RunCli({"estimate", "--model", FieldModel(dir), "--data", run, "--out", out,
                        "--iri-out", iri}),
                {needle, "x_m"}, {out, iri});
  // The refusal names the first line that strays: the second data row.
  const CliResult r = RunCli({"estimate", "--method", "kalman", "--data", run, "--out", out});
  const io::CsvTable t = io::ReadCsv(run);
  EXPECT_TRUE(Has(r.err, "jumpy.csv:" + std::to_string(t.LineOf(1)) + ":")) << r.err;
}

TEST(BoundsCliTest, ADecreasingDistanceIsRefusedByLine) {
  TempDir dir;
  const std::string run = dir.File("back.csv");
  MakeRun(dir, 400, 5, run);
  // Row 100 steps 0.5 m back (a glitch the Kalman r once absorbed silently).
  EditColumn(run, "x_m", [](int i, double x) { return i == 100 ? x - 0.5 - 0.15 : x; });
  const io::CsvTable t = io::ReadCsv(run);
  const std::string out = Precious(dir, "e.csv");
  ExpectRefused(RunCli({"estimate", "--method", "kalman", "--data", run, "--out", out}),
                {"back.csv:" + std::to_string(t.LineOf(100)) + ":", "x_m", "decreases"}, {out});
  ExpectRefused(RunCli({"train", "--data", run, "--out", out}), {"back.csv:", "x_m"}, {out});
}

// Without a speed column, x_m may advance at most as roadprof's speed limit
// would carry it.
TEST(BoundsCliTest, WithoutSpeedTheDistanceMayNotOutrunTheSpeedLimit) {
  TempDir dir;
  const std::string run = dir.File("nospeed.csv");
  MakeRun(dir, 400, 5, run);
  EditColumn(
      run, "x_m", [](int i, double) { return 1.0 * i; }, "speed_m_per_s");  // 200 m/s
  const std::string out = Precious(dir, "e.csv");
  ExpectRefused(RunCli({"estimate", "--method", "kalman", "--data", run, "--out", out}),
                {"nospeed.csv:", "x_m", "100 m/s"}, {out});
}

// A sound run that covers more distance than a grid may hold: the survey
// grid is sized first and refused, naming the run.
TEST(BoundsCliTest, TheSurveyGridIsCappedBeforeItIsAllocated) {
  TempDir dir;
  // 5000 rows at 1 Hz and 100 m/s: 500 km, 5e6 grid points at 0.1 m.
  Mat m = Mat::Zero(5000, 10);
  for (int i = 0; i < 5000; ++i) {
    m(i, 0) = i;
    m(i, 1) = 100.0 * i;
    m(i, 2) = 100;
    for (int c = 3; c < 10; ++c) m(i, c) = 0.1 * std::sin(0.7 * i + c);
  }
  std::vector<std::string> names{"t_s", "x_m", "speed_m_per_s"};
  for (auto c : kAccChannels) names.emplace_back(c);
  const std::string run = dir.File("long.csv");
  io::WriteCsv(run, names, m);
  const std::string out = Precious(dir, "e.csv"), iri = Precious(dir, "s.csv");
  // --high-cutoff: a prior this 1 Hz run can resolve, so that the smoother
  // runs and the survey's grid is what is refused.
  ExpectRefused(
      RunCliCapped(2'000'000, {"estimate", "--method", "kalman", "--data", run, "--out", out,
                               "--iri-out", iri, "--low-cutoff", "0.01", "--high-cutoff", "0.03"}),
      {"long.csv", "x_m", "grid points", "limit of 4e+06"}, {out, iri});
}

// train: the weights and the training samples are known before anything is
// allocated; a network too large for its data is refused first (it once
// reached 8 GB before refusing), here under a 2 GB cap.
TEST(BoundsCliTest, TrainRefusesATooLargeNetworkBeforeAllocating) {
  TempDir dir;
  const std::string run = dir.File("long_run.csv");
  MakeRun(dir, 2100, 66, run);  // about 13 200 rows, as reported
  const std::string model = Precious(dir, "m.json");
  ExpectRefused(RunCliCapped(2'000'000, {"train", "--data", run, "--input-delays=-2000:2000",
                                         "--hidden", "10", "--out", model}),
                {"long_run.csv", "too few for a network of"}, {model});
  // Enough values but a network LM cannot hold (p x p matrices): refused
  // naming --hidden's field before the trainer allocates.
  ExpectRefused(RunCliCapped(2'000'000, {"train", "--data", run, "--input-delays", "0:20",
                                         "--hidden", "60", "--out", model}),
                {"hidden", "8192", "scg"}, {model});
}

// iri: a two-sample profile 1e8 m long, the same with 1e6 m segments and a
// 200-row profile spaced 50 km are outside a road's limits: refused at once
// naming the file and line. A sparse profile inside them (gaps of 10 km)
// finishes: work bounded by its samples and segments.
TEST(BoundsCliTest, IriOfSparseOrEnormousProfilesIsBoundedOrRefused) {
  TempDir dir;
  const std::string two = dir.Write("two.txt", "0 0\n99999999 0.1\n");
  ExpectRefused(RunCli({"iri", "--in", two}), {"two.txt:2:", "spacing 1e+08 m"}, {});
  ExpectRefused(RunCli({"iri", "--in", two, "--segment", "1e6"}), {"two.txt:2:"}, {});
  std::string sparse50, sparse10;
  for (int i = 0; i < 200; ++i) {
    sparse50 += std::to_string(50000.0 * i) + " " + std::to_string(0.01 * (i % 7)) + "\n";
    sparse10 += std::to_string(10000.0 * i) + " " + std::to_string(0.01 * (i % 7)) + "\n";
  }
  const std::string p50 = dir.Write("spaced50km.txt", sparse50);
  ExpectRefused(RunCli({"iri", "--in", p50}), {"spaced50km.txt:2:", "spacing 50000 m"}, {});
  const std::string p10 = dir.Write("spaced10km.txt", sparse10);
  const CliResult r = RunCli({"iri", "--in", p10, "--method", "exact", "--segment", "1e5"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "start_m,end_m,iri_m_per_km")) << r.out;
}

// One set of limits for a road: `road --from` does not write a road that
// psd refuses, and simulate refuses a road at x = 1e13.
TEST(BoundsCliTest, RoadsOutsideTheRoadLimitsAreNeitherReadNorWritten) {
  TempDir dir;
  std::string csv = "x_m,left_m,right_m\n";
  for (int i = 0; i < 50; ++i) csv += std::to_string(50000 * i) + ",0.01,0.02\n";
  const std::string coarse = dir.Write("coarse.csv", csv);
  const std::string out = Precious(dir, "road.csv");
  ExpectRefused(RunCli({"road", "--from", coarse, "--out", out}),
                {"coarse.csv:3:", "gap of 50000 m", "limit of 10000 m"}, {out});
  const std::string huge = dir.Write("huge.txt", "0 0\n1e12 0.1\n");
  ExpectRefused(RunCli({"road", "--from", huge, "--out", out}), {"huge.txt:2:", "1e+12 m"}, {out});
  ExpectRefused(RunCli({"psd", "--in", huge}), {"huge.txt:"}, {});
  const std::string far = dir.Write("far.csv",
                                    "x_m,left_m,right_m\n1e13,0,0\n1.00000000000001e13,0,0\n"
                                    "1.00000000000002e13,0,0\n");
  const std::string run = Precious(dir, "run.csv");
  ExpectRefused(RunCli({"simulate", "--road", far, "--out", run}), {"far.csv:2:", "x_m", "1e+12"},
                {run});
  // A sound conversion still reads back through every road reader.
  const std::string fine = dir.Write("fine.txt", "0 0\n0.5 0.001\n1.5 0.002\n2 0.001\n40 0\n");
  const std::string road = dir.File("fine_road.csv");
  ASSERT_EQ(RunCli({"road", "--from", fine, "--out", road}).exit_code, 0);
  EXPECT_EQ(RunCli({"psd", "--in", road}).exit_code, 0);
}

}  // namespace
}  // namespace roadprof::cli
