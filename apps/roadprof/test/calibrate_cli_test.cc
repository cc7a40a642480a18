// `roadprof calibrate` through the binary: a drive of a vehicle that is not
// the file's, calibrated back; the inputs it refuses, with nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "roadprof/testing/cli.h"

namespace roadprof::cli {
namespace {

using testing::RunCli;
using testing::Slurp;
using testing::TempDir;

bool Has(const TempDir& dir, const std::string& name) {
  const auto names = dir.List();
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Dampers 15 % worn and tyres 10 % soft, three parameters freed: found
// within 1 % (measured 0.1-0.3 %), the vehicle file reads back, the report
// says what was found.
TEST(CalibrateCliTest, FindsWornDampersAndSoftTyres) {
  TempDir dir;
  const std::string road = dir.File("ref.csv"), run = dir.File("run.csv"),
                    out = dir.File("cal.toml"), report = dir.File("cal.md");
  ASSERT_EQ(
      RunCli({"road", "--class", "C", "--length", "260", "--seed", "4", "--out", road}).exit_code,
      0);
  ASSERT_EQ(RunCli({"simulate", "--road", road, "--speed", "15", "--damper-factor", "0.85",
                    "--tyre-factor", "0.9", "--noise-rms", "0.05", "--out", run})
                .exit_code,
            0);
  const auto r = RunCli({"calibrate", "--run", run, "--road", road, "--free",
                         "damper_front,damper_rear,tyre_stiffness", "--out", out, "--report",
                         report, "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"damper_front", "damper_rear", "tyre_stiffness"}) {
    const auto at = r.out.find(name);
    ASSERT_NE(at, std::string::npos) << r.out;
    const double v = std::stod(r.out.substr(at + 22, 14));
    EXPECT_NEAR(v, name[0] == 'd' ? 0.85 : 0.9, 0.01) << r.out;
  }
  const std::string md = Slurp(report);
  EXPECT_NE(md.find("## Identified"), std::string::npos) << md;
  EXPECT_NE(md.find("| acc_bounce |"), std::string::npos) << md;
  const auto v = RunCli({"vehicle", "--vehicle", out});
  EXPECT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(Slurp(out).find("# roadprof calibrate:"), std::string::npos);
}

TEST(CalibrateCliTest, RefusesBadInputAndWritesNothing) {
  TempDir dir;
  const std::string road = dir.File("long.csv"), ref = dir.File("ref.csv"),
                    short_ref = dir.File("short.csv"), run = dir.File("run.csv"),
                    far = dir.File("far.csv"), out = dir.File("cal.toml"),
                    report = dir.File("cal.md");
  ASSERT_EQ(
      RunCli({"road", "--class", "C", "--length", "900", "--seed", "4", "--out", road}).exit_code,
      0);
  ASSERT_EQ(
      RunCli({"road", "--class", "C", "--length", "300", "--seed", "4", "--out", ref}).exit_code,
      0);
  ASSERT_EQ(RunCli({"road", "--class", "C", "--length", "150", "--seed", "4", "--out", short_ref})
                .exit_code,
            0);
  ASSERT_EQ(RunCli({"simulate", "--road", road, "--speed", "15", "--duration", "25", "--out", run})
                .exit_code,
            0);
  ASSERT_EQ(RunCli({"simulate", "--road", road, "--speed", "15", "--start", "500", "--out", far})
                .exit_code,
            0);
  struct Case {
    std::vector<std::string> args;
    std::string names;
  };
  const std::vector<Case> cases = {
      {{"--run", far, "--road", ref}, "does not overlap the reference"},
      {{"--run", run, "--road", short_ref}, "too short to calibrate"},
      {{"--run", run, "--road", ref, "--free", "sprung_mass,wheel_mass"}, "\"wheel_mass\""},
      {{"--run", run, "--road", ref, "--free", "gain.acc_front"}, "--free"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"calibrate", "--out", out, "--report", report};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << c.names << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(Has(dir, "cal.toml"));
    EXPECT_FALSE(Has(dir, "cal.md"));
  }
  const auto h = RunCli({"calibrate", "--help"});
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("contact_length"), std::string::npos) << h.out;
}

}  // namespace
}  // namespace roadprof::cli
