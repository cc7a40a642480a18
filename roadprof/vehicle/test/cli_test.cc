// The vehicle and simulate commands through the real binary, as a user runs
// them: good runs, and bad vehicle files and roads refused with a message
// naming file, line and field, leaving no output file behind.
#include "roadprof/testing/cli.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "roadprof/testing/data.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::TempDir;

using roadprof::testing::kJeepToml;

std::string JeepWith(const std::string& from, const std::string& to) {
  std::string text = roadprof::testing::Slurp(kJeepToml);
  const auto at = text.find(from);
  if (at == std::string::npos)
    ADD_FAILURE() << from;
  else
    text.replace(at, from.size(), to);
  return text;
}

int LineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

std::string SineRoadCsv(double length_m) {
  std::ostringstream o;
  o << "# a test road\nx_m,left_m,right_m\n";
  for (int i = 0; i * 0.05 <= length_m + 1e-9; ++i) {
    const double x = i * 0.05;
    o << x << "," << 0.01 * std::sin(x) << "," << 0.01 * std::cos(0.7 * x) << "\n";
  }
  return o.str();
}

TEST(VehicleCliTest, PrintsParametersStaticsAndModes) {
  TempDir dir;
  const auto r = RunCli({"vehicle", "--json", dir.File("v.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("total mass 1610.0 kg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("body bounce"), std::string::npos);
  EXPECT_NE(r.out.find("front axle bounce"), std::string::npos);
  const auto j = nlohmann::json::parse(roadprof::testing::Slurp(dir.File("v.json")));
  EXPECT_EQ(j["modes"].size(), 7u);
  EXPECT_NEAR(j["statics"]["total_mass_kg"].get<double>(), 1610, 1e-9);
  // The file gives the same as the built-in default.
  const auto f = RunCli({"vehicle", "--vehicle", kJeepToml});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(f.out.substr(f.out.find('\n')), r.out.substr(r.out.find('\n')));
}

TEST(VehicleCliTest, BadVehicleFilesAreRefused) {
  TempDir dir;
  struct Case {
    std::string from, to, field, needle;
  };
  const std::vector<Case> cases = {
      {"unsprung_mass_kg = 115", "unsprung_mass_kg = -1", "front.unsprung_mass_kg",
       "unsprung_mass_kg = -1"},
      {"roll_inertia_kg_m2 = 569.2", "roll_inertia_kg_m2 = 569.2\nrol_inertia = 3",
       "body.rol_inertia", "rol_inertia = 3"},
      {"damping_N_s_per_m = 300", "damping_N_s_per_m = -300", "tyre.damping_N_s_per_m",
       "damping_N_s_per_m = -300"},
      // Accepted before, and gave all-NaN accelerations with exit 0.
      {"spring_force_N = [0.0, 7875.0]", "spring_force_N = [0.0, 1e300]", "front.spring_force_N",
       "spring_force_N = [0.0, 1e300]"},
      {"pitch_inertia_kg_m2 = 1949", "pitch_inertia_kg_m2 = 1e-300", "body.pitch_inertia_kg_m2",
       "pitch_inertia_kg_m2 = 1e-300"},
      // A newline in the name broke the run file's comment lines.
      {"name = \"jeep\"", "name = \"je\\nep\"", "name", "name = \"je"},
  };
  for (const Case& c : cases) {
    const std::string text = JeepWith(c.from, c.to);
    const std::string path = dir.Write("bad.toml", text);
    const std::string line = std::to_string(LineOf(text, c.needle));
    const auto v = RunCli({"vehicle", "--vehicle", path, "--json", dir.File("v.json")});
    EXPECT_NE(v.exit_code, 0);
    EXPECT_NE(v.err.find(path + ":" + line + ": field '" + c.field + "'"), std::string::npos)
        << v.err;
    EXPECT_FALSE(roadprof::testing::Exists(dir.File("v.json")));
    const std::string road = dir.Write("road.csv", SineRoadCsv(50));
    const auto s =
        RunCli({"simulate", "--road", road, "--vehicle", path, "--out", dir.File("run.csv")});
    EXPECT_NE(s.exit_code, 0);
    EXPECT_NE(s.err.find(path + ":" + line + ": field '" + c.field + "'"), std::string::npos)
        << s.err;
    EXPECT_FALSE(roadprof::testing::Exists(dir.File("run.csv")));
  }
}

// The size is estimated first; a run that would need petabytes
// is refused with exit 2 and no output; so are road heights of 1e300 too.
TEST(SimulateCliTest, HugeRunsAndAbsurdRoadsAreRefusedBeforeAnyWork) {
  TempDir dir;
  const std::string road = dir.Write("road.csv", SineRoadCsv(1000));  // at 0.01 m/s: 2e7 samples
  for (const char* speed : {"1e-9", "0.01"}) {
    const auto r =
        RunCli({"simulate", "--road", road, "--speed", speed, "--out", dir.File("run.csv")});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("output samples"), std::string::npos) << r.err;
    EXPECT_FALSE(roadprof::testing::Exists(dir.File("run.csv")));
  }
  const std::string tall = dir.Write("tall.csv", "x_m,left_m,right_m\n0,0,0\n5,1e300,0\n10,0,0\n");
  const auto t = RunCli({"simulate", "--road", tall, "--out", dir.File("run.csv")});
  EXPECT_EQ(t.exit_code, 2) << t.err;
  EXPECT_NE(t.err.find("road height"), std::string::npos) << t.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("run.csv")));
}

TEST(SimulateCliTest, WritesARunFile) {
  TempDir dir;
  const std::string road = dir.Write("road.csv", SineRoadCsv(100));
  const auto r = RunCli({"simulate", "--road", road, "--speed", "20", "--rate", "100",
                         "--noise-rms", "0.1", "--seed", "3", "--out", dir.File("run.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const vehicle::Run run = ReadRunCsv(dir.File("run.csv"));
  EXPECT_NEAR(run.rate_hz(), 100.0, 1e-6);
  EXPECT_EQ(run.road.cols(), 4);
  EXPECT_NEAR(run.x_m[run.x_m.size() - 1], 100.0, 0.2);
  const std::string text = roadprof::testing::Slurp(dir.File("run.csv"));
  EXPECT_NE(text.find("t_s,x_m,speed_m_per_s,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,"
                      "acc_roll,road_fl,"
                      "road_fr,road_rl,road_rr\n"),
            std::string::npos);
  EXPECT_EQ(dir.List().size(), 2u);  // road.csv, run.csv: no temporaries left
}

TEST(SimulateCliTest, BadRoadsAreRefused) {
  TempDir dir;
  // Too short for the requested run.
  const std::string shortroad = dir.Write("short.csv", SineRoadCsv(50));
  const auto s =
      RunCli({"simulate", "--road", shortroad, "--duration", "10", "--out", dir.File("run.csv")});
  EXPECT_NE(s.exit_code, 0);
  const int last = LineOf(SineRoadCsv(50), "50,");
  EXPECT_NE(s.err.find(shortroad + ":" + std::to_string(last) + ": field 'x_m': road too short"),
            std::string::npos)
      << s.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("run.csv")));
  // Not a number in a height.
  std::string text = SineRoadCsv(50);
  const int bad_line = LineOf(text, "10,");
  text.replace(text.find("10,"), 3, "10,abc");
  const std::string nan = dir.Write("nan.csv", text);
  const auto n = RunCli({"simulate", "--road", nan, "--out", dir.File("run.csv")});
  EXPECT_NE(n.exit_code, 0);
  EXPECT_NE(n.err.find(nan + ":" + std::to_string(bad_line) + ": field 'left_m'"),
            std::string::npos)
      << n.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("run.csv")));
  // Uneven spacing.
  const std::string uneven =
      dir.Write("uneven.csv", "x_m,left_m,right_m\n0,0,0\n0.05,0,0\n0.2,0,0\n");
  const auto u = RunCli({"simulate", "--road", uneven, "--out", dir.File("run.csv")});
  EXPECT_NE(u.exit_code, 0);
  EXPECT_NE(u.err.find(uneven + ":"), std::string::npos) << u.err;
  EXPECT_NE(u.err.find("field 'x_m'"), std::string::npos) << u.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("run.csv")));
  // A bad option.
  const std::string good = dir.Write("good.csv", SineRoadCsv(50));
  const auto o =
      RunCli({"simulate", "--road", good, "--speed", "-2", "--out", dir.File("run.csv")});
  EXPECT_NE(o.exit_code, 0);  // names the option the user typed
  EXPECT_NE(o.err.find("field '--speed'"), std::string::npos) << o.err;
  EXPECT_FALSE(roadprof::testing::Exists(dir.File("run.csv")));
}

}  // namespace
}  // namespace roadprof::vehicle
