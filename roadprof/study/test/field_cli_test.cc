// The field workflow through the binary: a small field study, then
// `estimate` with the model it wrote, the survey (--iri-out), the
// out-of-range speed warning and the refusals.
#include <gtest/gtest.h>

#include <filesystem>

#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;

const char* kTinyStudy = R"(kind = "field"
name = "tiny"
[corpus]
classes = ["C", "D"]
speed_min_m_per_s = 12
speed_max_m_per_s = 24
runs = 4
length_m = 300
[network]
epochs = 10
[test]
classes = ["C"]
speeds_m_per_s = [18]
speed_profiles = []
noise_rows_m_per_s2 = []
payload_fractions = []
measured = []
length_m = 300
)";

TEST(FieldCliTest, StudyThenEstimateWithItsModelAndASurvey) {
  TempDir dir;
  const std::string study = dir.Write("tiny.toml", kTinyStudy);
  const auto r =
      RunCli({"reproduce", "--study", study, "--out", dir.File("out"), "--quiet", "--no-figures"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("C 18 m/s"), std::string::npos) << r.out;
  const std::string report = Slurp(dir.File("out/report.md"));
  EXPECT_NE(report.find("| C 18 m/s |"), std::string::npos);

  // The model written by the study estimates a run of the study.
  const auto e = RunCli({"estimate", "--model", dir.File("out/models/field.json"), "--data",
                         dir.File("out/runs/test1.csv"), "--out", dir.File("est.csv"), "--iri-out",
                         dir.File("iri.csv"), "--segment", "50"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const io::CsvTable est = io::ReadCsv(dir.File("est.csv"));
  EXPECT_EQ(est.names[0], "t_s");
  EXPECT_EQ(est.names[2], "road_fl");
  const std::string iri = Slurp(dir.File("iri.csv"));
  EXPECT_NE(iri.find("track,start_m,end_m,iri_m_per_km,gd_n0_m3,iso_class\nleft,50,100,"),
            std::string::npos)
      << iri;
  EXPECT_NE(iri.find("\nright,"), std::string::npos);

  // The same road driven outside the trained speeds: a warning, in the file too.
  const auto road = RunCli(
      {"road", "--class", "C", "--length", "300", "--seed", "9", "--out", dir.File("road.csv")});
  ASSERT_EQ(road.exit_code, 0) << road.err;
  ASSERT_EQ(RunCli({"simulate", "--road", dir.File("road.csv"), "--speed", "30", "--out",
                    dir.File("fast.csv")})
                .exit_code,
            0);
  const auto w = RunCli({"estimate", "--model", dir.File("out/models/field.json"), "--data",
                         dir.File("fast.csv"), "--out", dir.File("fast_est.csv")});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_NE(w.err.find("leaves the model's trained range"), std::string::npos) << w.err;
  EXPECT_NE(Slurp(dir.File("fast_est.csv")).find("# WARNING"), std::string::npos);

  // A run with neither speed nor distance is refused, naming the column; nothing written.
  const std::string bare =
      dir.Write("bare.csv", "t_s,acc_fl,acc_fr,acc_rl,acc_rr,acc_bounce,acc_pitch,acc_roll\n" +
                                std::string("0,0,0,0,0,0,0,0\n0.005,0,0,0,0,0,0,0\n"));
  const auto b = RunCli({"estimate", "--model", dir.File("out/models/field.json"), "--data", bare,
                         "--out", dir.File("bare_est.csv")});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("bare.csv: field 'x_m'"), std::string::npos) << b.err;
  EXPECT_FALSE(std::filesystem::exists(dir.File("bare_est.csv")));
}

}  // namespace
}  // namespace roadprof::study
