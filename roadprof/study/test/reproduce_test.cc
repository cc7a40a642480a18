// The quick study end to end through the real CLI binary, as a user runs it:
// outputs exist and are sane, and two runs give identical table3.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "roadprof/common/types.h"
#include "roadprof/study/definition.h"
#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

using roadprof::testing::Exists;
using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

// table3.csv has text columns (road names, classes), which the numeric
// io::ReadCsv refuses: a minimal reader of header + rows of cells.
struct TextTable {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
  std::vector<double> Numbers(const std::string& name) const {
    const size_t c = std::find(names.begin(), names.end(), name) - names.begin();
    std::vector<double> v;
    for (const auto& r : rows) v.push_back(std::stod(r.at(c)));
    return v;
  }
};
TextTable ReadTextCsv(const std::string& path) {
  std::istringstream in(Slurp(path));
  TextTable t;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (t.names.empty())
      t.names = cells;
    else
      t.rows.push_back(cells);
  }
  return t;
}

TEST(ReproduceTest, QuickStudyWritesSaneOutputsAndIsReproducible) {
  TempDir dir;
  const std::string a = dir.File("a"), b = dir.File("b");
  const auto ra = RunCli({"reproduce", "--quick", "--quiet", "--out", a});
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  for (const char* f :
       {"table3.csv", "table3.json", "report.md", "study.toml", "roads/road1.csv", "runs/road3.csv",
        "models/combination_1.json", "estimates/combination_1.csv",
        "figures/combination_1_time.png", "figures/combination_1_psd.svg",
        "figures/training_curves.png", "figures/trainer_comparison.png"})
    EXPECT_TRUE(Exists(a + "/" + f)) << f;

  // Table 3: 2 combinations x (4 wheels + mean), correlations in [-1, 1],
  // the trained network does better than chance on a road it never saw.
  const TextTable t = ReadTextCsv(a + "/table3.csv");
  ASSERT_EQ(t.rows.size(), 10u);
  for (const auto& row : t.rows) EXPECT_EQ(row.size(), t.names.size());
  const auto r = t.Numbers("time_correlation");
  const auto p = t.Numbers("psd_log_correlation");
  const size_t true_class =
      std::find(t.names.begin(), t.names.end(), "true_class") - t.names.begin();
  const size_t est_class =
      std::find(t.names.begin(), t.names.end(), "estimated_class") - t.names.begin();
  // Even the quick study (250 m roads, 25 epochs) estimates a road it never
  // saw, in closed loop, far better than chance; on the E road (combination
  // 1) it gets the class right too (the full study is checked below).
  for (size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_GT(r[i], 0.5) << "row " << i;
    EXPECT_GT(p[i], 0.8) << "row " << i;
    if (i < 4) EXPECT_EQ(t.rows[i][true_class], t.rows[i][est_class]) << "row " << i;
  }
  EXPECT_EQ(t.rows[4][5], "mean");
  EXPECT_DOUBLE_EQ(t.Numbers("paper_time_correlation")[0], 0.95);

  const auto j = nlohmann::json::parse(Slurp(a + "/table3.json"));
  EXPECT_EQ(j["format"], "roadprof.table3");
  EXPECT_EQ(j["combinations"].size(), 2u);
  EXPECT_FALSE(j["trainer_comparison"].empty());
  const std::string report = Slurp(a + "/report.md");
  EXPECT_NE(report.find("closed loop"), std::string::npos);
  EXPECT_NE(report.find("figures/combination_1_psd.png"), std::string::npos);

  // Same study, same seeds: the same table, to the last digit.
  const auto rb =
      RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--threads", "1", "--out", b});
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_EQ(Slurp(a + "/table3.csv"), Slurp(b + "/table3.csv"));
}

TEST(ReproduceTest, BadStudyFileIsRefusedNamingFileLineAndKey) {
  TempDir dir;
  const std::string study = dir.Write("s.toml", "name = \"x\"\nspeed_m_per_s = 30\nsped = 3\n");
  const auto r = RunCli({"reproduce", "--study", study, "--out", dir.File("out")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(study + ":3: field 'sped': unknown key"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists(dir.File("out") + "/table3.csv"));

  const std::string bad = dir.Write("b.toml", "[[roads]]\nname = \"r\"\nclass = \"Q\"\n");
  const auto rb = RunCli({"reproduce", "--study", bad, "--out", dir.File("out2")});
  EXPECT_EQ(rb.exit_code, 2);
  EXPECT_NE(rb.err.find("roads[0].class"), std::string::npos) << rb.err;
  EXPECT_FALSE(Exists(dir.File("out2")));
}

TEST(ReproduceTest, HelpShowsDefaults) {
  const auto r = RunCli({"reproduce", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--out TEXT=results"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--quick"), std::string::npos);
}

}  // namespace
}  // namespace roadprof::study

namespace roadprof::study {
namespace {

TEST(ReproduceTest, BadVehicleFileIsRefusedBeforeAnyOutput) {
  roadprof::testing::TempDir dir;
  const std::string vehicle = dir.Write("v.toml", "wheelbase_m = -1\n");
  std::string study = StudyToToml(QuickStudy());
  study.insert(study.find("speed_m_per_s"), "vehicle_file = \"" + vehicle + "\"\n");
  const auto r = roadprof::testing::RunCli(
      {"reproduce", "--study", dir.Write("s.toml", study), "--out", dir.File("out")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(vehicle), std::string::npos) << r.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("out"))) << "nothing written on bad input";
}

}  // namespace
}  // namespace roadprof::study

namespace roadprof::study {
namespace {

// The paper's whole study (issue 5's claims), about 30-60 s on two cores:
// every combination's closed-loop correlation (mean of the four wheels) at
// or above the paper's Table 3 value, and every test road's ISO class
// recovered on every wheel.
TEST(ReproduceTest, PaperStudyBeatsTable3InTimeAndRecoversTheClass) {
  roadprof::testing::TempDir dir;
  const auto run = roadprof::testing::RunCli(
      {"reproduce", "--quiet", "--no-figures", "--out", dir.File("paper")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(roadprof::testing::Slurp(dir.File("paper/table3.json")));
  ASSERT_EQ(j["combinations"].size(), 5u);
  for (const auto& c : j["combinations"]) {
    EXPECT_GE(c["mean"]["time_correlation"].get<double>(),
              c["paper"]["time_correlation"].get<double>())
        << "combination " << c["combination"];
    for (const auto& [wheel, w] : c["wheels"].items())
      EXPECT_EQ(w["true_class"], w["estimated_class"])
          << "combination " << c["combination"] << " wheel " << wheel;
  }
}

}  // namespace
}  // namespace roadprof::study

namespace roadprof::study {
namespace {

// Every command answers --help with its options, defaults and units.
TEST(CliHelpTest, EveryCommandShowsDefaultsAndUnits) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> expect = {
      {"road", {"--length FLOAT=1000", "m"}},
      {"psd", {"--overlap FLOAT=0.5"}},
      {"classify", {"--band", "cycle/m"}},
      {"iri", {"m/km"}},
      {"vehicle", {"--vehicle", "TOML"}},
      {"simulate", {"--speed FLOAT=30", "m/s", "--rate FLOAT=200", "Hz"}},
      {"train", {"--epochs INT=1000", "--input-delays TEXT=-20:2:20", "--skip-s FLOAT=0", ", s"}},
      {"estimate", {"--model", "--open-loop"}},
      {"evaluate", {"--band TEXT=0.1,1", "cycle/m", "--skip-m FLOAT=0", ", m"}},
      {"reproduce", {"--out TEXT=results", "--threads INT=0"}}};
  for (const auto& [cmd, needles] : expect) {
    const auto r = roadprof::testing::RunCli({cmd, "--help"});
    EXPECT_EQ(r.exit_code, 0) << cmd;
    for (const auto& n : needles) EXPECT_NE(r.out.find(n), std::string::npos) << cmd << ": " << n;
  }
  const auto top = roadprof::testing::RunCli({"--help"});
  for (const auto& [cmd, needles] : expect) EXPECT_NE(top.out.find(cmd), std::string::npos) << cmd;
  EXPECT_EQ(roadprof::testing::RunCli({"--version"}).exit_code, 0);
}

}  // namespace
}  // namespace roadprof::study
