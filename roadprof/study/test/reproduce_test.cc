// The quick study end to end through the real CLI binary, as a user runs it:
// outputs exist and are sane, and two runs give identical table3.csv.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

size_t Col(const TextTable& t, const std::string& name) {
  const size_t c = std::find(t.names.begin(), t.names.end(), name) - t.names.begin();
  EXPECT_LT(c, t.names.size()) << name;
  return c;
}

TEST(ReproduceTest, QuickStudyWritesSaneOutputsAndIsReproducible) {
  TempDir dir;
  const std::string a = dir.File("a"), b = dir.File("b");
  const auto ra = RunCli({"reproduce", "--quick", "--quiet", "--out", a});
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  for (const char* f :
       {"table3.csv", "table3.json", "report.md", "study.toml", "timings.json", "roads/road1.csv",
        "roads/null_baseline/road3.csv", "runs/road3.csv", "models/combination_1.json",
        "models/paper_narx_combination_1.json", "estimates/combination_1.csv",
        "estimates/paper_narx_combination_2.csv", "estimates/kalman_combination_2.csv",
        "figures/combination_1_time.png", "figures/combination_1_psd.svg",
        "figures/training_curves.png", "figures/trainer_comparison.png"})
    EXPECT_TRUE(Exists(a + "/" + f)) << f;
  // Nothing left beside the folder: no temporary folder, no lock file.
  EXPECT_EQ(dir.List().size(), 1u);

  // Table 3: 2 networks and the Kalman smoother x 2 combinations x (4 wheels
  // + mean), correlations
  // in [-1, 1], the trained networks do better than chance on a road they
  // never saw, the null baseline does not.
  const TextTable t = ReadTextCsv(a + "/table3.csv");
  ASSERT_EQ(t.rows.size(), 30u);
  for (const auto& row : t.rows) EXPECT_EQ(row.size(), t.names.size());
  const auto r = t.Numbers("time_correlation");
  const auto p = t.Numbers("psd_log_correlation");
  const auto nr = t.Numbers("null_time_correlation");
  const auto np = t.Numbers("null_psd_log_correlation");
  const auto db = t.Numbers("psd_level_error_mean_db");
  const auto iri = t.Numbers("iri_mean_abs_error_pct");
  const size_t network = Col(t, "network"), wheel = Col(t, "wheel");
  const size_t true_class = Col(t, "true_class"), est_class = Col(t, "estimated_class");
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const bool paper = t.rows[i][network] == "paper_narx";
    EXPECT_EQ(t.rows[i][network], i < 10   ? "default"
                                  : i < 20 ? "paper_narx"
                                           : "kalman")
        << "row " << i;
    EXPECT_EQ(t.rows[i][wheel] == "mean", i % 5 == 4) << "row " << i;
    // Quick study (250 m roads, 25 epochs), closed loop on a road the
    // network never saw. Measured over network seeds 1-5 (both networks'
    // seeds changed): default network r 0.42-0.92 per wheel (combination
    // 1: 0.78-0.92, combination 2: 0.42-0.73), PSD log r 0.89-0.98. The
    // paper's network with 25 + 5 closed-loop epochs ranges from collapse
    // to 0.85 (r 0.005-0.85, PSD log r -0.27-0.97): it never anticorrelates
    // (thresholds: r > -0.15, PSD log r > -0.5, margins of about 0.15 and
    // 0.25 below the least measured); the full study scores it.
    // The Kalman smoother trains nothing (no seed): r 0.88-0.89 per wheel on
    // combination 1 (E), 0.57-0.58 on combination 2 (F, tyres often in the
    // air), PSD log r 0.96-0.97; it shares the default network's bounds.
    if (paper) {
      EXPECT_GT(r[i], -0.15) << "row " << i;
      EXPECT_LE(r[i], 1.0) << "row " << i;
      EXPECT_GT(p[i], -0.5) << "row " << i;
    } else {
      EXPECT_GT(r[i], 0.3) << "row " << i;
      EXPECT_GT(p[i], 0.8) << "row " << i;
    }
    // The null baseline, an independent road of the class (synthesis, not
    // training: the same for every network seed): |r| 0.01-0.11 per wheel,
    // PSD log r 0.974-0.993.
    EXPECT_LT(std::abs(nr[i]), 0.25) << "row " << i;
    EXPECT_GT(np[i], 0.9) << "row " << i;
    EXPECT_GE(db[i], 0.0);
    EXPECT_GE(iri[i], 0.0);
    // The default network gets the E road's class (combination 1) right
    // (on every wheel for seeds 1-5).
    if (!paper && i < 4) {
      EXPECT_EQ(t.rows[i][true_class], t.rows[i][est_class]) << "row " << i;
    }
  }
  EXPECT_EQ(t.rows[4][wheel], "mean");
  EXPECT_DOUBLE_EQ(t.Numbers("paper_time_correlation")[0], 0.95);

  const auto j = nlohmann::json::parse(Slurp(a + "/table3.json"));
  EXPECT_EQ(j["format"], "roadprof.table3");
  EXPECT_EQ(j["combinations"].size(), 2u);
  EXPECT_EQ(j["paper_network"].size(), 2u);
  EXPECT_EQ(j["paper_network"][0]["network"], "paper_narx");
  ASSERT_EQ(j["kalman"].size(), 2u);
  EXPECT_EQ(j["kalman"][0]["network"], "kalman");
  EXPECT_GT(j["kalman"][0]["mean_nis"].get<double>(), 0.0);
  EXPECT_GT(j["paper_network"][0]["training"]["closed_loop"]["epochs"].get<int>(), 0);
  EXPECT_TRUE(j["combinations"][0]["null_baseline"]["wheels"].contains("rr"));
  EXPECT_FALSE(j["trainer_comparison"].empty());
  EXPECT_EQ(Slurp(a + "/table3.json").find("time_s"), std::string::npos);
  const std::string report = Slurp(a + "/report.md");
  EXPECT_NE(report.find("closed loop"), std::string::npos);
  EXPECT_NE(report.find("figures/combination_1_psd.png"), std::string::npos);
  EXPECT_NE(report.find("null baseline"), std::string::npos);
  EXPECT_NE(report.find("the paper's network (open loop, then closed loop)"), std::string::npos);
  EXPECT_NE(report.find("the Kalman smoother (no training)"), std::string::npos);

  // The estimates carry their run's identity: evaluate scores them against
  // their own run without a warning, and refuses another run's truth.
  const auto ev = RunCli({"evaluate", "--truth", a + "/runs/road3.csv", "--estimate",
                          a + "/estimates/combination_1.csv", "--skip-m", "10"});
  EXPECT_EQ(ev.exit_code, 0) << ev.err;
  EXPECT_EQ(ev.err.find("warning"), std::string::npos) << ev.err;
  const auto wrong = RunCli({"evaluate", "--truth", a + "/runs/road1.csv", "--estimate",
                             a + "/estimates/combination_1.csv"});
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("another run"), std::string::npos) << wrong.err;

  // Same study, same seeds, another thread count: the same result files,
  // byte for byte (timings are in timings.json only).
  const auto rb =
      RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--threads", "1", "--out", b});
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  for (const char* f :
       {"table3.csv", "table3.json", "report.md", "study.toml", "estimates/combination_1.csv",
        "models/combination_2.json", "models/paper_narx_combination_1.json"})
    EXPECT_EQ(Slurp(a + "/" + f), Slurp(b + "/" + f)) << f;
}

// A results folder is always one whole run.
TEST(ReproduceTest, OutFolderIsReplacedWholeLockedAndNeverAStrangerFolder) {
  TempDir dir;
  const std::string out = dir.File("out");
  // A folder that is not a results folder is refused and left alone.
  std::filesystem::create_directories(out);
  dir.Write("out/thesis.tex", "precious");
  auto r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a roadprof results folder"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(out + "/thesis.tex"), "precious");

  // Nor is one that only looks like results (table3.csv and study.toml but
  // no .roadprof-results marker: a user's files, or an older roadprof's
  // results, which the user is told to remove).
  dir.Write("out/table3.csv", "old");
  dir.Write("out/study.toml", "old");
  r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("remove it yourself (rm -r " + out + ")"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(out + "/thesis.tex"), "precious");
  std::filesystem::remove_all(out);

  // Temporary folders of killed runs: roadprof's (marked) removed, a
  // stranger's with the same prefix kept.
  // A run killed while it wrote its marker leaves only the marker's
  // temporary: that folder is roadprof's too.
  std::filesystem::create_directories(dir.File(".out.tmp.1"));
  std::filesystem::create_directories(dir.File(".out.tmp.2"));
  std::filesystem::create_directories(dir.File(".out.tmp.3"));
  dir.Write(".out.tmp.1/keep.txt", "mine");
  dir.Write(".out.tmp.2/.roadprof-results", "roadprof results 1\n");
  dir.Write(".out.tmp.3/.roadprof-tmp-abcdefghijkl-.roadprof-results", "roadprof res");
  r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Slurp(out + "/.roadprof-results").rfind("roadprof results 1\n", 0), 0u);
  EXPECT_EQ(Slurp(dir.File(".out.tmp.1/keep.txt")), "mine");
  EXPECT_FALSE(Exists(dir.File(".out.tmp.2")));
  EXPECT_FALSE(Exists(dir.File(".out.tmp.3")));
  std::filesystem::remove_all(dir.File(".out.tmp.1"));

  // An earlier results folder (marked) with a stale file of another study:
  // replaced whole, the stale file gone.
  dir.Write("out/combination_3.csv", "stale");
  dir.Write("out/table3.csv", "old");
  r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(Exists(out + "/combination_3.csv"));
  EXPECT_NE(Slurp(out + "/table3.csv"), "old");
  const std::string table = Slurp(out + "/table3.csv");

  // A run while another holds the lock is refused, and writes nothing.
  {
    const std::string lock = dir.File(".out.lock");
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX), 0);
    r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", out});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("being written by another roadprof reproduce"), std::string::npos)
        << r.err;
    ::close(fd);
    std::filesystem::remove(lock);
  }
  EXPECT_EQ(Slurp(out + "/table3.csv"), table);

  // A run killed half-way leaves the folder as it was; the next run clears
  // its temporary folder. (The paper's full study, not the quick one, which
  // can finish inside the second: it trains for over a minute of CPU.)
  // --foreground: timeout kills the run alone and waits for it; without it,
  // timeout sends SIGKILL to its whole process group, itself included, and
  // returns while the killed run may still hold its lock.
  const std::string cmd = std::string("timeout --foreground -s KILL 1 ") + ROADPROF_CLI +
                          " reproduce --quiet --no-figures --out " + out + " >/dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_EQ(Slurp(out + "/table3.csv"), table);
  r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> left = dir.List();
  EXPECT_EQ(left, std::vector<std::string>{"out"});
}

TEST(ReproduceTest, NonsenseThreadCountIsRefusedBeforeAnyOutput) {
  TempDir dir;
  for (const char* n : {"1000000", "-1", "257"}) {
    const auto r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--threads", n,
                           "--out", dir.File("out")});
    EXPECT_EQ(r.exit_code, 2) << n << ": " << r.err;
    EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
    EXPECT_TRUE(dir.List().empty()) << n;
  }
}

// The vehicle sensitivity row: with the study's own vehicle as the "other
// reading" it must reproduce combination 1's row exactly; a missing file
// skips the row with a note.
TEST(ReproduceTest, SensitivityRowUsesTheOtherVehicleOrSaysWhyNot) {
  TempDir dir;
  const std::string vehicle = dir.Write(
      "jeep_other_reading.toml", Slurp(std::string(ROADPROF_DATA_DIR) + "/vehicles/jeep.toml"));
  std::string text = StudyToToml(QuickStudy());
  text += "\n[sensitivity]\nvehicle_file = \"" + vehicle + "\"\ncombination = 1\n";
  text.replace(text.find("[paper_network]\nenabled = true"), 30,
               "[paper_network]\nenabled = false");
  text.replace(text.find("[kalman]\nenabled = true"), 23, "[kalman]\nenabled = false");
  const auto r = RunCli({"reproduce", "--study", dir.Write("s.toml", text), "--quiet",
                         "--no-figures", "--out", dir.File("out")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const TextTable t = ReadTextCsv(dir.File("out/table3.csv"));
  ASSERT_EQ(t.rows.size(), 15u);
  const size_t veh = Col(t, "vehicle");
  EXPECT_EQ(t.rows[0][veh], "jeep");
  EXPECT_EQ(t.rows[10][veh], "jeep_other_reading");
  for (size_t i = 0; i < 5; ++i)
    for (size_t c = 0; c < t.names.size(); ++c)
      if (c != veh) {
        EXPECT_EQ(t.rows[i][c], t.rows[10 + i][c]) << t.names[c];
      }
  EXPECT_NE(Slurp(dir.File("out/report.md")).find("Sensitivity to the vehicle model"),
            std::string::npos);

  text.replace(text.find(vehicle), vehicle.size(), dir.File("absent.toml"));
  const auto m = RunCli({"reproduce", "--study", dir.Write("s2.toml", text), "--quiet",
                         "--no-figures", "--out", dir.File("out2")});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(ReadTextCsv(dir.File("out2/table3.csv")).rows.size(), 10u);
  EXPECT_NE(Slurp(dir.File("out2/report.md")).find("does not exist"), std::string::npos);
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

// The paper's whole study  with roadprof's default
// network: every combination's closed-loop correlation (mean of the four
// wheels) at or above the paper's Table 3 value, and every test road's ISO
// class recovered on every wheel. Measured over network seeds 1-3: r =
// 0.957-0.958, 0.843-0.850, 0.891-0.901, 0.838-0.841, 0.939-0.942 for
// combinations 1-5 (paper 0.95, 0.81, 0.80, 0.82, 0.81): the smallest
// margin, 0.007 (combination 1), is ten times the spread over seeds; every
// class recovered for every seed. The paper's network rows and the trainer
// comparison are left out here to keep the test short (the quick study
// covers them).
TEST(ReproduceTest, PaperStudyBeatsTable3InTimeAndRecoversTheClass) {
  roadprof::testing::TempDir dir;
  StudyDefinition study = PaperStudy();
  study.paper_network_rows = false;
  study.compare_algorithms = {train::Trainer::kLm};
  study.compare_paper_network = false;
  study.sensitivity_vehicle_file.clear();
  const auto run = roadprof::testing::RunCli(
      {"reproduce", "--study", dir.Write("paper.toml", StudyToToml(study)), "--quiet",
       "--no-figures", "--out", dir.File("paper")});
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
      {"simulate", {"--speed NUMBER|FILE=30", "m/s", "--rate FLOAT=200", "Hz"}},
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

namespace roadprof::study {
namespace {

using roadprof::testing::Exists;
using roadprof::testing::RunCli;
using roadprof::testing::ShellQuote;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> ListFolder(const std::string& path) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(path))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The study's trainings as independent jobs on an existing
// engine (here xargs -P 2 running each line with sh -c, as GNU parallel or a
// Slurm array task does), merged into the same results as the single run.
TEST(ReproduceJobsTest, QuickPlanThroughXargsMergesToTheSingleProcessResults) {
  TempDir dir;
  const std::string out = dir.File("jobs"), single = dir.File("single");
  const auto p = RunCli({"reproduce", "--quick", "--quiet", "--plan", "--out", out});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  // One line per training: the paper's and the default network on each of
  // the two training sets, and the two comparison variants (SCG, the
  // paper's NARX open loop).
  const std::vector<std::string> lines = Lines(Slurp(out + ".plan"));
  const std::vector<std::string> jobs = {"paper_narx_1", "paper_narx_2", "default_1",
                                         "default_2",    "compare_scg",  "compare_paper_narx"};
  ASSERT_EQ(lines.size(), jobs.size()) << Slurp(out + ".plan");
  for (size_t i = 0; i < jobs.size(); ++i) {
    EXPECT_NE(lines[i].find(" reproduce --quick --only " + jobs[i] + " --out " + out),
              std::string::npos)
        << lines[i];
  }
  EXPECT_NE(p.out.find("--merge"), std::string::npos) << p.out;
  EXPECT_FALSE(Exists(out)) << "a plan trains and writes no results";

  const std::string cmd =
      "xargs -d '\\n' -P 2 -n 1 sh -c < " + ShellQuote(out + ".plan") + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::vector<std::string> sorted = jobs;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(ListFolder(out + ".jobs"), sorted) << "one folder per job, no temporary left";
  for (const char* f : {"model.json", "job.json", "study.toml"})
    EXPECT_TRUE(Exists(out + ".jobs/default_1/" + f)) << f;

  const auto m =
      RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--merge", "--out", out});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const auto s = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", single});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  ASSERT_FALSE(Slurp(out + "/table3.csv").empty());
  for (const char* f : {"table3.csv", "table3.json", "report.md", "models/combination_1.json",
                        "models/paper_narx_combination_2.json", "estimates/combination_2.csv",
                        "estimates/kalman_combination_1.csv"})
    EXPECT_EQ(Slurp(out + "/" + f), Slurp(single + "/" + f)) << f;

  // A job made from another study definition (the same jobs, another study
  // name) is refused by name, and the merged results stay as they were.
  std::string text = StudyToToml(QuickStudy());
  text.replace(text.find("name = \"quick\""), 14, "name = \"other\"");
  const auto o = RunCli({"reproduce", "--study", dir.Write("other.toml", text), "--quiet", "--only",
                         "compare_scg", "--out", out});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::string table = Slurp(out + "/table3.csv");
  const auto f =
      RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--merge", "--out", out});
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_NE(f.err.find("job compare_scg made from a different study definition"), std::string::npos)
      << f.err;
  EXPECT_EQ(Slurp(out + "/table3.csv"), table);
}

TEST(ReproduceJobsTest, MergeWithAMissingJobIsRefusedNamingItAndWritesNothing) {
  TempDir dir;
  const std::string out = dir.File("out");
  // One job, twice: the second run replaces the first's output whole.
  for (int k = 0; k < 2; ++k) {
    const auto j =
        RunCli({"reproduce", "--quick", "--quiet", "--only", "default_1", "--out", out + "/"});
    ASSERT_EQ(j.exit_code, 0) << j.err;
  }
  EXPECT_EQ(ListFolder(out + ".jobs"), std::vector<std::string>{"default_1"});
  const auto m = RunCli({"reproduce", "--quick", "--quiet", "--merge", "--out", out});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("no output of jobs paper_narx_1, paper_narx_2, default_2, compare_scg, "
                       "compare_paper_narx"),
            std::string::npos)
      << m.err;
  EXPECT_NE(m.err.find("--only paper_narx_1"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("nothing written"), std::string::npos) << m.err;
  EXPECT_EQ(dir.List(), std::vector<std::string>{"out.jobs"}) << "no results, lock or temporary";

  // A job killed while it trains leaves no output of it (the paper's full
  // study: its paper_narx_1 trains for several seconds).
  const std::string cmd = std::string("timeout --foreground -s KILL 1 ") + ROADPROF_CLI +
                          " reproduce --quiet --only paper_narx_1 --out " +
                          ShellQuote(dir.File("full")) + " >/dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_FALSE(Exists(dir.File("full.jobs/paper_narx_1")));
}

TEST(ReproduceJobsTest, JobFlagsRefuseAFieldStudyAnUnknownJobAndEachOther) {
  TempDir dir;
  const std::string field = std::string(ROADPROF_DATA_DIR) + "/studies/field.toml";
  for (const char* flag : {"--plan", "--merge"}) {
    const auto r = RunCli({"reproduce", "--study", field, flag, "--out", dir.File("out")});
    EXPECT_EQ(r.exit_code, 2) << flag;
    EXPECT_NE(r.err.find("is a field study"), std::string::npos) << r.err;
  }
  const auto u = RunCli({"reproduce", "--quick", "--only", "nonsense", "--out", dir.File("out")});
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_NE(u.err.find("--only"), std::string::npos) << u.err;
  EXPECT_NE(u.err.find("default_1, default_2"), std::string::npos) << u.err;
  const auto both = RunCli({"reproduce", "--quick", "--plan", "--merge", "--out", dir.File("out")});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_TRUE(dir.List().empty());
}

// A merge takes each job's network only if its model.json is the one the
// job wrote (the content hash in job.json) and is the job's network. The
// jobs the cases need (read in plan order: the paper network's come first),
// trained once.
class MergeRefusesTamperedJobsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    for (const char* job : {"paper_narx_1", "paper_narx_2", "default_1"}) {
      const auto r =
          RunCli({"reproduce", "--quick", "--quiet", "--only", job, "--out", dir_->File("jobs")});
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  // A fresh copy of the trained jobs for --out `name`; returns its jobs folder.
  static std::string Jobs(const std::string& name) {
    const std::string jobs = dir_->File(name + ".jobs");
    std::filesystem::copy(dir_->File("jobs.jobs"), jobs, std::filesystem::copy_options::recursive);
    return jobs;
  }
  // `reproduce --merge --out name`: refused, exit 2, naming the job and its
  // model file, with nothing written beside the jobs.
  static void ExpectRefused(const std::string& name, const std::string& job,
                            const std::vector<std::string>& says) {
    const auto m = RunCli(
        {"reproduce", "--quick", "--quiet", "--no-figures", "--merge", "--out", dir_->File(name)});
    EXPECT_EQ(m.exit_code, 2) << name << ": " << m.err;
    EXPECT_NE(m.err.find(dir_->File(name + ".jobs/" + job + "/model.json") + ":"),
              std::string::npos)
        << m.err;
    EXPECT_NE(m.err.find("job " + job + ": "), std::string::npos) << m.err;
    for (const auto& s : says) EXPECT_NE(m.err.find(s), std::string::npos) << m.err;
    EXPECT_FALSE(Exists(dir_->File(name))) << name;
  }
  static std::string Field(const std::string& job_json, const std::string& key) {
    return nlohmann::json::parse(Slurp(job_json)).at(key).get<std::string>();
  }
  static void SetField(const std::string& job_json, const std::string& key,
                       const std::string& value) {
    nlohmann::json j = nlohmann::json::parse(Slurp(job_json));
    j[key] = value;
    std::ofstream(job_json) << j.dump(2) << "\n";
  }
  static TempDir* dir_;
};
TempDir* MergeRefusesTamperedJobsTest::dir_ = nullptr;

const char* const kNotTheModel = "model.json is not the model the job wrote";

TEST_F(MergeRefusesTamperedJobsTest, AnotherJobsModel) {
  const std::string jobs = Jobs("other");
  std::filesystem::copy_file(jobs + "/paper_narx_2/model.json", jobs + "/paper_narx_1/model.json",
                             std::filesystem::copy_options::overwrite_existing);
  ExpectRefused("other", "paper_narx_1", {kNotTheModel, "nothing written"});
}

TEST_F(MergeRefusesTamperedJobsTest, HalvedWeights) {
  const std::string jobs = Jobs("halved");
  const std::string model = jobs + "/paper_narx_1/model.json";
  nlohmann::json j = nlohmann::json::parse(Slurp(model));
  for (auto& w : j["weights"]) w = w.get<double>() / 2;
  std::ofstream(model) << j.dump(2) << "\n";
  ExpectRefused("halved", "paper_narx_1", {kNotTheModel});
}

TEST_F(MergeRefusesTamperedJobsTest, AModelFromRoadprofTrain) {
  const std::string jobs = Jobs("train");
  const std::string road = dir_->File("train_road.csv"), run = dir_->File("train_run.csv");
  ASSERT_EQ(RunCli({"road", "--class", "E", "--length", "100", "--out", road}).exit_code, 0);
  ASSERT_EQ(RunCli({"simulate", "--road", road, "--out", run}).exit_code, 0);
  const auto t = RunCli({"train", "--data", run, "--epochs", "2", "--input-delays=-8:2:8",
                         "--quiet", "--out", jobs + "/default_1/model.json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  ExpectRefused("train", "default_1", {kNotTheModel});
}

TEST_F(MergeRefusesTamperedJobsTest, ThePaperNetworkInTheDefaultsPlace) {
  const std::string jobs = Jobs("paper");
  std::filesystem::copy_file(jobs + "/paper_narx_1/model.json", jobs + "/default_1/model.json",
                             std::filesystem::copy_options::overwrite_existing);
  ExpectRefused("paper", "default_1", {kNotTheModel});
  // With the record's hash made to match, the network itself is refused.
  SetField(jobs + "/default_1/job.json", "model_hash",
           Field(jobs + "/paper_narx_1/job.json", "model_hash"));
  ExpectRefused("paper", "default_1",
                {"the model is not the job's network (its input delays are [0,1,2], the job's "
                 "[-8,-6,-4,-2,0,2,4,6,8])"});
}

// FNV-1a 64 of a file's bytes, as the job record holds it.
std::string ContentHashOf(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[32];
  std::snprintf(hex, sizeof hex, "fnv1a64 %016llx", static_cast<unsigned long long>(h));
  return hex;
}

// A "training" value nested 50 000 deep once crashed the merge (SIGSEGV)
// while it wrote the model back; now the reader refuses it (exit 2).
TEST_F(MergeRefusesTamperedJobsTest, ATrainingValueNested50000Deep) {
  const std::string jobs = Jobs("deep");
  const std::string model = jobs + "/paper_narx_1/model.json";
  nlohmann::json j = nlohmann::json::parse(Slurp(model));
  j["training"] = "@@";
  std::string text = j.dump(2) + "\n";
  const std::string deep = std::string(50000, '[') + std::string(50000, ']');
  text.replace(text.find("\"@@\""), 4, deep);
  std::ofstream(model) << text;
  SetField(jobs + "/paper_narx_1/job.json", "model_hash", ContentHashOf(text));
  ExpectRefused("deep", "paper_narx_1", {"nested deeper than 64 levels"});
}

}  // namespace
}  // namespace roadprof::study
