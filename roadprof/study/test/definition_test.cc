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

TEST(StudyDefinitionTest, TomlRoundTrip) {
  roadprof::testing::TempDir dir;
  const StudyDefinition s = PaperStudy();
  const std::string path = dir.Write("s.toml", StudyToToml(s));
  const StudyDefinition back = ReadStudyToml(path);
  EXPECT_EQ(StudyToToml(back), StudyToToml(s));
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

}  // namespace
}  // namespace roadprof::study
