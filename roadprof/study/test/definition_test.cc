#include "roadprof/study/definition.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "roadprof/common/error.h"
#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

TEST(StudyDefinitionTest, PaperStudyIsTables1And2) {
  const StudyDefinition s = PaperStudy();
  EXPECT_NO_THROW(s.Validate());
  ASSERT_EQ(s.roads.size(), 4u);
  EXPECT_EQ(s.roads[0].synthesis.road_class, 'E');
  EXPECT_EQ(s.roads[1].synthesis.road_class, 'F');
  ASSERT_EQ(s.combinations.size(), 5u);
  EXPECT_EQ(s.combinations[3].train_roads.size(), 2u);
  EXPECT_EQ(s.combinations[3].test_road, "road4");
  EXPECT_DOUBLE_EQ(s.combinations[0].paper_time_correlation, 0.95);
  EXPECT_DOUBLE_EQ(s.speed_m_per_s, 30.0);
}

// A study file written by hand, every key set away from its default: the
// reader must see each value (a key the reader forgot would keep its
// default and fail here), and the writer must write each back (a key the
// writer forgot would read back as the default).
constexpr const char* kHandWritten = R"(name = "hand"
vehicle_file = "v.toml"
speed_m_per_s = 25
rate_hz = 400
noise_rms_m_per_s2 = 0.25
noise_seed = 9
skip_m = 40.5

[[roads]]
name = "a"
class = "D"
length_m = 800
spacing_m = 0.1
band_min_cycle_per_m = 0.2
band_max_cycle_per_m = 2
seed = 11
amplitudes = "random"
role = "training"

[[roads]]
name = "b"
class = "B"
gd_n0_m3 = 3e-4
length_m = 700
spacing_m = 0.04
band_min_cycle_per_m = 0.15
band_max_cycle_per_m = 1.5
seed = 12
amplitudes = "fixed"
role = "test"

[network]
hidden = [5, 4]
input_delays = "0:3"
feedback_delays = "none"
algorithm = "scg"
epochs = 77
max_fail = 4
restarts = 2
seed = 5
closed_loop_epochs = 3
closed_loop_window_s = 4

[paper_network]
enabled = false
hidden = [3]
input_delays = "0:1"
feedback_delays = "1"
algorithm = "bfgs"
epochs = 12
max_fail = 3
restarts = 1
seed = 8
closed_loop_epochs = 0
closed_loop_window_s = 6

[kalman]
enabled = false
noise_rms_m_per_s2 = 0.5

[[combinations]]
id = 1
train = ["a"]
test = "b"
paper_time_correlation = 0.5
paper_psd_correlation = 0.6

[compare]
algorithms = ["scg"]
combination = 1
paper_network = false

[sensitivity]
vehicle_file = "other.toml"
combination = 1
)";

void ExpectHandWritten(const StudyDefinition& s) {
  EXPECT_EQ(s.name, "hand");
  EXPECT_EQ(s.vehicle_file, "v.toml");
  EXPECT_EQ(s.speed_m_per_s, 25);
  EXPECT_EQ(s.rate_hz, 400);
  EXPECT_EQ(s.noise_rms_m_per_s2, 0.25);
  EXPECT_EQ(s.noise_seed, 9u);
  EXPECT_EQ(s.skip_m, 40.5);
  ASSERT_EQ(s.roads.size(), 2u);
  const RoadSpec& a = s.roads[0];
  EXPECT_EQ(a.name, "a");
  EXPECT_EQ(a.synthesis.road_class, 'D');
  EXPECT_EQ(a.synthesis.length_m, 800);
  EXPECT_EQ(a.synthesis.spacing_m, 0.1);
  EXPECT_EQ(a.synthesis.n_min_cpm, 0.2);
  EXPECT_EQ(a.synthesis.n_max_cpm, 2);
  EXPECT_EQ(a.synthesis.seed, 11u);
  EXPECT_EQ(a.synthesis.amplitudes, road::Amplitudes::kRandom);
  EXPECT_EQ(a.role, "training");
  const RoadSpec& b = s.roads[1];
  EXPECT_EQ(b.synthesis.road_class, 'B');
  EXPECT_EQ(b.synthesis.gd_n0_m3, 3e-4);
  EXPECT_EQ(b.synthesis.length_m, 700);
  EXPECT_EQ(b.synthesis.spacing_m, 0.04);
  EXPECT_EQ(b.synthesis.n_min_cpm, 0.15);
  EXPECT_EQ(b.synthesis.n_max_cpm, 1.5);
  EXPECT_EQ(b.synthesis.seed, 12u);
  EXPECT_EQ(b.synthesis.amplitudes, road::Amplitudes::kFixed);
  EXPECT_EQ(b.role, "test");
  for (const NetworkSpec* n : {&s.network, &s.paper_network}) {
    const bool main = n == &s.network;
    EXPECT_EQ(n->hidden, main ? std::vector<int>({5, 4}) : std::vector<int>({3}));
    EXPECT_EQ(n->input_delays, main ? std::vector<int>({0, 1, 2, 3}) : std::vector<int>({0, 1}));
    EXPECT_EQ(n->feedback_delays, main ? std::vector<int>{} : std::vector<int>({1}));
    EXPECT_EQ(n->algorithm, main ? train::Trainer::kScg : train::Trainer::kBfgs);
    EXPECT_EQ(n->epochs, main ? 77 : 12);
    EXPECT_EQ(n->max_fail, main ? 4 : 3);
    EXPECT_EQ(n->restarts, main ? 2 : 1);
    EXPECT_EQ(n->seed, main ? 5u : 8u);
    EXPECT_EQ(n->closed_loop_epochs, main ? 3 : 0);
    EXPECT_EQ(n->closed_loop_window_s, main ? 4 : 6);
  }
  EXPECT_FALSE(s.paper_network_rows);
  EXPECT_FALSE(s.kalman_rows);
  EXPECT_EQ(s.kalman_noise_rms_m_per_s2, 0.5);
  ASSERT_EQ(s.combinations.size(), 1u);
  EXPECT_EQ(s.combinations[0].id, 1);
  EXPECT_EQ(s.combinations[0].train_roads, std::vector<std::string>({"a"}));
  EXPECT_EQ(s.combinations[0].test_road, "b");
  EXPECT_EQ(s.combinations[0].paper_time_correlation, 0.5);
  EXPECT_EQ(s.combinations[0].paper_psd_correlation, 0.6);
  EXPECT_EQ(s.compare_algorithms, std::vector<train::Trainer>({train::Trainer::kScg}));
  EXPECT_EQ(s.compare_combination, 1);
  EXPECT_FALSE(s.compare_paper_network);
  EXPECT_EQ(s.sensitivity_vehicle_file, "other.toml");
  EXPECT_EQ(s.sensitivity_combination, 1);
}

TEST(StudyDefinitionTest, TomlReadsAHandWrittenFileAndWritesEveryFieldBack) {
  roadprof::testing::TempDir dir;
  const StudyDefinition s = ReadStudyToml(dir.Write("hand.toml", kHandWritten));
  ExpectHandWritten(s);
  ExpectHandWritten(ReadStudyToml(dir.Write("back.toml", StudyToToml(s))));
}

TEST(StudyDefinitionTest, RefusesTestRoadAmongTrainingRoads) {
  StudyDefinition s = PaperStudy();
  s.combinations[0].train_roads = {"road1", "road3"};
  EXPECT_THROW(s.Validate(), InputError);
}

TEST(StudyDefinitionTest, UnknownKeyNamesFileLineAndKey) {
  roadprof::testing::TempDir dir;
  std::string text = StudyToToml(PaperStudy());
  text.replace(text.find("length_m = 1000"), 15, "lenght_m = 1000");
  const std::string path = dir.Write("s.toml", text);
  try {
    ReadStudyToml(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, path);
    EXPECT_GT(e.where().line, 0);
    EXPECT_EQ(e.where().field, "roads[0].lenght_m");
  }
}

TEST(StudyDefinitionTest, BadValueNamesFileAndField) {
  roadprof::testing::TempDir dir;
  std::string text = StudyToToml(PaperStudy());
  text.replace(text.find("speed_m_per_s = 30"), 18, "speed_m_per_s = -3");
  try {
    ReadStudyToml(dir.Write("s.toml", text));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "speed_m_per_s");
    const int line = 1 + static_cast<int>(std::count(
                             text.begin(), text.begin() + text.find("speed_m_per_s"), '\n'));
    EXPECT_EQ(e.where().line, line) << e.what();  // the line of speed_m_per_s
    EXPECT_NE(std::string(e.what()).find("s.toml"), std::string::npos);
  }
}

// The [network] table is read through NarxOptions's field list: a bad
// delay list, trainer or class names the file, its line and the dotted key.
TEST(StudyDefinitionTest, BadNetworkAndRoadValuesNameFileLineAndKey) {
  roadprof::testing::TempDir dir;
  const std::string good = StudyToToml(PaperStudy());
  for (const auto& [from, to, key] :
       {std::tuple{"input_delays = \"-20:2:20\"", "input_delays = \"-20:x\"",
                   "network.input_delays"},
        {"algorithm = \"lm\"", "algorithm = \"adam\"", "network.algorithm"},
        {"class = \"E\"", "class = \"Z\"", "roads[0].class"},
        {"restarts = 3", "restarts = 0", "paper_network.restarts"}}) {
    std::string text = good;
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, std::string(from).size(), to);
    const std::string path = dir.Write("s.toml", text);
    try {
      ReadStudyToml(path);
      FAIL() << to;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, path);
      EXPECT_EQ(e.where().field, key) << e.what();
      EXPECT_EQ(e.where().line, 1 + std::count(text.begin(), text.begin() + at, '\n')) << e.what();
    }
  }
}

}  // namespace
}  // namespace roadprof::study

namespace roadprof::study {
namespace {

// The shipped study files stay in step with the built-in default.
TEST(StudyDefinitionTest, ShippedStudyFilesMatchTheDefault) {
  const std::string dir = std::string(ROADPROF_DATA_DIR) + "/studies/";
  EXPECT_EQ(StudyToToml(ReadStudyToml(dir + "paper.toml")), StudyToToml(PaperStudy()));
  const StudyDefinition fresh = ReadStudyToml(dir + "paper_new_seeds.toml");
  StudyDefinition expected = PaperStudy();
  expected.name = "paper-new-seeds";
  for (auto& r : expected.roads) r.synthesis.seed += 100;
  EXPECT_EQ(StudyToToml(fresh), StudyToToml(expected));
  StudyDefinition noisy = PaperStudy();
  noisy.name = "paper-noise";
  noisy.noise_rms_m_per_s2 = 0.5;
  EXPECT_EQ(StudyToToml(ReadStudyToml(dir + "paper_noise.toml")), StudyToToml(noisy));
}

// `reproduce --print-study | sed 's/seed = 103/seed = 101/'` made the test
// road 3 the training road 1 again, and the study ran under a heading "test
// roads the network never saw". Refused, naming the file, line and keys,
// before anything is written; as is a copy differing only in class (the
// same phases, scaled).
TEST(StudyDefinitionTest, ATestRoadThatIsATrainingRoadIsRefusedThroughTheBinary) {
  roadprof::testing::TempDir dir;
  const auto p = roadprof::testing::RunCli({"reproduce", "--print-study"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  for (const std::string what : {"seed", "class"}) {
    std::string text = p.out;
    const size_t at = text.find("seed = 103\n");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 10, "seed = 101");
    if (what == "class") text.replace(text.rfind("class = \"E\"", at), 11, "class = \"F\"");
    // The line of road3's seed in the edited file.
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
    const std::string path = dir.Write("leak.toml", text);
    const auto r = roadprof::testing::RunCli(
        {"reproduce", "--study", path, "--quiet", "--out", dir.File("out")});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(path + ":" + std::to_string(line) + ": field 'roads[2].seed': "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("the test road 'road3' of combination 1 is its training road 'road1' "
                         "again: roads[2] and roads[0] have the same seed, length_m, "
                         "band_min_cycle_per_m and band_max_cycle_per_m"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(roadprof::testing::Exists(dir.File("out")));
    // --plan reads the same definition.
    EXPECT_EQ(roadprof::testing::RunCli(
                  {"reproduce", "--study", path, "--plan", "--out", dir.File("out")})
                  .exit_code,
              2);
  }
  // Another seed, or the same seed over another length, is another road.
  std::string text = p.out;
  text.replace(text.find("seed = 103\n"), 10, "seed = 105");
  EXPECT_NO_THROW(ReadStudyToml(dir.Write("ok.toml", text)));
}

// Study and vehicle TOML nested 50 000 deep (a dotted key or header) once
// overflowed the stack (SIGSEGV); refused with exit 2 naming the file and line.
TEST(StudyDefinitionTest, DeeplyNestedTomlIsRefusedThroughTheBinary) {
  roadprof::testing::TempDir dir;
  std::string key = "a";
  for (int i = 1; i < 50000; ++i) key += ".a";
  for (const std::string& text : {"name = \"x\"\n[" + key + "]\nb = 1\n", key + " = 1\n"}) {
    const std::string path = dir.Write("deep.toml", text);
    const int line = text[0] == 'n' ? 2 : 1;
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"reproduce", "--study", path, "--plan", "--out", dir.File("out")},
             {"vehicle", "--vehicle", path}}) {
      const auto r = roadprof::testing::RunCli(args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
      EXPECT_NE(r.err.find(path + ":" + std::to_string(line) +
                           ": invalid TOML: a key of more than 16 dotted parts"),
                std::string::npos)
          << r.err;
    }
  }
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("out")));
}

// Written by hand, every key given a value other than the default: the
// reader must take each (a key both the writer and the reader forgot would
// pass a writer-to-reader round trip, not this).
constexpr const char* kEveryKey = R"(name = "every key"
vehicle_file = "v.toml"
speed_m_per_s = 25
rate_hz = 250
noise_rms_m_per_s2 = 0.25
noise_seed = 9
skip_m = 20

[[roads]]
name = "a"
class = "D"
length_m = 800
spacing_m = 0.1
band_min_cycle_per_m = 0.2
band_max_cycle_per_m = 2
seed = 11
amplitudes = "random"
role = "training"

[[roads]]
name = "b"
gd_n0_m3 = 0.001
length_m = 700
spacing_m = 0.05
band_min_cycle_per_m = 0.1
band_max_cycle_per_m = 1
seed = 12
amplitudes = "fixed"

[network]
hidden = [5]
input_delays = "-4:2:4"
feedback_delays = "none"
algorithm = "scg"
epochs = 40
max_fail = 3
restarts = 2
seed = 5
closed_loop_epochs = 2
closed_loop_window_s = 3

[paper_network]
enabled = false
epochs = 7

[kalman]
enabled = false
noise_rms_m_per_s2 = 0.5

[[combinations]]
train = ["a"]
test = "b"
paper_time_correlation = 0.5

[[combinations]]
id = 7
train = ["b"]
test = "a"
paper_psd_correlation = 0.25

[compare]
algorithms = ["bfgs"]
combination = 7
paper_network = false

[sensitivity]
vehicle_file = "other.toml"
combination = 1
)";

TEST(StudyDefinitionTest, ReadsEveryKeyOfAnIndependentlyWrittenFile) {
  roadprof::testing::TempDir dir;
  const StudyDefinition s = ReadStudyToml(dir.Write("s.toml", kEveryKey));
  EXPECT_EQ(s.name, "every key");
  EXPECT_EQ(s.vehicle_file, "v.toml");
  EXPECT_EQ(s.speed_m_per_s, 25);
  EXPECT_EQ(s.rate_hz, 250);
  EXPECT_EQ(s.noise_rms_m_per_s2, 0.25);
  EXPECT_EQ(s.noise_seed, 9u);
  EXPECT_EQ(s.skip_m, 20);
  ASSERT_EQ(s.roads.size(), 2u);
  const road::SynthesisOptions& a = s.roads[0].synthesis;
  EXPECT_EQ(s.roads[0].name, "a");
  EXPECT_EQ(a.road_class, 'D');
  EXPECT_EQ(a.length_m, 800);
  EXPECT_EQ(a.spacing_m, 0.1);
  EXPECT_EQ(a.n_min_cpm, 0.2);
  EXPECT_EQ(a.n_max_cpm, 2);
  EXPECT_EQ(a.seed, 11u);
  EXPECT_EQ(a.amplitudes, road::Amplitudes::kRandom);
  EXPECT_EQ(s.roads[0].role, "training");
  EXPECT_EQ(s.roads[1].synthesis.gd_n0_m3, 0.001);
  EXPECT_EQ(s.roads[1].synthesis.amplitudes, road::Amplitudes::kFixed);
  EXPECT_EQ(s.roads[1].role, "");
  EXPECT_EQ(s.network.hidden, (std::vector<int>{5}));
  EXPECT_EQ(s.network.input_delays, (std::vector<int>{-4, -2, 0, 2, 4}));
  EXPECT_TRUE(s.network.feedback_delays.empty());
  EXPECT_EQ(s.network.algorithm, train::Trainer::kScg);
  EXPECT_EQ(s.network.epochs, 40);
  EXPECT_EQ(s.network.max_fail, 3);
  EXPECT_EQ(s.network.restarts, 2);
  EXPECT_EQ(s.network.seed, 5u);
  EXPECT_EQ(s.network.closed_loop_epochs, 2);
  EXPECT_EQ(s.network.closed_loop_window_s, 3);
  EXPECT_FALSE(s.paper_network_rows);
  EXPECT_EQ(s.paper_network.epochs, 7);
  EXPECT_EQ(s.paper_network.input_delays, PaperNetwork().input_delays);  // left out: kept
  EXPECT_FALSE(s.kalman_rows);
  EXPECT_EQ(s.kalman_noise_rms_m_per_s2, 0.5);
  ASSERT_EQ(s.combinations.size(), 2u);
  EXPECT_EQ(s.combinations[0].id, 1);  // left out: its place
  EXPECT_EQ(s.combinations[0].train_roads, (std::vector<std::string>{"a"}));
  EXPECT_EQ(s.combinations[0].test_road, "b");
  EXPECT_EQ(s.combinations[0].paper_time_correlation, 0.5);
  EXPECT_EQ(s.combinations[0].paper_psd_correlation, -1);
  EXPECT_EQ(s.combinations[1].id, 7);
  EXPECT_EQ(s.combinations[1].paper_psd_correlation, 0.25);
  EXPECT_EQ(s.compare_algorithms, (std::vector<train::Trainer>{train::Trainer::kBfgs}));
  EXPECT_EQ(s.compare_combination, 7);
  EXPECT_FALSE(s.compare_paper_network);
  EXPECT_EQ(s.sensitivity_vehicle_file, "other.toml");
  EXPECT_EQ(s.sensitivity_combination, 1);
  // And the writer writes every one of them back.
  const StudyDefinition back = ReadStudyToml(dir.Write("back.toml", StudyToToml(s)));
  EXPECT_EQ(StudyToToml(back), StudyToToml(s));
  EXPECT_EQ(io::WriteJsonFields(back), io::WriteJsonFields(s));
}

}  // namespace
}  // namespace roadprof::study
