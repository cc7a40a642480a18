// Settings through the binary: every flag and file key is read by one field
// list (roadprof/io/fields.h) and checked against its quantity's one range
// (roadprof/common/quantities.h). A bad value exits 2 with a message naming
// the flag, or the file, line and key, before anything is written.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "roadprof/testing/cli.h"

namespace roadprof {
namespace {

using testing::RunCli;
using testing::Slurp;
using testing::TempDir;

using roadprof::testing::Has;

// A refused flag: exit 2, the message names the flag (as "field '--x'", or
// "--x:" when the number check on the text refuses it first) and says why,
// and the output was not written.
void ExpectRefused(const std::vector<std::string>& args, const std::string& out,
                   const std::string& flag, const std::string& why) {
  const auto r = RunCli(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "field '" + flag + "'") || Has(r.err, flag + ": ")) << r.err;
  EXPECT_TRUE(Has(r.err, why)) << r.err;
  EXPECT_FALSE(testing::Exists(out)) << out;
}

TEST(FieldsCliTest, SimulateRefusesANoiseOutsideItsRange) {
  TempDir dir;
  const std::string road = dir.File("road.csv"), out = dir.File("run.csv");
  ASSERT_EQ(RunCli({"road", "--class", "C", "--length", "60", "--out", road}).exit_code, 0);
  ExpectRefused({"simulate", "--road", road, "--noise-rms", "1e300", "--out", out}, out,
                "--noise-rms", "must be in [0, 1000] m/s^2, got 1e+300");
  ExpectRefused({"simulate", "--road", road, "--noise-rms", "-1", "--out", out}, out, "--noise-rms",
                "must be in [0, 1000] m/s^2");
  // Hexadecimal is not a number here (CLI11 and strtod would read 16).
  ExpectRefused({"simulate", "--road", road, "--noise-rms", "0x10", "--out", out}, out,
                "--noise-rms", "not a number: \"0x10\"");
  ExpectRefused({"simulate", "--road", road, "--rate", "1e9", "--out", out}, out, "--rate",
                "must be in [1, 100000] Hz");
  ExpectRefused({"simulate", "--road", road, "--speed", "1e400", "--out", out}, out, "--speed",
                "not a finite number");
  ExpectRefused({"simulate", "--road", road, "--speed", "-5", "--out", out}, out, "--speed",
                "must be in (0, 100] m/s, got -5");
}

TEST(FieldsCliTest, KalmanRefusesBadPriorSpeedAndNoiseInsteadOfFallingBack) {
  TempDir dir;
  const std::string data = dir.Write("run.csv", "t_s\n"), out = dir.File("e.csv");
  const std::vector<std::string> base = {"estimate", "--method", "kalman", "--data",
                                         data,       "--out",    out};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ExpectRefused(with({"--speed", "-5"}), out, "--speed", "must be in (0, 100] m/s, got -5");
  ExpectRefused(with({"--speed", "0"}), out, "--speed", "must be in (0, 100] m/s");
  ExpectRefused(with({"--gd-n0", "-1"}), out, "--gd-n0", "must be in [1e-10, 1] m^3, got -1");
  // An empty value is refused for every option alike (command.cc), not read as "no class".
  ExpectRefused(with({"--class", ""}), out, "--class", "an empty value names nothing");
  ExpectRefused(with({"--class", "Q"}), out, "--class", "A..H");
  ExpectRefused(with({"--noise-rms", "0x10"}), out, "--noise-rms", "not a number: \"0x10\"");
  ExpectRefused(with({"--noise-rms", "1e300"}), out, "--noise-rms",
                "must be in [0, 1000] m/s^2, got 1e+300");
  ExpectRefused(with({"--low-cutoff", "-1"}), out, "--low-cutoff", "cycle/m");
  ExpectRefused(with({"--high-cutoff", "1e9"}), out, "--high-cutoff",
                "must be in (0, 1000] cycle/m");
}

// " 5" and "5 " are the same number, on a field-list flag (simulate's
// --noise-rms) and on a hand-registered one (road's --length).
TEST(FieldsCliTest, SpacesAroundANumberReadAlike) {
  TempDir dir;
  const std::string a = dir.File("a.csv"), b = dir.File("b.csv"), c = dir.File("c.csv");
  for (const auto& [length, out] : {std::pair{" 60", a}, {"60 ", b}, {"60", c}})
    ASSERT_EQ(RunCli({"road", "--class", "C", "--length", length, "--out", out}).exit_code, 0)
        << length;
  EXPECT_EQ(Slurp(a), Slurp(c));
  EXPECT_EQ(Slurp(b), Slurp(c));
  const std::string ra = dir.File("ra.csv"), rb = dir.File("rb.csv"), rc = dir.File("rc.csv");
  for (const auto& [noise, out] : {std::pair{" 0.5", ra}, {"0.5 ", rb}, {"0.5", rc}}) {
    const auto r = RunCli({"simulate", "--road", c, "--noise-rms", noise, "--out", out});
    ASSERT_EQ(r.exit_code, 0) << noise << ": " << r.err;
  }
  EXPECT_EQ(Slurp(ra), Slurp(rc));
  EXPECT_EQ(Slurp(rb), Slurp(rc));
}

// One limit per quantity: --hidden's flag check and Validate say the same.
TEST(FieldsCliTest, HiddenLayerSizeHasOneLimit) {
  TempDir dir;
  const std::string data = dir.Write("run.csv", "t_s\n"), out = dir.File("m.json");
  const auto r = RunCli({"train", "--data", data, "--hidden", "2000", "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "field '--hidden'") && Has(r.err, "[1, 1000]")) << r.err;
  EXPECT_FALSE(Has(r.err, "1000000")) << r.err;
}

// A vehicle file's value outside its quantity's range names file:line:key.
TEST(FieldsCliTest, VehicleFileValueOutsideItsRangeNamesFileLineAndKey) {
  TempDir dir;
  std::string text = Slurp(std::string(ROADPROF_DATA_DIR) + "/vehicles/jeep.toml");
  const size_t at = text.find("track_m");
  ASSERT_NE(at, std::string::npos);
  const size_t eol = text.find('\n', at);
  text.replace(at, eol - at, "track_m = 40");
  int line = 1;
  for (size_t i = 0; i < at; ++i) line += text[i] == '\n';
  const std::string vehicle = dir.Write("v.toml", text);
  const auto r = RunCli({"vehicle", "--vehicle", vehicle});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, vehicle + ":" + std::to_string(line) + ": field 'front.track_m'"))
      << r.err;
  EXPECT_TRUE(Has(r.err, "must be in (0.3, 4] m, got 40")) << r.err;
}

// A study file's speed outside the one speed range names file:line:key.
TEST(FieldsCliTest, StudyFileValueOutsideItsRangeNamesFileLineAndKey) {
  TempDir dir;
  const auto p = RunCli({"reproduce", "--quick", "--print-study"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  std::string text = p.out;
  const size_t at = text.find("speed_m_per_s = 30");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 18, "speed_m_per_s = 1e300");
  int line = 1;
  for (size_t i = 0; i < at; ++i) line += text[i] == '\n';
  const std::string study = dir.Write("s.toml", text);
  const auto r = RunCli({"reproduce", "--study", study, "--print-study"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, study + ":" + std::to_string(line) + ": field 'speed_m_per_s'")) << r.err;
  EXPECT_TRUE(Has(r.err, "must be in (0, 100] m/s, got 1e+300")) << r.err;
}

}  // namespace
}  // namespace roadprof
